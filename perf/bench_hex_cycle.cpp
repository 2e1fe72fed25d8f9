/// \file
/// One full explicit hexahedron cycle (node gather + integration, kinematics, J2 material,
/// corner forces, hourglass, bulk viscosity, dt reduction) on n^3 cubes, 1 and 2 threads.
/// Figure of merit: ns per element-cycle; also state bytes per element.
#include <benchmark/benchmark.h>

#include "perf/bench_common.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <vector>

#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"
#include "ejecta_version.hpp"

namespace {

using namespace ejecta;

/// Materials of the benchmark (third argument).
enum BenchMaterial { kSteel = 0, kSoil = 1, kExplosive = 2 };

const char* materialToml(int m) {
  switch (m) {
    case kSoil:  // moist sand, three-spring builder: compaction EOS + pressure-dependent strength
      return "model = \"three_spring_soil\"\ndry_density = \"1.55 g/cm^3\"\nmoisture = 0.07\n";
    case kExplosive:  // C-4, programmed burn lit on the base plane
      return "model = \"high_explosive\"\npreset = \"C-4\"\n";
    default:
      return "model = \"elastic_plastic\"\ndensity = \"7850 kg/m^3\"\n"
             "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\nyield_stress = \"250 MPa\"\n"
             "tangent_modulus = \"1 GPa\"\n";
  }
}

/// A cube crushed at 50 m/s from the top: for steel, plastic flow, hourglass and bulk viscosity
/// are all active after a few hundred cycles; the soil compacts; the explosive burns from its
/// base (the front crosses the cube in about 100 cycles).
std::string cubeDeck(int n, int material) {
  std::ostringstream d;
  d << "[run]\nend_time = \"1 s\"\n"
    << "[[material]]\nname = \"steel\"\n"
    << materialToml(material) << "[[part]]\nname = \"cube\"\nmaterial = \"steel\"\n"
    << "hourglass = { form = \"viscous\", coefficient = 0.1 }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"cube\"\nmin = [0, 0, 0]\n"
    << "max = [\"100 mm\", \"100 mm\", \"100 mm\"]\ncells = [" << n << ", " << n << ", " << n
    << "]\n"
    << "[[node_set]]\nname = \"base\"\nplane = { axis = \"z\", at = \"0 mm\" }\n"
    << "[[node_set]]\nname = \"top\"\nplane = { axis = \"z\", at = \"100 mm\" }\n"
    << "[[boundary]]\nnode_set = \"base\"\nfix = [\"z\"]\n"
    << "[[boundary]]\nnode_set = \"top\"\nvelocity = { z = \"-50 m/s\" }\n";
  if (material == kExplosive)
    d << "[[detonation]]\nplane = { point = [0, 0, 0], normal = [0, 0, 1] }\n";
  return d.str();
}

void BM_HexCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int material = static_cast<int>(state.range(2));
  io::Deck deck = io::Deck::fromString(cubeDeck(n, material), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver =
      driver::makeSolver(s, threads == 0 ? driver::Backend::Serial : driver::Backend::OpenMP,
                         threads == 0 ? 1 : threads);
  for (int k = 0; k < 50; ++k) solver->step();  // warm caches and get plasticity going
  for (auto _ : state) {
    solver->step();
#if defined(EJECTA_PERF_SELFTEST_SLOWDOWN)
    solver->step();  // the perf tier's self-test: every counted cycle costs three
    solver->step();
#endif
  }
  const double ne = double(solver->hexes().size());
  state.counters["ns_per_element_cycle"] =
      benchmark::Counter(double(state.iterations()) * ne * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["elements"] = ne;
  state.counters["bytes_per_element"] = double(solver->stateBytes()) / ne;
  static const char* const kNames[] = {"steel", "soil", "explosive"};
  state.SetLabel(std::string(kNames[material]) + ", " +
                 (threads == 0 ? "serial" : "openmp x" + std::to_string(threads)));
}

BENCHMARK(BM_HexCycle)
    ->ArgsProduct({{20, 32, 48, 64, 80}, {0, 1, 2}, {kSteel}})
    ->ArgsProduct({{64}, {1, 2}, {kSoil, kExplosive}})
    ->ArgNames({"n", "threads", "material"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(1.0))
    ->ComputeStatistics("min",
                        [](const std::vector<double>& v) {
                          return *std::min_element(v.begin(), v.end());
                        })
    ->ComputeStatistics("max", [](const std::vector<double>& v) {
      return *std::max_element(v.begin(), v.end());
    });

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("ejecta_commit", ejecta::build::kCommit);
  benchmark::AddCustomContext("figure_of_merit", "ns per element-cycle (lower is better)");
  benchmark::AddCustomContext("ranks", "1");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
