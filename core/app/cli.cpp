/// \file
/// Command-line front end (CLI11): parses, validates the deck completely, then runs.
#include "core/app/cli.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "backends/execution.hpp"
#include "core/driver/run.hpp"
#include "core/io/deck.hpp"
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
}  // namespace

int ejectaMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err,
               bool terminal) {
  CLI::App cli{"Ejecta: explicit all-Lagrangian hybrid FEM-SPH for buried-charge loading",
               "ejecta"};
  cli.require_subcommand(0, 1);
  bool version = false;
  cli.add_flag("--version", version, "print the version and exit");

  std::string deck_path, out_dir, backend_name(DefaultExecutionSpace::name);
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false;
  CLI::App* run = cli.add_subcommand("run", "run a deck");
  run->add_option("deck", deck_path, "TOML deck")->required();
  run->add_option("--out", out_dir, "output folder (default: out/<deck name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: all)")
      ->check(CLI::Range(1, 4096));
  run->add_option("--backend", backend_name, "serial or openmp")
      ->check(CLI::IsMember({"serial", "openmp"}));
  run->add_option("--set", overrides, "override a deck value: key.path=value (repeatable)");
  run->add_flag("--quiet", quiet, "no progress lines");
  run->add_option("--restart", "restart file (not yet supported)");

  std::string check_path;
  std::vector<std::string> check_overrides;
  CLI::App* check = cli.add_subcommand("check", "validate a deck without running it");
  check->add_option("deck", check_path, "TOML deck")->required();
  check->add_option("--set", check_overrides, "override a deck value: key.path=value");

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
  if (!*run && !*check) {
    out << cli.help();
    return kBadInput;
  }
  try {
    if (*check) {
      const scene::Scene s = loadScene(check_path, check_overrides);
      auto solver = driver::makeSolver(s, driver::Backend::Serial, 1);
      out << check_path << ": ok: " << s.mesh.nodeCount() << " nodes, " << s.mesh.elementCount()
          << " hexahedra, " << s.parts.size() << " part(s), initial dt " << solver->nextDt()
          << " s\n";
      return 0;
    }
    if (run->count("--restart")) {
      err << "ejecta: error: --restart is not supported yet (restart files arrive with the "
             "field-output issue)\n";
      return kBadInput;
    }
    const scene::Scene s = loadScene(deck_path, overrides);
    driver::RunOptions opts;
    opts.out_dir = out_dir.empty()
                       ? std::filesystem::path("out") / std::filesystem::path(deck_path).stem()
                       : std::filesystem::path(out_dir);
    opts.backend = backend_name == "serial" ? driver::Backend::Serial : driver::Backend::OpenMP;
    opts.threads = threads;
    opts.terminal = terminal;
    opts.quiet = quiet;
    return driver::runScene(s, opts, out, err).exit_code;
  } catch (const io::DeckError& e) {
    err << e.what() << '\n';
    return kBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    err << "ejecta: error: " << e.what() << '\n';
    return kBadInput;
  } catch (const driver::NumericalFailure& e) {  // in the set-up pass, before the output exists
    err << "ejecta: numerical failure: " << e.what() << '\n';
    return 3;
  }
}

}  // namespace ejecta::app
