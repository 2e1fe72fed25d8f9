/// \file
/// SPH cycle cost: ns per particle-cycle (neighbour upkeep, velocity gradient, material, forces,
/// integration) on an n^3 lattice block of steel spinning slowly (so lists age and get rebuilt),
/// at about 60 and 150 neighbours, and with a mixed-h minority (5 % of the particles, CSLH 8
/// against 1.2); and the neighbour-list build alone.
#include <benchmark/benchmark.h>

#include "perf/bench_common.hpp"

#include <sstream>

#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"

namespace {

using namespace ejecta;

enum Variant { kUniform60 = 0, kUniform150 = 1, kMixed = 2 };

std::string blockDeck(int n, int variant) {
  const double dx = 1e-3, L = n * dx;
  std::ostringstream d;
  d.precision(17);
  d << "[run]\nend_time = 1\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
    << "youngs_modulus = 200e9\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"bulk\"\nmaterial = \"steel\"\nsph = { cslh = "
    << (variant == kUniform150 ? 1.75 : 1.2) << " }\n";
  auto block = [&](const char* part, double x0, double x1, int cells) {
    d << "[[particles]]\npart = \"" << part << "\"\ngenerator = \"box\"\nmin = [" << x0 << ", 0, 0]"
      << "\nmax = [" << x1 << ", " << L << ", " << L << "]\ncells = [" << cells << ", " << n << ", "
      << n << "]\n";
  };
  if (variant == kMixed) {
    // A slab of 5 % of the particles with CSLH 8 (the explosive's), the rest CSLH 1.2.
    const int m = n / 20 > 0 ? n / 20 : 1;
    d << "[[part]]\nname = \"wide\"\nmaterial = \"steel\"\nsph = { cslh = 8, memory = 250 }\n";
    block("wide", 0.0, m * dx, m);
    block("bulk", m * dx, L, n - m);
  } else {
    block("bulk", 0.0, L, n);
  }
  d << "[[initial_velocity]]\npart = \"bulk\"\nangular_velocity = [0, 0, 200]\ncenter = [" << L / 2
    << ", " << L / 2 << ", 0]\n";
  return d.str();
}

std::unique_ptr<driver::Solver> makeBlock(const scene::Scene& s, int threads) {
  return driver::makeSolver(s, threads == 0 ? driver::Backend::Serial : driver::Backend::OpenMP,
                            threads == 0 ? 1 : threads);
}

void BM_SphCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int variant = static_cast<int>(state.range(2));
  io::Deck deck = io::Deck::fromString(blockDeck(n, variant), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = makeBlock(s, threads);
  for (int k = 0; k < 5; ++k) solver->step();
  const std::int64_t builds0 = solver->neighbors().stats().builds;
  const std::int64_t second0 = solver->neighbors().stats().second_passes;
  for (auto _ : state) solver->step();
  const double np = double(solver->particles().size());
  const auto& st = solver->neighbors().stats();
  state.counters["ns_per_particle_cycle"] =
      benchmark::Counter(double(state.iterations()) * np * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_pair"] =
      benchmark::Counter(double(state.iterations()) * double(st.pairs) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["neighbours"] = double(st.pairs) / np;
  state.counters["particles"] = np;
  state.counters["list_builds"] = double(st.builds - builds0);
  state.counters["list_second_passes"] = double(st.second_passes - second0);  // (D-80)
  static const char* const kNames[] = {"uniform ~60", "uniform ~150", "mixed h (5% x7)"};
  state.SetLabel(std::string(kNames[variant]) + ", " +
                 (threads == 0 ? "serial" : "openmp x" + std::to_string(threads)));
}

void BM_NeighborBuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int variant = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  io::Deck deck = io::Deck::fromString(blockDeck(n, variant), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = makeBlock(s, threads);
  sph::NeighborSearch search;
  const ParticleState& P = solver->particles();
  std::vector<Index> memory(s.parts.size(), 250);
  const sph::Periodic none{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  // One build first: the lists and grids are allocated once in a run and rebuilt into (the
  // timed builds are those rebuilds, not the first touch of fresh memory).
  search.build<DefaultExecutionSpace>(P.position(), P.smoothingLength(), P.part(), P.status(),
                                      P.globalId(), memory, 0.4 * 1.2e-3, none);
  for (auto _ : state)
    search.build<DefaultExecutionSpace>(P.position(), P.smoothingLength(), P.part(), P.status(),
                                        P.globalId(), memory, 0.4 * 1.2e-3, none);
  state.counters["ns_per_particle"] =
      benchmark::Counter(double(state.iterations()) * double(P.size()) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["neighbours"] = double(search.stats().pairs) / double(P.size());
}

// A real scene per listed pair against the lattice (issue 19: within 1.5x): the small V-plate
// land mine bed (inputs/landmine/small_v_plate.toml) all SPH from the start, as the land mine
// findings' all-SPH run (run.method = "sph": every element converted at t = 0, plain SPH, CSLH
// 1.2), at nq = 3 (27 particles per element: about 18,600 particles of sand and C-4, the charge
// detonating, the V-plate above): 60 cycles after 5, the whole cycle (lists, contact, plate)
// over the pairs listed in those cycles.
void BM_SphScene(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  io::Deck deck =
      io::Deck::fromFile(std::string(EJECTA_SOURCE_DIR) + "/inputs/landmine/small_v_plate.toml");
  for (const char* o :
       {"run.method=\"sph\"", "part.soil.conversion.nq=3", "part.charge.conversion.nq=3",
        "part.charge.sph.cslh=1.2", "part.charge.sph.gradient_correction=false",
        "part.soil.sph.gradient_correction=false"})
    deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  constexpr int kWarm = 5, kCycles = 60;
  double pairs = 0, particle_cycles = 0, builds = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto solver = makeBlock(s, threads);
    for (int k = 0; k < kWarm; ++k) solver->step();
    const std::int64_t builds0 = solver->neighbors().stats().builds;
    state.ResumeTiming();
    for (int k = 0; k < kCycles; ++k) {
      solver->step();
      pairs += double(solver->neighbors().stats().pairs);
      particle_cycles += double(solver->particles().size());
    }
    builds += double(solver->neighbors().stats().builds - builds0);
  }
  state.counters["ns_per_pair"] =
      benchmark::Counter(pairs * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_particle_cycle"] = benchmark::Counter(
      particle_cycles * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["neighbours"] = pairs / particle_cycles;
  state.counters["particles"] = particle_cycles / (double(state.iterations()) * kCycles);
  state.counters["list_builds_per_cycle"] = builds / (double(state.iterations()) * kCycles);
  state.SetLabel("all-SPH V-plate bed, nq 3, " +
                 (threads == 0 ? std::string("serial") : "openmp x" + std::to_string(threads)));
}

BENCHMARK(BM_SphCycle)
    ->ArgsProduct({{16, 32}, {1, 2}, {kUniform60, kUniform150, kMixed}})
    ->ArgNames({"n", "threads", "variant"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(1.0));
BENCHMARK(BM_NeighborBuild)
    ->ArgsProduct({{32}, {kUniform60, kMixed}, {1, 2}})
    ->ArgNames({"n", "variant", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(1.0));

BENCHMARK(BM_SphScene)
    ->ArgsProduct({{1, 2}})
    ->ArgNames({"threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
