/// \file
/// Run loop with histories, a throttled status line, the end summary and summary.json.
#include "core/driver/run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/io/field_output.hpp"
#include "core/io/histories.hpp"
#include "core/scene/mesh_quality.hpp"
#include "ejecta_version.hpp"

namespace ejecta::driver {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// Writes to the console and to log.txt.
class Log {
 public:
  Log(std::ostream& console, const fs::path& file, bool quiet)
      : console_(console), file_(file), quiet_(quiet) {}
  void line(const std::string& s, bool always = true) {
    if (always || !quiet_) console_ << s << '\n' << std::flush;
    file_ << s << '\n';
  }
  void status(const std::string& s) {  // terminal only, overwritten in place
    if (!quiet_) console_ << '\r' << s << "\033[K" << std::flush;
  }
  void flush() { file_.flush(); }

 private:
  std::ostream& console_;
  std::ofstream file_;
  bool quiet_;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "--";
  if (s < 60) return fmt("%.1f s", s);
  if (s < 3600) return fmt("%.1f min", s / 60);
  return fmt("%.2f h", s / 3600);
}

/// Output times every `interval` seconds: due once t reaches the next one; advancePast(t) moves
/// the next one beyond t (also past a restart time).
struct Schedule {
  Real interval, next;
  Schedule(Real every, Real t) : interval(every), next(every) { advancePast(t); }
  bool due(Real t) const { return t >= next * (1 - 1e-12); }
  void advancePast(Real t) {
    while (next <= t * (1 + 1e-12)) next += interval;
  }
};

void writeJsonAtomically(const fs::path& path, const nlohmann::json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream o(tmp);
    o << std::setw(2) << j << '\n';
  }
  fs::rename(tmp, path);
}

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int sig) {
  g_stop_signal = sig;
}

/// SIGINT / SIGTERM set a flag for the duration of a run; the old handlers come back after.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    old_int_ = std::signal(SIGINT, onStopSignal);
    old_term_ = std::signal(SIGTERM, onStopSignal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

}  // namespace

RunResult runScene(const scene::Scene& s, const RunOptions& opts, std::ostream& out,
                   std::ostream& err) {
  RunResult result;
  const auto t_start = Clock::now();
  auto solver = makeSolver(s, opts.backend, opts.threads);  // may throw before anything is written
  if (!opts.restart.empty()) solver->readCheckpoint(opts.restart);  // likewise
  fs::create_directories(opts.out_dir);
  Log log(out, opts.out_dir / "log.txt", opts.quiet);

  const int threads = solver->threads();
  const Index ne = solver->hexes().size(), nn = solver->nodes().size();
  const Index np = solver->particles().size();
  log.line(std::string("Ejecta ") + build::kVersion + " (commit " + build::kCommit + ", " +
           build::kBuildType + ") - explicit FEM-SPH for buried-charge loading");
  if (!s.run.title.empty()) log.line("  title:    " + s.run.title);
  log.line("  deck:     " + s.deck_path + " (hash " + s.deck_hash + ")");
  log.line(std::string("  backend:  ") + backendName(opts.backend) + ", " +
           std::to_string(threads) + " thread(s) x 1 rank");
  log.line("  mesh:     " + std::to_string(nn) + " nodes, " + std::to_string(ne) + " hexahedra, " +
           std::to_string(np) + " SPH particles");
  {
    std::vector<Index> count(s.parts.size(), 0), pcount(s.parts.size(), 0);
    for (Index p : s.mesh.part) ++count[p];
    for (Index p : s.particles.part) ++pcount[p];
    for (std::size_t p = 0; p < s.parts.size(); ++p)
      log.line("    part '" + s.parts[p].name + "': " +
               (pcount[p] > 0 ? std::to_string(pcount[p]) + " particles"
                              : std::to_string(count[p]) + " elements") +
               ", material '" + s.materials[s.parts[p].material].name + "' (" +
               s.materials[s.parts[p].material].modelName() + ")");
  }
  if (np > 0) {
    const auto& st = solver->neighbors().stats();
    log.line("  SPH:      " + std::to_string(st.levels) + " smoothing-length level(s), " +
             fmt("%.1f", double(st.pairs) / double(np)) + " neighbours per particle (max " +
             std::to_string(st.max_count) + ", " + std::to_string(st.overflow) +
             " dropped by the budgets)");
  }
  log.line("  initial dt " + fmt("%.4e", solver->nextDt()) + " s, limited by " +
           solver->limitingDescription() + " (TSSF " + fmt("%.3g", s.run.tssf) +
           (np > 0 ? ", SPH CFL " + fmt("%.3g", s.sph.cfl) : std::string()) + ")");
  log.line("  end time " + fmt("%.4e", s.run.end_time) + " s; state " +
           fmt("%.1f", double(solver->stateBytes()) / 1048576.0) + " MiB");

  if (ne > 0) {
    const auto quality = scene::meshQuality(s.mesh, s.parts.size());
    log.line("  mesh quality (per part: elements, edge min / max, min scaled Jacobian):");
    for (std::size_t p = 0; p < s.parts.size(); ++p) {
      const auto& q = quality[p];
      if (q.elements == 0) continue;
      log.line("    '" + s.parts[p].name + "': " + std::to_string(q.elements) + ", " +
               fmt("%.4g", q.min_edge) + " / " + fmt("%.4g", q.max_edge) + " m, " +
               fmt("%.3f", q.min_scaled_jacobian) +
               (q.min_scaled_jacobian < 0.2 ? "  (WARNING: distorted elements)" : ""));
    }
  }
  for (const auto& c : s.contacts)
    log.line("  contact '" + c.name + "': surface '" + s.parts[c.surface].name + "', damping " +
             fmt("%.3g", c.damping) + " % of critical, stiffness scale " +
             fmt("%.3g", c.stiffness_scale));
  // A restart continues the histories and field series of the folder it writes to.
  const std::optional<double> resume =
      opts.restart.empty() ? std::nullopt : std::optional<double>(solver->time());
  io::HistoryWriter hist(opts.out_dir, s.parts, !s.contacts.empty(), resume);
  const Real h_int =
      s.output.history_interval > 0 ? s.output.history_interval : s.run.end_time / 1000.0;
  std::int64_t last_written = -1;
  auto writeHistory = [&]() {
    if (solver->cycle() == last_written) return;
    last_written = solver->cycle();
    hist.write(*solver, solver->energies(), solver->partSums());
  };
  if (!resume) writeHistory();  // a restart's rows continue the regular samples
  Schedule history_times(h_int, solver->time());
  std::unique_ptr<io::FieldWriter> fields;
  std::optional<Schedule> field_times;
  double field_seconds = 0.0;
  std::int64_t last_field_cycle = -1;
  auto writeFields = [&]() {
    const auto t0 = Clock::now();
    fields->write(*solver);
    field_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    last_field_cycle = solver->cycle();
  };
  if (s.output.field_interval > 0.0) {
    fields = std::make_unique<io::FieldWriter>(opts.out_dir, s, resume);
    field_times.emplace(s.output.field_interval, solver->time());
    if (fields->count() > 0)  // resumed: the next snapshot follows the last one kept
      last_field_cycle = solver->cycle();
    else
      writeFields();
  }

  const auto t_loop = Clock::now();
  auto last_status = t_loop;
  const double status_period = opts.terminal ? 0.25 : s.output.status_interval;
  auto statusText = [&](double elapsed) {
    const double frac = solver->time() / s.run.end_time;
    const double eta = frac > 0 ? elapsed * (1 - frac) / frac : NAN;
    const Energies e = solver->energies();
    std::ostringstream os;
    os << "cycle " << solver->cycle() << "  t " << fmt("%.4e", solver->time()) << " s ("
       << fmt("%.1f", 100 * frac) << "%)  dt " << fmt("%.3e", solver->nextDt()) << " ("
       << solver->limitingDescription() << ")  elapsed " << duration(elapsed) << "  ETA "
       << duration(eta) << "  |E ratio - 1| " << fmt("%.2e", std::fabs(e.ratio - 1));
    return os.str();
  };

  // Restart files: every checkpoint_cycles, every checkpoint_wall_time, on a stop request and
  // at the end.
  std::vector<std::string> checkpoints;
  auto last_checkpoint = Clock::now();
  std::size_t checkpoint_number = 0;
  if (resume) {  // continue the numbering of the folder's restart files
    char probe[32];
    for (;; ++checkpoint_number) {
      std::snprintf(probe, sizeof probe, "restart_%04zu.h5", checkpoint_number);
      if (!fs::exists(opts.out_dir / probe)) break;
    }
  }
  std::int64_t last_checkpoint_cycle = -1;
  auto writeCheckpoint = [&]() {
    char name[32];
    std::snprintf(name, sizeof name, "restart_%04zu.h5", checkpoint_number++);
    solver->writeCheckpoint((opts.out_dir / name).string(), s.deck_hash);
    checkpoints.push_back(name);
    last_checkpoint_cycle = solver->cycle();
    last_checkpoint = Clock::now();
    log.line("  checkpoint " + std::string(name) + " at cycle " + std::to_string(solver->cycle()) +
                 ", t = " + fmt("%.6e", solver->time()) + " s",
             false);
  };
  if (!opts.restart.empty())
    log.line("  restarted from " + opts.restart + " at cycle " + std::to_string(solver->cycle()) +
             ", t = " + fmt("%.6e", solver->time()) + " s");
  StopSignals signals;
  std::string stopped;
  const fs::path stop_file = opts.out_dir / "STOP";

  std::string failure;
  try {
    while (!solver->done()) {
      solver->step();
      if (g_stop_signal != 0) {
        stopped = g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
        break;
      }
      if ((solver->cycle() & 63) == 0 && fs::exists(stop_file)) {
        fs::remove(stop_file);
        stopped = "STOP file";
        break;
      }
      if (s.output.checkpoint_cycles > 0 && solver->cycle() % s.output.checkpoint_cycles == 0)
        writeCheckpoint();
      else if (s.output.checkpoint_wall > 0.0 &&
               std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
                   s.output.checkpoint_wall)
        writeCheckpoint();
      if (history_times.due(solver->time())) {
        writeHistory();
        history_times.advancePast(solver->time());
      }
      if (fields && field_times->due(solver->time())) {
        writeFields();
        field_times->advancePast(solver->time());
      }
      if ((solver->cycle() & 63) == 0) {
        const auto now = Clock::now();
        const double since = std::chrono::duration<double>(now - last_status).count();
        if (since >= status_period) {
          last_status = now;
          const double elapsed = std::chrono::duration<double>(now - t_loop).count();
          if (opts.terminal)
            log.status(statusText(elapsed));
          else
            log.line(statusText(elapsed), false);
        }
      }
    }
  } catch (const NumericalFailure& f) {
    failure = f.what();
    result.exit_code = 3;
  }
  const double loop_s = std::chrono::duration<double>(Clock::now() - t_loop).count();
  if (opts.terminal && !opts.quiet) out << '\n';
  writeHistory();
  hist.flush();
  if (failure.empty() && last_checkpoint_cycle != solver->cycle())
    writeCheckpoint();  // the final state, unless a periodic one just wrote it
  if (!stopped.empty()) {
    result.exit_code = kStoppedExitCode;
    log.line("STOPPED by " + stopped + " at cycle " + std::to_string(solver->cycle()) +
             ", t = " + fmt("%.6e", solver->time()) + " s; continue with --restart " +
             (opts.out_dir / checkpoints.back()).string());
  }
  if (fields && last_field_cycle != solver->cycle())
    writeFields();  // the final state, unless the last snapshot already is it

  result.cycles = solver->cycle();
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  result.ns_per_element_cycle =
      result.cycles > 0 && ne > 0 ? 1e9 * loop_s / (double(result.cycles) * double(ne)) : 0.0;
  result.energies = solver->energies();
  result.state_hash = solver->stateHash();

  if (!failure.empty()) {
    err << "ejecta: numerical failure: " << failure << '\n';
    log.line("NUMERICAL FAILURE: " + failure);
  }
  log.line("done: " + std::to_string(result.cycles) +
           " cycles, t = " + fmt("%.6e", solver->time()) + " s, wall " +
           duration(result.wall_seconds) + " (loop " + duration(loop_s) + "), " +
           fmt("%.1f", result.ns_per_element_cycle) + " ns per element-cycle, energy ratio " +
           fmt("%.6f", result.energies.ratio) + ", state_hash " + result.state_hash);

  nlohmann::json j;
  j["status"] =
      !failure.empty() ? "numerical_failure" : (stopped.empty() ? "completed" : "stopped");
  if (!opts.restart.empty()) j["restarted_from"] = opts.restart;
  j["checkpoints"] = checkpoints;
  if (!failure.empty()) j["failure"] = failure;
  j["version"] = build::kVersion;
  j["commit"] = build::kCommit;
  j["deck"] = s.deck_path;
  j["deck_hash"] = s.deck_hash;
  j["title"] = s.run.title;
  j["backend"] = backendName(opts.backend);
  j["threads"] = threads;
  j["ranks"] = 1;
  j["wall_time_s"] = result.wall_seconds;
  j["loop_time_s"] = loop_s;
  j["cycles"] = result.cycles;
  j["end_time_s"] = solver->time();
  j["ns_per_element_cycle"] = result.ns_per_element_cycle;
  if (np > 0 && result.cycles > 0)
    j["ns_per_particle_cycle"] = 1e9 * loop_s / (double(result.cycles) * double(np));
  else
    j["ns_per_particle_cycle"] = nullptr;
  if (np > 0) {
    const auto& st = solver->neighbors().stats();
    j["neighbours"] = {{"per_particle", double(st.pairs) / double(np)},
                       {"max", st.max_count},
                       {"dropped_by_budget", st.overflow},
                       {"list_builds", st.builds}};
  }
  j["counts"] = {{"nodes", nn},
                 {"elements", ne},
                 {"particles", np},
                 {"eroded_elements", solver->erodedCount()}};
  const Energies& e = result.energies;
  j["energies_J"] = {{"kinetic", e.kinetic},     {"internal", e.internal},
                     {"hourglass", e.hourglass}, {"bulk_viscosity", e.viscous},
                     {"contact", e.contact},     {"external_work", e.external_work},
                     {"total", e.total},         {"energy_ratio", e.ratio}};
  j["energy_balance_error"] = std::fabs(e.ratio - 1.0);
  j["impulse_per_target_Ns"] = nlohmann::json::object();
  for (const auto& r : solver->contact().reports()) {
    j["impulse_per_target_Ns"][r.name] = r.impulse;
    j["contacts"][r.name] = {{"impulse_Ns", r.impulse},
                             {"final_force_N", r.force},
                             {"target_velocity_m_s", r.velocity},
                             {"target_displacement_m", r.displacement},
                             {"max_penetration_m", r.max_penetration},
                             {"searches", r.builds}};
  }
  for (const auto& c : s.contacts) {
    if (c.impulse_reference) j["contacts"][c.name]["impulse_reference_Ns"] = *c.impulse_reference;
  }
  for (const auto& p : solver->contact().probes()) {
    j["cor_probes"][p.name] = {{"inbound_m_s", p.inbound},
                               {"rebound_m_s", p.rebound},
                               {"cor", p.cor()},
                               {"particles", p.ids.size()}};
    log.line("COR probe '" + p.name + "': inbound " + fmt("%.4g", p.inbound) + " m/s, rebound " +
             fmt("%.4g", p.rebound) + " m/s, COR " + fmt("%.4f", p.cor()));
  }
  j["conversion_energy_J"] = 0.0;
  const auto parts = solver->partSums();
  for (std::size_t p = 0; p < parts.size(); ++p)
    j["parts"][s.parts[p].name] = {{"mass_kg", parts[p].mass},
                                   {"kinetic_J", parts[p].kinetic},
                                   {"internal_J", parts[p].internal}};
  {
    const auto& x = solver->nodes().position();
    std::array<Real, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (Index n = 0; n < nn; ++n)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], x[3 * n + a]);
        hi[a] = std::max(hi[a], x[3 * n + a]);
      }
    j["final_bounding_box_m"] = {{"min", lo}, {"max", hi}};
  }
  if (fields)
    j["fields"] = {{"snapshots", fields->count()},
                   {"index", "fields.xdmf"},
                   {"seconds", field_seconds},
                   {"last_snapshot_bytes", fields->lastBytes()}};
  j["state_hash"] = result.state_hash;
  writeJsonAtomically(opts.out_dir / "summary.json", j);
  log.line("results in " + fs::absolute(opts.out_dir).string() +
           " (summary.json, glstat.csv, matsum.csv" +
           std::string(s.contacts.empty() ? "" : ", rcforc.csv") +
           std::string(fields ? ", fields.xdmf + fields_*.h5" : "") + ", log.txt)");
  log.flush();
  return result;
}

}  // namespace ejecta::driver
