/// \file
/// Contact cost per slave per cycle: a layer of n x n particles resting 0.2 thickness deep on a
/// plate of (n/4)^2 segments (every slave in contact: the worst case), the force pass alone
/// (lists current) and the search plus force pass (lists invalidated every call). The plate is
/// rigid, or deformable (steel): then every slave's force is also gathered onto the face nodes.
#include <benchmark/benchmark.h>

#include "perf/bench_common.hpp"

#include <sstream>

#include "core/contact/contact_system.hpp"
#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"

namespace {

using namespace ejecta;

std::string layerDeck(int n, bool deformable) {
  const double s = 1e-3, L = n * s;
  std::ostringstream d;
  d.precision(17);
  d << "[run]\nend_time = 1\n"
    << "[[material]]\nname = \"steel\"\n"
    << (deformable ? "model = \"elastic\"\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\n"
                   : "model = \"rigid\"\n")
    << "density = 7850\n"
    << "[[material]]\nname = \"sand\"\nmodel = \"elastic\"\ndensity = 1600\n"
    << "youngs_modulus = 1e8\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"plate\"\nmaterial = \"steel\"\n"
    << "[[part]]\nname = \"sand\"\nmaterial = \"sand\"\nsph = { cslh = 0.3 }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"plate\"\nmin = [0, 0, -0.004]\nmax = [" << L << ", "
    << L << ", 0]\ncells = [" << n / 4 << ", " << n / 4
    << ", 1]\n"
    // Particle centres at 0.4 s above the plate: thickness 0.5 s, so 0.1 s (0.2 t) deep.
    << "[[particles]]\npart = \"sand\"\ngenerator = \"box\"\nmin = [0, 0, " << -0.1 * s
    << "]\nmax = [" << L << ", " << L << ", " << 0.9 * s << "]\ncells = [" << n << ", " << n
    << ", 1]\nvelocity = [0, 0, -10]\n"
    << "[[contact]]\nname = \"layer\"\nsurface = \"plate\"\nparticles = [\"sand\"]\ndamping = 20\n";
  return d.str();
}

template <class Exec>
void run(benchmark::State& state, bool search, bool deformable = false) {
  const int n = static_cast<int>(state.range(0));
  io::Deck deck = io::Deck::fromString(layerDeck(n, deformable), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = driver::makeSolver(
      s, std::is_same_v<Exec, Serial> ? driver::Backend::Serial : driver::Backend::OpenMP,
      static_cast<int>(state.range(1)));
  contact::ContactSystem c;
  c.setup(s, solver->nodes(), solver->particles(), {});  // no [[target]]
  const Real dt = 1e-7;
  c.update<Exec>(solver->nodes(), solver->particles(), dt, 0.0);
  for (auto _ : state) {
    if (search) c.invalidate();
    c.update<Exec>(solver->nodes(), solver->particles(), dt, dt);
  }
  const double slaves = double(solver->particles().size());
  state.counters["ns_per_slave"] =
      benchmark::Counter(double(state.iterations()) * slaves * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["slaves"] = slaves;
  state.counters["in_contact"] = double(c.reports()[0].active);
  state.SetLabel(std::string(search ? "search + force" : "force") +
                 (deformable ? " (deformable plate)" : "") + ", " +
                 (std::is_same_v<Exec, Serial> ? "serial" : "openmp x") +
                 (std::is_same_v<Exec, Serial> ? "" : std::to_string(state.range(1))));
}

void BM_ContactForce(benchmark::State& state) {
  if (state.range(1) == 0)
    run<Serial>(state, false);
  else
    run<DefaultExecutionSpace>(state, false);
}
void BM_ContactForceDeformable(benchmark::State& state) {
  if (state.range(1) == 0)
    run<Serial>(state, false, true);
  else
    run<DefaultExecutionSpace>(state, false, true);
}
void BM_ContactSearchAndForce(benchmark::State& state) {
  if (state.range(1) == 0)
    run<Serial>(state, true);
  else
    run<DefaultExecutionSpace>(state, true);
}

BENCHMARK(BM_ContactForce)
    ->ArgsProduct({{100, 316, 1000}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(0.5));
BENCHMARK(BM_ContactForceDeformable)
    ->ArgsProduct({{100, 316, 1000}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(0.5));
BENCHMARK(BM_ContactSearchAndForce)
    ->ArgsProduct({{100, 316, 1000}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(0.5));

}  // namespace

BENCHMARK_MAIN();
