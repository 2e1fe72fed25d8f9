/// \file
/// Hybrid FEM-SPH costs (issue 15): the per-cycle cost of bonded particles (a 16 x 16 x 8 steel
/// slab of 1 mm elements as a transition zone, nq = 2: 16,384 bonded particles) with no free
/// particle, with a free block far away and with the block resting on the slab, against the
/// plain slab; and the cost of a conversion event per converted element (births for an
/// uncoupled part, releases for an adaptable one), as the converting step less a plain step.
#include <benchmark/benchmark.h>

#include <chrono>
#include <sstream>

#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"

namespace {

using namespace ejecta;

enum SlabVariant {
  kPlain = 0,
  kBonded = 1,
  kBondedFarBlock = 2,
  kPlainFarBlock = 3,
  kBondedNear = 4
};

std::string slabDeck(int variant) {
  std::ostringstream d;
  d << "[run]\nend_time = 1\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
    << "youngs_modulus = 200e9\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"slab\"\nmaterial = \"steel\"\n";
  const bool bonded = variant == kBonded || variant == kBondedFarBlock || variant == kBondedNear;
  if (bonded) d << "conversion = { nq = 2, zone = \"transition\" }\n";
  d << "[[mesh]]\ngenerator = \"box\"\npart = \"slab\"\nmin = [0, 0, -0.008]\n"
    << "max = [0.016, 0.016, 0]\ncells = [16, 16, 8]\n"
    << "[[initial_velocity]]\npart = \"slab\"\nangular_velocity = [0, 0, 200]\n"
    << "center = [0.008, 0.008, 0]\n";
  if (variant >= kBondedFarBlock) {
    // 8 x 8 x 4 particles of 0.5 mm: resting on the slab, or 20 mm above it.
    const double z0 = variant == kBondedNear ? 0.0 : 0.02;
    d << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
      << "[[particles]]\npart = \"block\"\ngenerator = \"box\"\nmin = [0.006, 0.006, " << z0
      << "]\nmax = [0.01, 0.01, " << z0 + 0.002 << "]\nspacing = 0.0005\n";
  }
  return d.str();
}

std::unique_ptr<driver::Solver> makeFrom(const std::string& text, int threads) {
  io::Deck deck = io::Deck::fromString(text, "bench.toml");
  static std::vector<std::unique_ptr<scene::Scene>> keep;  // the solver refers to its scene
  keep.push_back(std::make_unique<scene::Scene>(scene::buildScene(deck)));
  return driver::makeSolver(*keep.back(),
                            threads == 0 ? driver::Backend::Serial : driver::Backend::OpenMP,
                            threads == 0 ? 1 : threads);
}

void BM_BondedCycle(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  auto solver = makeFrom(slabDeck(variant), threads);
  for (int k = 0; k < 5; ++k) solver->step();
  for (auto _ : state) solver->step();
  const double ne = double(solver->hexes().size());
  state.counters["ns_per_element_cycle"] =
      benchmark::Counter(double(state.iterations()) * ne * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["particles"] = double(solver->particles().size());
  static const char* const kNames[] = {
      "plain slab", "bonded slab, no free particle", "bonded slab, free block 20 mm away",
      "plain slab, free block 20 mm away", "bonded slab, free block resting on it"};
  state.SetLabel(std::string(kNames[variant]) + ", " +
                 (threads == 0 ? "serial" : "openmp x" + std::to_string(threads)));
}
BENCHMARK(BM_BondedCycle)
    ->ArgsProduct({{kPlain, kBonded, kBondedFarBlock, kPlainFarBlock, kBondedNear}, {0, 2}})
    ->Unit(benchmark::kMicrosecond);

/// A 16 x 16 x 8 block converting at 1 us (nq = 2), uncoupled (births) or adaptable (release).
std::string convertingDeck(bool adaptable) {
  std::ostringstream d;
  d << "[run]\nend_time = 1\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
    << "youngs_modulus = 200e9\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
    << "conversion = { nq = 2, failure_time = 1e-6, zone = \""
    << (adaptable ? "adaptable" : "uncoupled") << "\" }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\n"
    << "max = [0.016, 0.016, 0.008]\ncells = [16, 16, 8]\n"
    << "[[initial_velocity]]\npart = \"block\"\nvelocity = [10, 0, 0]\n";
  return d.str();
}

/// Wall time of the step that converts every element less that of the step after it (the same
/// particles and elements, no conversion), per converted element: the births or releases, the
/// mass move, the list rebuild. Set-up outside the timing.
void BM_ConversionEvent(benchmark::State& state) {
  const bool adaptable = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  double extra = 0.0;
  auto timedStep = [](driver::Solver& s) {
    const auto t0 = std::chrono::steady_clock::now();
    s.step();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (auto _ : state) {
    state.PauseTiming();
    auto solver = makeFrom(convertingDeck(adaptable), threads);
    double converting = 0.0;
    while (solver->time() < 1e-6) converting = timedStep(*solver);
    extra += converting - timedStep(*solver);
    state.ResumeTiming();
  }
  const double ne = 16.0 * 16.0 * 8.0;
  state.counters["ns_per_converted_element"] = 1e9 * extra / (double(state.iterations()) * ne);
  state.SetLabel(std::string(adaptable ? "adaptable (release)" : "uncoupled (births)") +
                 ", nq = 2, " + (threads == 0 ? "serial" : "openmp x" + std::to_string(threads)));
}
BENCHMARK(BM_ConversionEvent)
    ->ArgsProduct({{0, 1}, {0, 2}})
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
