/// \file
/// Strong-scaling model (issue 18, docs/scaling.md): the real decomposition (recursive
/// coordinate bisection, node ownership, first ghost layer) of a box of n^3 hexahedra for each
/// rank count, without a solve; each rank's cycle is its local (owned + ghost) elements times
/// the measured cost per element-cycle, plus its halo messages under a latency-bandwidth
/// network model, plus the step's min-loc; the cycle is the slowest rank's. Prints a table and
/// writes JSON for the plot.
///
///   scaling_model --cells 216 --ns-per-element 300 --latency-us 1.5 --bandwidth-gbs 10
///                 --json perf/ci/scaling_model.json
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/parallel/decomposition.hpp"

namespace {

using ejecta::Index;
using ejecta::Real;

ejecta::scene::Mesh box(Index n) {
  ejecta::scene::Mesh m;
  const Index np = n + 1;
  m.x.reserve(static_cast<std::size_t>(3 * np * np * np));
  for (Index k = 0; k < np; ++k)
    for (Index j = 0; j < np; ++j)
      for (Index i = 0; i < np; ++i) m.x.insert(m.x.end(), {Real(i), Real(j), Real(k)});
  auto node = [&](Index i, Index j, Index k) { return i + np * (j + np * k); };
  m.conn.reserve(static_cast<std::size_t>(8 * n * n * n));
  for (Index k = 0; k < n; ++k)
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i)
        m.conn.insert(m.conn.end(), {node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k),
                                     node(i, j + 1, k), node(i, j, k + 1), node(i + 1, j, k + 1),
                                     node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)});
  m.part.assign(static_cast<std::size_t>(n * n * n), 0);
  return m;
}

double arg(int argc, char** argv, const char* name, double fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == name) return std::atof(argv[i + 1]);
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const Index n = static_cast<Index>(arg(argc, argv, "--cells", 216));
  const double c_e = arg(argc, argv, "--ns-per-element", 300) * 1e-9;  // s per element-cycle
  const double alpha = arg(argc, argv, "--latency-us", 1.5) * 1e-6;    // s per message
  const double beta = arg(argc, argv, "--bandwidth-gbs", 10) * 1e9;    // bytes per s
  const int max_ranks = static_cast<int>(arg(argc, argv, "--max-ranks", 1024));
  std::string json_path;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--json") json_path = argv[i + 1];

  const ejecta::scene::Mesh mesh = box(n);
  const double ne = double(mesh.elementCount());
  const double t1 = ne * c_e;
  std::printf(
      "box of %lld^3 = %.0f elements, %lld nodes; %.0f ns per element-cycle; network "
      "%.2f us latency, %.1f GB/s\n",
      static_cast<long long>(n), ne, static_cast<long long>(mesh.nodeCount()), c_e * 1e9,
      alpha * 1e6, beta / 1e9);
  std::printf("%6s %10s %10s %8s %10s %6s %10s %10s %10s %9s %7s\n", "ranks", "owned_max",
              "local_max", "ghost_el%", "ghost_nd", "nbrs", "compute_us", "halo_us", "reduce_us",
              "cycle_us", "eff");
  std::ofstream js;
  if (!json_path.empty()) {
    js.open(json_path);
    js << "{\"cells\": " << n << ", \"elements\": " << ne << ", \"ns_per_element\": " << c_e * 1e9
       << ", \"latency_us\": " << alpha * 1e6 << ", \"bandwidth_gbs\": " << beta / 1e9
       << ", \"rows\": [";
  }
  bool first = true;
  for (int p = 1; p <= max_ranks; p *= 2) {
    const auto t0 = std::chrono::steady_clock::now();
    const ejecta::parallel::Decomposition d = ejecta::parallel::decompose(mesh, p);
    const std::vector<ejecta::parallel::RankCensus> c = ejecta::parallel::census(mesh, d);
    double worst = 0.0, worst_compute = 0.0, worst_halo = 0.0;
    Index owned_max = 0, local_max = 0, ghost_max = 0;
    int nbr_max = 0;
    double local_sum = 0.0;
    for (const auto& r : c) {
      const double compute = double(r.local_elements) * c_e;
      // One message each way per neighbour (sends and receives overlap), 6 reals per node.
      const double halo = r.neighbours * alpha + 48.0 * double(r.ghost_nodes + r.sent_nodes) / beta;
      if (compute + halo > worst)
        worst = compute + halo, worst_compute = compute, worst_halo = halo;
      owned_max = std::max(owned_max, r.owned_elements);
      local_max = std::max(local_max, r.local_elements);
      ghost_max = std::max(ghost_max, r.ghost_nodes);
      nbr_max = std::max(nbr_max, r.neighbours);
      local_sum += double(r.local_elements);
    }
    // The step's min-loc: one tree all-reduce of 12 bytes (core/parallel/comm.cpp).
    const double reduce =
        p == 1 ? 0.0 : alpha * std::ceil(std::log2(p)) + 12.0 * std::ceil(std::log2(p)) / beta;
    const double cycle = worst + reduce;
    const double eff = t1 / (p * cycle);
    const double ghost_pct = 100.0 * (local_sum - ne) / ne;
    std::printf(
        "%6d %10lld %10lld %8.1f%% %10lld %6d %10.1f %10.2f %10.2f %9.1f %6.1f%%   "
        "(decomposed in %.1f s)\n",
        p, static_cast<long long>(owned_max), static_cast<long long>(local_max), ghost_pct,
        static_cast<long long>(ghost_max), nbr_max, worst_compute * 1e6, worst_halo * 1e6,
        reduce * 1e6, cycle * 1e6, 100 * eff,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::fflush(stdout);
    if (js.is_open()) {
      js << (first ? "" : ", ") << "{\"ranks\": " << p << ", \"owned_max\": " << owned_max
         << ", \"local_max\": " << local_max << ", \"ghost_element_pct\": " << ghost_pct
         << ", \"ghost_nodes_max\": " << ghost_max << ", \"neighbours_max\": " << nbr_max
         << ", \"compute_us\": " << worst_compute * 1e6 << ", \"halo_us\": " << worst_halo * 1e6
         << ", \"reduce_us\": " << reduce * 1e6 << ", \"cycle_us\": " << cycle * 1e6
         << ", \"efficiency\": " << eff << "}";
      first = false;
    }
  }
  if (js.is_open()) js << "]}\n";
  return 0;
}
