/// \file
/// The distributed run loop (see distributed_run.hpp).
#include "core/parallel/distributed_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>
#include <tuple>

#include "core/diagnostics/numerical_failure.hpp"
#include "core/driver/stop_signals.hpp"
#include "core/fields/initial_state.hpp"
#include "core/io/deck.hpp"
#include "core/io/field_output.hpp"
#include "core/io/log.hpp"
#include "core/io/output_schedule.hpp"
#include "core/io/run_report.hpp"
#include "core/parallel/distributed_solver.hpp"
#include "core/parallel/halo_detail.hpp"
#include "ejecta_version.hpp"

namespace ejecta::parallel {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

using detail::since;

driver::RunResult runDistributed(const scene::Scene& s, const driver::RunOptions& opts,
                                 const Comm& comm, std::ostream& out, std::ostream& err) {
  const auto t_start = Clock::now();
  driver::StopSignals signals;                                    // from the start, as on one rank
  DistributedSolver solver(s, comm, opts.backend, opts.threads);  // throws before any output
  // A restart file of any rank count (or of a one-rank run); may throw, before any output.
  std::optional<double> resume;
  if (!opts.restart.empty()) {
    solver.readCheckpoint(opts.restart, opts.restart_changed_deck);
    resume = solver.time();
  }
  const bool root = comm.root();
  if (root) fs::create_directories(opts.out_dir);
  comm.barrier();  // the folder exists before any rank could write into it
  std::optional<io::Log> log;
  std::optional<io::HistoryWriter> hist;
  if (root) {
    log.emplace(out, opts.out_dir / "log.txt", opts.quiet);
    hist.emplace(opts.out_dir, s.parts, !s.contacts.empty(), resume, io::historySetNames(s),
                 io::gaugeNames(s));
  }
  auto line = [&](const std::string& l, bool always = true) {
    if (log) log->line(l, always);
  };

  // Banner: the model, the ranks and what the decomposition costs.
  const Index owned = solver.piece().owned_elements;
  const Index local = static_cast<Index>(solver.piece().elements.size());
  const Index ghosts = solver.halo().receivedNodes();
  const std::int64_t max_local = comm.max(std::int64_t(local));
  const std::int64_t max_owned = comm.max(std::int64_t(owned));
  const std::int64_t max_ghosts = comm.max(std::int64_t(ghosts));
  const std::int64_t max_links = comm.max(std::int64_t(solver.halo().links()));
  const double mean_local = double(comm.sum(std::int64_t(local))) / comm.size();
  line("ejecta " + std::string(build::kVersion) + " (commit " + build::kCommit + ")  deck " +
       s.deck_path);
  line("  " + std::to_string(comm.size()) + " ranks x " + std::to_string(solver.local().threads()) +
       " thread(s), " + driver::backendName(opts.backend) + "; " +
       std::to_string(s.mesh.elementCount()) + " elements, " + std::to_string(s.mesh.nodeCount()) +
       " nodes");
  if (s.mesh.elementCount() > 0)
    line("  decomposition: recursive coordinate bisection; per rank at most " +
         std::to_string(max_owned) + " owned and " + std::to_string(max_local) +
         " local elements (owned + ghost; imbalance " +
         io::fmt("%.3f", double(max_local) / mean_local) + "), " + std::to_string(max_ghosts) +
         " ghost nodes, " + std::to_string(max_links) + " neighbour ranks");
  const parallel::ParticleHalo* ph = solver.halo().particles();
  auto particleCounts = [&] {  // collective: (largest owned, largest ghosts, imbalance)
    const Index owned_p = solver.local().state().particles.ownedCount();
    const std::int64_t most = comm.max(std::int64_t(owned_p));
    const double mean = double(comm.sum(std::int64_t(owned_p))) / comm.size();
    return std::tuple{most, comm.max(std::int64_t(ph->ghosts())),
                      mean > 0 ? double(most) / mean : 1.0};
  };
  if (ph) {
    const auto [most, ghosts_p, imb] = particleCounts();
    line("  particles: " + std::to_string(ph->totalParticles()) +
         ", owned by bisection regions (owner at each list build); per rank at most " +
         std::to_string(most) + " owned (imbalance " + io::fmt("%.3f", imb) + ") and " +
         std::to_string(ghosts_p) + " ghosts");
  }
  const std::vector<std::string> phases = driver::phaseLines(solver.local().phases());
  for (const std::string& p : phases) line("  phase    " + p);
  line("  initial step " + io::fmt("%.4e", solver.nextDt()) + " s (" +
       solver.limitingDescription() + ")");

  if (resume)
    line("  restarted from " + opts.restart + " at cycle " + std::to_string(solver.cycle()) +
         ", t = " + io::fmt("%.6e", solver.time()) + " s");
  io::OutputSchedule history_times(
      s.output.history_interval > 0 ? s.output.history_interval : s.run.end_time / 1000.0,
      solver.time());
  auto writeHistory = [&] {
    const io::HistoryRow row = solver.historyRow();  // collective
    history_times.written(solver.cycle());
    if (hist) hist->write(row);
    return row;
  };
  io::HistoryRow last = resume ? solver.historyRow() : writeHistory();  // a restart's rows go on

  // Restart files restart_NNNN.h5, numbered on past the folder's last one (rank 0 names them).
  std::size_t next_checkpoint = 0;
  if (root)
    while (fs::exists(opts.out_dir / driver::restartFileName(next_checkpoint))) ++next_checkpoint;
  std::vector<std::string> checkpoints;
  std::int64_t checkpoint_cycle = -1;
  auto last_checkpoint = Clock::now();
  auto writeCheckpoint = [&] {
    std::string name = driver::restartFileName(next_checkpoint++);
    comm.broadcast(name);
    solver.writeCheckpoint((opts.out_dir / name).string());  // collective
    checkpoints.push_back(name);
    checkpoint_cycle = solver.cycle();
    last_checkpoint = Clock::now();
    line("  checkpoint " + name + " at cycle " + std::to_string(solver.cycle()) +
             ", t = " + io::fmt("%.6e", solver.time()) + " s",
         false);
  };

  // Field output: every rank's owned fields gathered into rank 0's copy of the model, written
  // by the one-rank writer (one series, one ParaView dataset).
  std::optional<State> model;
  std::unique_ptr<io::FieldWriter> fields;
  std::optional<io::OutputSchedule> field_times;
  double field_s = 0.0;
  const bool per_rank = s.output.field_per_rank;
  std::unique_ptr<io::FieldWriter> piece_writer;  // per-rank files: every rank's own writer
  std::int64_t piece_bytes = 0;                   // the last snapshot's files, all ranks
  auto writeFields = [&] {
    const auto t0 = Clock::now();
    if (per_rank) {
      // Each rank its own file; rank 0 gathers the pieces' counts and runs for the index.
      const std::size_t k =
          static_cast<std::size_t>(comm.sum(std::int64_t(fields ? fields->count() : 0)));
      const io::FieldWriter::Piece pc =
          piece_writer->writePiece(solver.local().state(), k, solver.fieldPiece());
      const std::vector<std::int64_t> all = comm.gatherToRoot(pc.pack());
      piece_bytes = comm.sum(std::int64_t(piece_writer->lastBytes()));
      if (fields) {
        std::vector<io::FieldWriter::Piece> pieces;
        for (const std::int64_t* at = all.data(); at < all.data() + all.size();)
          pieces.push_back(io::FieldWriter::Piece::unpack(at, k));
        fields->addStep(solver.time(), std::move(pieces));
      }
    } else {
      solver.gatherState(model ? &*model : nullptr);  // collective
      if (fields) fields->write(*model);
    }
    field_times->written(solver.cycle());
    field_s += since(t0);
  };
  if (s.output.field_interval > 0.0) {
    if (per_rank)
      piece_writer = std::make_unique<io::FieldWriter>(opts.out_dir, solver.rankScene());
    if (root) {
      if (!per_rank) {
        model.emplace();
        initializeState(s, *model, nullptr, true);
      }
      fields = std::make_unique<io::FieldWriter>(opts.out_dir, s, resume);
    }
    field_times.emplace(s.output.field_interval, solver.time());
    // Resumed: the next snapshot follows the last one kept (rank 0 knows how many there are).
    if (comm.sum(std::int64_t(fields ? fields->count() : 0)) > 0)
      field_times->written(solver.cycle());
    else
      writeFields();
  }
  driver::RunResult result;
  const auto t_loop = Clock::now();
  auto last_status = t_loop;
  std::string failure;  // decided from collective sums: the same on every rank
  std::string stopped;  // likewise, from one reduction
  const fs::path stop_file = opts.out_dir / "STOP";
  try {
    while (!solver.done()) {
      solver.step();
      if (history_times.due(solver.time())) {
        last = writeHistory();
        history_times.advancePast(solver.time());
        if (!std::isfinite(last.energies.total)) {
          failure = "the total energy is " + io::fmt("%g", last.energies.total) +
                    " at t = " + io::fmt("%.6e", solver.time()) + " s (cycle " +
                    std::to_string(solver.cycle()) + ")";
          break;
        }
      }
      if (field_times && field_times->due(solver.time())) {
        writeFields();
        field_times->advancePast(solver.time());
      }
      // Every 16 cycles one integer reduction decides together what only some ranks know: a
      // stop request (a signal on any rank, the STOP file rank 0 sees) and rank 0's wall clock
      // for the wall-clock restart files. Encoded as 2 x stop + wall, stop 0 none, 1 STOP
      // file, 2 SIGTERM, 3 SIGINT; the largest wins.
      bool wall_due = false;
      if ((solver.cycle() & 15) == 0) {
        const int sig = driver::StopSignals::received();
        std::int64_t code = sig == SIGINT ? 3 : sig != 0 ? 2 : 0;
        if (root && code == 0 && fs::exists(stop_file)) code = 1;
        const bool wall = root && s.output.checkpoint_wall > 0.0 &&
                          since(last_checkpoint) >= s.output.checkpoint_wall;
        const std::int64_t v = comm.max(2 * code + (wall ? 1 : 0));
        if (v >= 2) {
          stopped = v / 2 == 3 ? "SIGINT" : v / 2 == 2 ? "SIGTERM" : "STOP file";
          if (root && v / 2 == 1) fs::remove(stop_file);
          break;
        }
        wall_due = v == 1;
      }
      if (wall_due ||
          (s.output.checkpoint_cycles > 0 && solver.cycle() % s.output.checkpoint_cycles == 0))
        writeCheckpoint();
      if (root && !opts.quiet && since(last_status) >= s.output.status_interval) {
        last_status = Clock::now();
        line("cycle " + std::to_string(solver.cycle()) + "  t " + io::fmt("%.4e", solver.time()) +
                 " s (" + io::fmt("%.1f", 100.0 * solver.time() / s.run.end_time) + "%)  dt " +
                 io::fmt("%.3e", solver.nextDt()) + "  elapsed " + io::duration(since(t_start)) +
                 "  |E ratio - 1| at the last sample " +
                 io::fmt("%.2e", std::fabs(last.energies.ratio - 1)),
             false);
      }
    }
  } catch (const NumericalFailure& f) {
    // Only the ranks holding the failed entity know: they end every rank.
    std::cerr << "ejecta: numerical failure on rank " << comm.rank() << ": " << f.what() << '\n';
    comm.abort(3);
  }
  const double loop_s = since(t_loop);
  if (!failure.empty()) {
    err << "ejecta: numerical failure: " << failure << '\n';
    line("NUMERICAL FAILURE: " + failure);
    result.exit_code = 3;
  }
  if (!history_times.writtenAt(solver.cycle())) last = writeHistory();
  if (field_times && !field_times->writtenAt(solver.cycle())) writeFields();     // the final state
  if (failure.empty() && checkpoint_cycle != solver.cycle()) writeCheckpoint();  // likewise
  if (!stopped.empty()) {
    result.exit_code = driver::kStoppedExitCode;
    line("STOPPED by " + stopped + " at cycle " + std::to_string(solver.cycle()) +
         ", t = " + io::fmt("%.6e", solver.time()) + " s; continue with --restart " +
         (opts.out_dir / checkpoints.back()).string());
  }
  result.cycles = solver.cycle();
  result.energies = last.energies;
  result.state_hash = solver.stateHash();
  result.wall_seconds = since(t_start);
  const Index ne = s.mesh.elementCount();
  result.ns_per_element_cycle =
      result.cycles > 0 && ne > 0 ? 1e9 * loop_s / (double(result.cycles) * double(ne)) : 0.0;
  // The loop's cost per entity-cycle of the model (the one-rank run's figure, as it names it).
  // (the particles at the end: births included)
  const Index np = ph ? ph->totalParticles() : 0;
  const double entities = double(ne) + double(np);
  const std::string cost =
      result.cycles == 0 || entities == 0.0
          ? std::string("0 cycles")
          : io::fmt("%.1f", 1e9 * loop_s / (double(result.cycles) * entities)) +
                (np == 0   ? " ns per element-cycle"
                 : ne == 0 ? " ns per particle-cycle"
                           : " ns per entity-cycle (elements + particles)");

  io::RunFacts f;
  f.backend = driver::backendName(opts.backend);
  f.threads = solver.local().threads();
  f.dt_next = solver.nextDt();
  f.limiting = solver.limitingDescription();
  f.eroded = last.eroded;
  f.phases = phases;
  f.contacts = last.contacts;
  f.probes = io::corReports(solver.local().contact().probes());  // the same on every rank
  io::RunFacts::Ranks r;
  r.ranks = comm.size();
  r.nodes = s.mesh.nodeCount();
  r.elements = ne;
  r.halo_s = comm.max(solver.halo().haloSeconds());  // the slowest rank's
  r.reduce_s = comm.max(solver.halo().reduceSeconds());
  r.max_ghost_nodes = static_cast<Index>(max_ghosts);
  r.max_contact_ghosts =
      static_cast<Index>(comm.max(std::int64_t(solver.halo().contactOnlyGhosts())));
  r.max_contact_travelling =
      static_cast<Index>(comm.max(std::int64_t(solver.halo().contactNodesReceived())));
  r.imbalance = mean_local > 0 ? double(max_local) / mean_local : 1.0;
  {
    const State& st = solver.local().state();
    const auto status = hostRead(st.particles.status());
    std::int64_t bonded = 0;
    for (Index i = 0; i < st.particles.ownedCount(); ++i)
      bonded += status[i] == kParticleBonded ? 1 : 0;
    r.bonded_particles = static_cast<Index>(comm.sum(bonded));
    r.converted_elements = static_cast<Index>(
        comm.sum(static_cast<std::int64_t>(diagnostics::convertedCount(st.hexes))));
  }
  if (ph) {
    const auto [most, ghosts_p, imb] = particleCounts();
    r.particles = ph->totalParticles();
    r.max_ghost_particles = static_cast<Index>(ghosts_p);
    r.particle_imbalance = imb;
    r.migrated = comm.sum(ph->migrated());
    r.rebalances = ph->rebalances();  // the same on every rank
    r.particle_halo_s = comm.max(ph->haloSeconds());
  }
  {
    const NodeState& N = solver.local().state().nodes;
    const auto x = hostRead(N.position());
    for (int a = 0; a < 3; ++a) {
      Real lo = 1e300, hi = -1e300;
      for (Index i = 0; i < N.size(); ++i)
        lo = std::min(lo, x[3 * i + a]), hi = std::max(hi, x[3 * i + a]);
      const ParticleState& P = solver.local().state().particles;
      const auto px = hostRead(P.position());
      for (Index i = 0; i < P.ownedCount(); ++i)
        lo = std::min(lo, px[3 * i + a]), hi = std::max(hi, px[3 * i + a]);
      r.lo[a] = comm.min(lo);
      r.hi[a] = comm.max(hi);
    }
  }
  f.ranks = r;
  if (root) {
    line("done: " + std::to_string(result.cycles) + " cycles, t = " +
         io::fmt("%.6e", solver.time()) + " s, wall " + io::duration(result.wall_seconds) +
         " (loop " + io::duration(loop_s) + ", of which halo " + io::duration(r.halo_s) +
         (ph ? " + particle halo " + io::duration(r.particle_halo_s) : std::string()) +
         " and step reduction " + io::duration(r.reduce_s) + " on the slowest rank), " + cost +
         ", energy ratio " + io::fmt("%.6f", result.energies.ratio) + ", state_hash " +
         result.state_hash);
    io::RunOutcome o;
    o.status = !failure.empty() ? "numerical_failure" : stopped.empty() ? "completed" : "stopped";
    o.restarted_from = opts.restart;
    o.checkpoints = checkpoints;
    o.failure = failure;
    o.end_reason = solver.local().endReason();
    o.wall_seconds = result.wall_seconds;
    o.loop_seconds = loop_s;
    o.cycles = result.cycles;
    o.ns_per_element_cycle = result.ns_per_element_cycle;
    o.energies = result.energies;
    o.parts = last.parts;
    o.state_hash = result.state_hash;
    if (fields) {
      o.field_snapshots = fields->count();
      o.field_seconds = field_s;
      o.field_last_bytes =
          per_rank ? static_cast<std::uintmax_t>(piece_bytes) : fields->lastBytes();
    }
    for (const std::string& l : io::contactLines(s, f.contacts)) line(l);
    for (const std::string& l : io::probeLines(f.probes)) line(l);
    io::writeSummary(opts.out_dir / "summary.json", s, solver.local().state(), f, o);
    line("results in " + fs::absolute(opts.out_dir).string() +
         " (summary.json, glstat.csv, matsum.csv" +
         std::string(s.contacts.empty() ? "" : ", rcforc.csv") +
         std::string(!fields    ? ""
                     : per_rank ? ", fields.xdmf + fields_NNNN_rRRRR.h5 (one per rank)"
                                : ", fields.xdmf + fields_*.h5 + fields_mesh.h5") +
         (checkpoints.empty() ? "" : ", restart_NNNN.h5") + ", log.txt)");
  }
  return result;
}

}  // namespace ejecta::parallel
