/// \file
/// Field output cost: seconds per snapshot and bytes per element / per particle, for a 100^3
/// block of 1 M hexahedra and a 100^3 block of 1 M particles, in float64 and float32 (all
/// fields). Snapshots go to a temporary folder that is removed afterwards.
#include <benchmark/benchmark.h>

#include "perf/bench_common.hpp"

#include <filesystem>
#include <sstream>

#include "core/driver/solver.hpp"
#include "core/io/deck.hpp"
#include "core/io/field_output.hpp"
#include "core/scene/scene_builder.hpp"

namespace {

using namespace ejecta;
namespace fs = std::filesystem;

std::string blockDeck(bool particles, bool f32) {
  std::ostringstream d;
  d << "[run]\nend_time = 1\n[output]\nfield_interval = 1\nfield_precision = \""
    << (f32 ? "float" : "double") << "\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
    << "youngs_modulus = 2e11\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
    << (particles ? "[[particles]]\n" : "[[mesh]]\n")
    << "generator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\nmax = [0.1, 0.1, 0.1]\n"
    << "cells = [100, 100, 100]\n";
  return d.str();
}

void BM_FieldSnapshot(benchmark::State& state) {
  const bool particles = state.range(0) != 0, f32 = state.range(1) != 0;
  io::Deck deck = io::Deck::fromString(blockDeck(particles, f32), "bench.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = driver::makeSolver(s, driver::Backend::OpenMP, 0);
  const fs::path dir = fs::temp_directory_path() / "ejecta_bench_output";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::FieldWriter w(dir, s);
  for (auto _ : state) w.write(solver->state());
  const double n = particles ? double(solver->particles().size()) : double(solver->hexes().size());
  state.counters["s_per_snapshot"] = benchmark::Counter(
      double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters[particles ? "bytes_per_particle" : "bytes_per_element"] =
      double(w.lastBytes()) / n;
  state.counters["MB_per_snapshot"] = double(w.lastBytes()) / 1e6;
  state.SetLabel(std::string(particles ? "1 M particles" : "1 M hexahedra") +
                 (f32 ? ", float32" : ", float64"));
  fs::remove_all(dir);
}

BENCHMARK(BM_FieldSnapshot)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"particles", "float32"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(ejecta::perf::minTime(2.0));

}  // namespace

BENCHMARK_MAIN();
