/// \file
/// One full explicit hexahedron cycle (node gather + integration, kinematics, J2 material,
/// corner forces, hourglass, bulk viscosity, dt reduction) on n^3 cubes, 1 and 2 threads.
/// Figure of merit: ns per element-cycle; also state bytes per element.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <vector>

#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"

namespace {

using namespace ejecta;

/// A steel cube crushed at 50 m/s from the top and spinning slightly: plastic flow, hourglass
/// and bulk viscosity are all active after a few hundred cycles.
std::string cubeDeck(int n) {
  std::ostringstream d;
  d << "[run]\nend_time = \"1 s\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic_plastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\nyield_stress = \"250 MPa\"\n"
    << "tangent_modulus = \"1 GPa\"\n"
    << "[[part]]\nname = \"cube\"\nmaterial = \"steel\"\n"
    << "hourglass = { form = \"viscous\", coefficient = 0.1 }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"cube\"\nmin = [0, 0, 0]\n"
    << "max = [\"100 mm\", \"100 mm\", \"100 mm\"]\ncells = [" << n << ", " << n << ", " << n
    << "]\n"
    << "[[node_set]]\nname = \"base\"\nplane = { axis = \"z\", at = \"0 mm\" }\n"
    << "[[node_set]]\nname = \"top\"\nplane = { axis = \"z\", at = \"100 mm\" }\n"
    << "[[boundary]]\nnode_set = \"base\"\nfix = [\"z\"]\n"
    << "[[boundary]]\nnode_set = \"top\"\nvelocity = { z = \"-50 m/s\" }\n";
  return d.str();
}

void BM_HexCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  io::Deck deck = io::Deck::fromString(cubeDeck(n), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver =
      driver::makeSolver(s, threads == 0 ? driver::Backend::Serial : driver::Backend::OpenMP,
                         threads == 0 ? 1 : threads);
  for (int k = 0; k < 50; ++k) solver->step();  // warm caches and get plasticity going
  for (auto _ : state) solver->step();
  const double ne = double(solver->hexes().size());
  state.counters["ns_per_element_cycle"] =
      benchmark::Counter(double(state.iterations()) * ne * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["elements"] = ne;
  state.counters["bytes_per_element"] = double(solver->stateBytes()) / ne;
  state.SetLabel(threads == 0 ? "serial" : "openmp x" + std::to_string(threads));
}

BENCHMARK(BM_HexCycle)
    ->ArgsProduct({{20, 32, 48, 64, 80}, {0, 1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0)
    ->ComputeStatistics("min",
                        [](const std::vector<double>& v) {
                          return *std::min_element(v.begin(), v.end());
                        })
    ->ComputeStatistics("max", [](const std::vector<double>& v) {
      return *std::max_element(v.begin(), v.end());
    });

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("ejecta_commit", EJECTA_COMMIT_FOR_BENCH);
  benchmark::AddCustomContext("figure_of_merit", "ns per element-cycle (lower is better)");
  benchmark::AddCustomContext("ranks", "1");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
