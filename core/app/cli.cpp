/// \file
/// Command-line front end (CLI11): parses, validates the deck completely, then runs.
#include "core/app/cli.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "backends/execution.hpp"
#include "core/app/paraview_views.hpp"
#include "core/app/plot_scripts.hpp"
#include "core/diagnostics/memory_report.hpp"
#include "core/driver/cost_estimate.hpp"
#include "core/driver/run.hpp"
#include "core/io/deck.hpp"
#include "core/parallel/distributed_run.hpp"
#include "core/scene/scene_builder.hpp"
#include "ejecta_version.hpp"

namespace ejecta::app {

namespace {
constexpr int kBadInput = 2;

scene::Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
  io::Deck deck = io::Deck::fromFile(path);
  for (const auto& o : overrides) deck.applyOverride(o);
  return scene::buildScene(deck);
}

/// What `check` adds after its first line: particles (bonded), state memory, what limits the
/// initial step, and a cost estimate: cycles >= end time / initial step (the step usually falls
/// as the run deforms), times the wall time of a few cycles timed here (serial, one thread).
void reportCost(driver::Solver& solver, const scene::Scene& s, Real dt0, bool memory_table,
                std::ostream& out) {
  const ParticleState& P = solver.particles();
  char buf[160];
  out << "  particles: " << P.size() << " (" << P.countWithStatus(kParticleBonded) << " bonded)\n";
  std::snprintf(buf, sizeof buf, "  state: %.1f MiB\n", double(solver.state().bytes()) / 1048576.0);
  out << buf << "  initial dt limited by " << solver.limitingDescription() << "\n";
  if (!(dt0 > 0.0)) return;
  solver.step();  // the first step sets up lists; time the next ones
  double wall = 0.0;
  int timed = 0;
  while (timed < 5 && wall < 2.0 && solver.time() < s.run.end_time) {
    const auto t0 = std::chrono::steady_clock::now();
    solver.step();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++timed;
  }
  out << driver::costEstimate(s, dt0, timed > 0 ? wall / timed : 0.0, timed, "serial",
                              driver::particleCosts(s, P, driver::Backend::Serial, 1))
      << "\n";
  // Memory after those cycles (lists built, systems allocated), from every array's label.
  out << diagnostics::memoryReport(solver.hexes().size(), P.size());
  if (memory_table) out << diagnostics::memoryTable(solver.hexes().size(), P.size());
}

/// Runs the deck once per damping value of one contact and writes COR vs VDC (CSV, and a PNG
/// when python3-matplotlib is installed). Returns the exit code.
int corSweep(const std::string& deck_path, const std::vector<std::string>& overrides,
             const std::string& contact, const std::string& probe,
             const std::vector<double>& damping, const std::filesystem::path& out_dir,
             std::ostream& out, std::ostream& err) {
  struct Row {
    double vdc, inbound, rebound, cor;
  };
  std::vector<Row> rows;
  for (double vdc : damping) {
    std::vector<std::string> o = overrides;
    std::ostringstream set;
    set.precision(17);
    set << "contact." << contact << ".damping=" << vdc;
    o.push_back(set.str());
    const scene::Scene s = loadScene(deck_path, o);
    if (s.cor_probes.empty())
      throw io::DeckError(deck_path + ":1:1: error: cor-sweep needs a [[cor_probe]] in the deck");
    auto solver = driver::makeSolver(s, driver::Backend::OpenMP, 0);
    while (!solver->done()) solver->step();
    const auto& probes = solver->contact().probes();
    std::size_t k = 0;
    if (!probe.empty()) {
      while (k < probes.size() && probes[k].name != probe) ++k;
      if (k == probes.size())
        throw io::DeckError(deck_path + ":1:1: error: no [[cor_probe]] named '" + probe + "'");
    }
    rows.push_back({vdc, probes[k].inbound, probes[k].rebound, probes[k].cor()});
    out << "VDC " << vdc << " %: COR " << probes[k].cor() << '\n';
  }
  std::filesystem::create_directories(out_dir);
  const auto csv = out_dir / "cor_vs_damping.csv";
  {
    std::ofstream f(csv);
    f.precision(10);
    f << "damping_percent,inbound_m_s,rebound_m_s,cor,oscillator_cor\n";
    for (const Row& r : rows) {
      const double z = r.vdc / 100.0;
      const double e = z < 1.0 ? std::exp(-M_PI * z / std::sqrt(1.0 - z * z)) : 0.0;
      f << r.vdc << ',' << r.inbound << ',' << r.rebound << ',' << r.cor << ',' << e << '\n';
    }
  }
  out << "wrote " << csv.string() << '\n';
  const std::string png = (out_dir / "cor_vs_damping.png").string();
  if (runPlotScript(out_dir, "plot_cor.py", kCorPlot, "'" + csv.string() + "' '" + png + "'"))
    out << "wrote " << png << '\n';
  else
    err << "ejecta: note: no PNG (needs /usr/bin/python3 with matplotlib: apt-get install "
           "python3-matplotlib); the CSV is complete\n";
  return 0;
}
/// `ejecta run`'s options.
struct RunArgs {
  std::string deck, out_dir, backend{DefaultExecutionSpace::name}, restart;
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false, restart_changed_deck = false;

  CLI::App* define(CLI::App& cli) {
    CLI::App* run = cli.add_subcommand("run", "run a deck");
    run->add_option("deck", deck, "TOML deck")->required();
    run->add_option("--out", out_dir, "output folder (default: out/<deck name>)");
    run->add_option("--threads", threads, "OpenMP threads (default: all)")
        ->check(CLI::Range(1, 4096));
    run->add_option("--backend", backend, "serial or openmp")
        ->check(CLI::IsMember({"serial", "openmp"}));
    run->add_option("--set", overrides, "override a deck value: key.path=value (repeatable)");
    run->add_flag("--quiet", quiet, "no progress lines");
    run->add_option("--restart", restart, "continue from a restart file (restart_NNNN.h5)");
    run->add_flag("--restart-changed-deck", restart_changed_deck,
                  "accept a restart file written by a different deck (deliberate changes)");
    return run;
  }

  int execute(std::ostream& out, std::ostream& err, bool terminal) const {
    const scene::Scene s = loadScene(deck, overrides);
    driver::RunOptions opts;
    opts.out_dir = out_dir.empty()
                       ? std::filesystem::path("out") / std::filesystem::path(deck).stem()
                       : std::filesystem::path(out_dir);
    opts.backend = backend == "serial" ? driver::Backend::Serial : driver::Backend::OpenMP;
    opts.threads = threads;
    opts.terminal = terminal;
    opts.quiet = quiet;
    opts.restart = restart;
    opts.restart_changed_deck = restart_changed_deck;
    return parallel::runOnRanks(s, opts, out, err).exit_code;
  }
};

/// `ejecta check`'s options.
struct CheckArgs {
  std::string deck;
  std::vector<std::string> overrides;
  bool memory = false;
  int threads = 1;

  CLI::App* define(CLI::App& cli) {
    CLI::App* check = cli.add_subcommand("check", "validate a deck without running it");
    check->add_option("deck", deck, "TOML deck")->required();
    check->add_option("--set", overrides, "override a deck value: key.path=value");
    check->add_flag("--memory", memory, "list every array's bytes per element or particle");
    // (the element pass keeps more corner forces stored with more threads: D-82)
    check->add_option("--threads", threads, "threads the timed cycles and the memory are for")
        ->check(CLI::PositiveNumber);
    return check;
  }

  int execute(std::ostream& out) const {
    const scene::Scene s = loadScene(deck, overrides);
    auto solver = threads > 1 ? driver::makeSolver(s, driver::Backend::OpenMP, threads)
                              : driver::makeSolver(s, driver::Backend::Serial, 1);
    const Real dt0 = solver->nextDt();
    out << deck << ": ok: " << s.mesh.nodeCount() << " nodes, " << s.mesh.elementCount()
        << " hexahedra, " << s.parts.size() << " part(s), initial dt " << dt0 << " s\n";
    reportCost(*solver, s, dt0, memory, out);
    return 0;
  }
};

/// `ejecta cor-sweep`'s options.
struct SweepArgs {
  std::string deck, contact, probe, out_dir;
  std::vector<double> damping;
  std::vector<std::string> overrides;

  CLI::App* define(CLI::App& cli) {
    CLI::App* sweep = cli.add_subcommand(
        "cor-sweep", "run a deck over contact damping values and write COR vs VDC (CSV, PNG)");
    sweep->add_option("deck", deck, "TOML deck with a [[cor_probe]]")->required();
    sweep->add_option("--contact", contact, "the [[contact]] whose damping varies")->required();
    sweep->add_option("--damping", damping, "VDC values (% of critical), comma-separated")
        ->required()
        ->delimiter(',')
        ->check(CLI::Range(0.0, 100.0));
    sweep->add_option("--probe", probe, "the [[cor_probe]] to read (default: the first)");
    sweep->add_option("--out", out_dir, "output folder (default: out/<deck name>_cor)");
    sweep->add_option("--set", overrides, "override a deck value: key.path=value");
    return sweep;
  }

  int execute(std::ostream& out, std::ostream& err) const {
    const std::filesystem::path dir =
        out_dir.empty()
            ? std::filesystem::path("out") / (std::filesystem::path(deck).stem().string() + "_cor")
            : std::filesystem::path(out_dir);
    return corSweep(deck, overrides, contact, probe, damping, dir, out, err);
  }
};

/// `ejecta plot`'s options.
struct PlotArgs {
  std::string dir;

  CLI::App* define(CLI::App& cli) {
    CLI::App* plot = cli.add_subcommand(
        "plot", "write PNG plots of a run's output folder (energies, impulse, particle count)");
    plot->add_option("outdir", dir, "output folder of a run")->required();
    return plot;
  }

  int execute(std::ostream& out, std::ostream& err) const {
    const std::filesystem::path d(dir);
    if (!std::filesystem::exists(d / "glstat.csv")) {
      err << "ejecta: error: " << dir << " holds no glstat.csv (not a run's output folder)\n";
      return kBadInput;
    }
    if (!runPlotScript(d, "plot_run.py", kRunPlots, "'" + d.string() + "'")) {
      err << "ejecta: error: plotting needs /usr/bin/python3 with matplotlib (apt-get install "
             "python3-matplotlib)\n";
      return 1;
    }
    std::string made;
    for (const char* png :
         {"energies.png", "parts.png", "impulse.png", "nodout.png", "particles.png"})
      if (std::filesystem::exists(d / png)) made += (made.empty() ? "" : ", ") + std::string(png);
    out << "wrote the plots into " << d.string() << " (" << made << "; plots.json lists them)\n";
    return 0;
  }
};

/// `ejecta paraview`'s options.
struct ParaviewArgs {
  std::string dir;

  CLI::App* define(CLI::App& cli) {
    CLI::App* pv = cli.add_subcommand(
        "paraview",
        "render a run's last snapshot with pvpython: structure by plastic strain, particles "
        "by speed, a section through the symmetry plane (PNG) and a ParaView state file");
    pv->add_option("outdir", dir, "output folder of a run with field output")->required();
    return pv;
  }
  int execute(std::ostream& out, std::ostream& err) const { return paraviewViews(dir, out, err); }
};

/// f(), with every failure a command can end in turned into its message and exit code.
template <class F>
int reportingFailures(std::ostream& err, F&& f) {
  try {
    return f();
  } catch (const io::DeckError& e) {
    err << e.what() << '\n';
    return kBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    err << "ejecta: error: " << e.what() << '\n';
    return kBadInput;
  } catch (const NumericalFailure& e) {  // in the set-up pass, before the output exists
    err << "ejecta: numerical failure: " << e.what() << '\n';
    return 3;
  } catch (const std::bad_alloc&) {
    err << "ejecta: error: out of memory while setting up or running the scene (fewer elements "
           "or particles, or a machine with more memory)\n";
    return kBadInput;
  } catch (const std::exception& e) {  // a defect: say so instead of aborting
    err << "ejecta: internal error: " << e.what() << " (please report it with the deck)\n";
    return 1;
  }
}

}  // namespace

int ejectaMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err,
               bool terminal) {
  CLI::App cli{"Ejecta: explicit all-Lagrangian hybrid FEM-SPH for buried-charge loading",
               "ejecta"};
  cli.require_subcommand(0, 1);
  bool version = false;
  cli.add_flag("--version", version, "print the version and exit");
  RunArgs run_args;
  CheckArgs check_args;
  SweepArgs sweep_args;
  PlotArgs plot_args;
  ParaviewArgs paraview_args;
  const CLI::App* run = run_args.define(cli);
  const CLI::App* check = check_args.define(cli);
  const CLI::App* sweep = sweep_args.define(cli);
  const CLI::App* plot = plot_args.define(cli);
  const CLI::App* paraview = paraview_args.define(cli);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    out << cli.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    err << "ejecta: error: " << e.what() << "\n"
        << "run 'ejecta --help' for usage\n";
    return kBadInput;
  }
  if (version) {
    out << "ejecta " << build::kVersion << " (commit " << build::kCommit << ", "
        << build::kBuildType << ")\n";
    return 0;
  }
  return reportingFailures(err, [&]() {
    if (*check) return check_args.execute(out);
    if (*plot) return plot_args.execute(out, err);
    if (*paraview) return paraview_args.execute(out, err);
    if (*sweep) return sweep_args.execute(out, err);
    if (*run) return run_args.execute(out, err, terminal);
    out << cli.help();
    return kBadInput;
  });
}

}  // namespace ejecta::app
