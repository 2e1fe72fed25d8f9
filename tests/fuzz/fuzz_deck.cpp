/// \file
/// Fuzz target over the whole input path: deck text -> parse -> scene -> solver set-up -> up to
/// 20 cycles -> the health checks. A rejected deck (io::DeckError, exit 2) and a numerical
/// failure (exit 3) are answers; a crash, a hang, a sanitizer report or any other exception is
/// a defect. Sizes are capped so that each input runs in milliseconds: 64 KiB of text, a
/// 64 MiB memory budget for the generators, 3,000 elements plus particles (20 cycles of 13,000
/// SPH particles took 22 s under the sanitizers and coverage: a timeout, not a defect).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/diagnostics/numerical_failure.hpp"
#include "core/driver/health.hpp"
#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/mesh_reader.hpp"
#include "core/scene/scene_builder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ejecta;
  if (size > 64 * 1024) return 0;
  scene::setMemoryBudget(64.0 * 1024 * 1024);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    io::Deck deck = io::Deck::fromString(text, "fuzz.toml");
    deck.applyOverride("run.max_cycles=20");
    const scene::Scene s = scene::buildScene(deck);
    if (s.mesh.elementCount() + s.particles.size() > 3000) return 0;
    auto solver = driver::makeSolver(s, driver::Backend::Serial, 1);
    driver::HealthMonitor health(s);
    health.atStart(*solver);
    while (!solver->done()) solver->step();
    io::HistoryRow row;
    row.time = solver->time();
    row.dt = solver->nextDt();
    row.cycle = solver->cycle();
    row.energies = solver->energies();
    row.parts = solver->partSums();
    health.atSample(*solver, row);
    (void)solver->stateHash();
  } catch (const io::DeckError&) {
  } catch (const NumericalFailure&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_deck: uncaught %s\n", e.what());
    std::abort();
  }
  return 0;
}
