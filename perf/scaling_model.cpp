/// \file
/// Strong-scaling model (issue 18, docs/scaling.md): the real decomposition (recursive
/// coordinate bisection, node ownership, first ghost layer) of a box of n^3 hexahedra for each
/// rank count, without a solve; each rank's cycle is its local (owned + ghost) elements times
/// the measured cost per element-cycle, plus its halo messages under a latency-bandwidth
/// network model, plus the step's min-loc; the cycle is the slowest rank's. Prints a table and
/// writes JSON for the plot.
///
/// With --particles-per-side m the scene also holds an m^3 lattice of SPH particles (unit
/// spacing) split by the code's own bisection into regions (bisectRegions, D-64): each rank's
/// owned particles, its ghosts (the lattice points within --reach spacings of its region's
/// box: h_i + h_max + skin, 2.9 for CSLH 1.2 and a skin of 0.5 spacing) and its particle
/// neighbour ranks. Its cycle adds owned particles x --ns-per-particle, ghosts x that cost x
/// --ghost-cost (the material and corrected-stress passes that run on ghosts: 0.02 measured,
/// perf/RESULTS.md "ghost passes"), the per-cycle
/// refreshes (23 reals per ghost each way: x, v, e, then the gradient pass's 16 rates) and,
/// every --build-every cycles, the ghosts sent anew with every field (80 reals each), plus one
/// more all-reduce per cycle (the list-build decision).
///
/// The node halo overlaps the elements that read no ghost node (D-74), and the particles'
/// motion refresh (x, v, e: 7 of the 23 reals) the whole element pass (D-78): the wait is the
/// larger of what the node halo takes beyond the interior elements and what both take beyond
/// every local element; with --no-overlap they add in full, as before D-74. The rates refresh
/// (16 reals) overlaps the owned particles' material update, under 2 % of a particle-cycle:
/// not counted (it adds in full).
///
///   scaling_model --cells 216 --ns-per-element 300 --latency-us 1.5 --bandwidth-gbs 10
///                 [--particles-per-side 171 --ns-per-particle 1310] --json
///                 perf/ci/scaling_model.json
#include <algorithm>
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

/// A rank's share of the particle lattice.
struct ParticleShare {
  double owned = 0, ghosts = 0;
  int neighbours = 0;
};

/// Owned and ghost counts of an m^3 unit lattice (points 0 .. m-1 per axis) split by regions
/// r into p ranks, ghosts within `reach` of each region's box (counted per axis: the regions
/// are boxes and the lattice is regular).
std::vector<ParticleShare> particleShares(Index m, const ejecta::parallel::Regions& r, int p,
                                          double reach) {
  struct Box {
    double lo[3], hi[3];
  };
  std::vector<Box> box(static_cast<std::size_t>(p));
  // Each leaf's half-open box [lo, hi) from the cuts (x < at goes below).
  struct Item {
    int node;
    Box b;
  };
  std::vector<Item> stack = {{0, {{0, 0, 0}, {double(m), double(m), double(m)}}}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const auto& nd = r.nodes[it.node];
    if (nd.lo < 0) {
      box[nd.rank] = it.b;
      continue;
    }
    Item lo = {nd.lo, it.b}, hi = {nd.hi, it.b};
    lo.b.hi[nd.axis] = std::min(it.b.hi[nd.axis], nd.at);
    hi.b.lo[nd.axis] = std::max(it.b.lo[nd.axis], nd.at);
    stack.push_back(lo);
    stack.push_back(hi);
  }
  auto points = [&](double lo, double hi) {  // integers k in [lo, hi) within [0, m)
    lo = std::max(lo, 0.0), hi = std::min(hi, double(m));
    return hi > lo ? std::max(0.0, std::ceil(hi) - std::ceil(lo)) : 0.0;
  };
  std::vector<ParticleShare> out(static_cast<std::size_t>(p));
  for (int q = 0; q < p; ++q) {
    const Box& b = box[q];
    double own = 1, near = 1;
    for (int a = 0; a < 3; ++a) {
      own *= points(b.lo[a], b.hi[a]);
      near *= points(b.lo[a] - reach, b.hi[a] + reach + 1e-9);
    }
    out[q].owned = own;
    out[q].ghosts = near - own;
    for (int o = 0; o < p; ++o) {
      if (o == q) continue;
      bool touch = true;
      for (int a = 0; a < 3; ++a)
        touch &= box[o].lo[a] < b.hi[a] + reach && box[o].hi[a] > b.lo[a] - reach;
      out[q].neighbours += touch ? 1 : 0;
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const Index n = static_cast<Index>(arg(argc, argv, "--cells", 216));
  const double c_e = arg(argc, argv, "--ns-per-element", 300) * 1e-9;  // s per element-cycle
  const double alpha = arg(argc, argv, "--latency-us", 1.5) * 1e-6;    // s per message
  const double beta = arg(argc, argv, "--bandwidth-gbs", 10) * 1e9;    // bytes per s
  const int max_ranks = static_cast<int>(arg(argc, argv, "--max-ranks", 1024));
  const Index m = static_cast<Index>(arg(argc, argv, "--particles-per-side", 0));
  const double c_p = arg(argc, argv, "--ns-per-particle", 1310) * 1e-9;  // s per particle-cycle
  const double ghost_cost = arg(argc, argv, "--ghost-cost", 0.02);       // (measured, see above)
  const double reach = arg(argc, argv, "--reach", 2.9);
  const double build_every = arg(argc, argv, "--build-every", 5);
  bool overlap = true;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--no-overlap") overlap = false;
  std::vector<Real> lattice;
  if (m > 0) {
    lattice.reserve(static_cast<std::size_t>(3 * m * m * m));
    for (Index k = 0; k < m; ++k)
      for (Index j = 0; j < m; ++j)
        for (Index i = 0; i < m; ++i) lattice.insert(lattice.end(), {Real(i), Real(j), Real(k)});
  }
  const double np_total = double(m) * double(m) * double(m);
  std::string json_path;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--json") json_path = argv[i + 1];

  const ejecta::scene::Mesh mesh = box(n);
  const double ne = double(mesh.elementCount());
  const double t1 = ne * c_e + np_total * c_p;
  std::printf(
      "box of %lld^3 = %.0f elements, %lld nodes; %.0f ns per element-cycle; network "
      "%.2f us latency, %.1f GB/s\n",
      static_cast<long long>(n), ne, static_cast<long long>(mesh.nodeCount()), c_e * 1e9,
      alpha * 1e6, beta / 1e9);
  if (m > 0)
    std::printf(
        "particles: %lld^3 = %.0f, %.0f ns per particle-cycle, ghosts at %.2f of that, reach %.1f "
        "spacings, lists rebuilt every %.0f cycles\n",
        static_cast<long long>(m), np_total, c_p * 1e9, ghost_cost, reach, build_every);
  std::printf("%6s %10s %10s %8s %10s %6s %10s %10s %10s %9s %7s\n", "ranks", "owned_max",
              "local_max", "ghost_el%", "ghost_nd", "nbrs", "compute_us", "halo_us", "reduce_us",
              "cycle_us", "eff");
  std::ofstream js;
  if (!json_path.empty()) {
    js.open(json_path);
    js << "{\"cells\": " << n << ", \"elements\": " << ne << ", \"particles\": " << np_total
       << ", \"ns_per_particle\": " << c_p * 1e9 << ", \"ns_per_element\": " << c_e * 1e9
       << ", \"latency_us\": " << alpha * 1e6 << ", \"bandwidth_gbs\": " << beta / 1e9
       << ", \"overlap\": " << (overlap ? "true" : "false") << ", \"rows\": [";
  }
  bool first = true;
  for (int p = 1; p <= max_ranks; p *= 2) {
    const auto t0 = std::chrono::steady_clock::now();
    const ejecta::parallel::Decomposition d = ejecta::parallel::decompose(mesh, p);
    const std::vector<ejecta::parallel::RankCensus> c = ejecta::parallel::census(mesh, d);
    std::vector<ParticleShare> ps(static_cast<std::size_t>(p));
    if (m > 0) ps = particleShares(m, ejecta::parallel::bisectRegions(lattice, p), p, reach);
    double ghost_p_max = 0.0, owned_p_max = 0.0;
    double worst = 0.0, worst_compute = 0.0, worst_halo = 0.0;
    Index owned_max = 0, local_max = 0, ghost_max = 0;
    int nbr_max = 0;
    double local_sum = 0.0;
    for (std::size_t q = 0; q < c.size(); ++q) {
      const auto& r = c[q];
      const ParticleShare& s = ps[q];
      const double compute =
          double(r.local_elements) * c_e + (s.owned + ghost_cost * s.ghosts) * c_p;
      // One message each way per neighbour (sends and receives overlap), 6 reals per node;
      // particles: two refreshes per cycle (23 reals per ghost, sent about as many), and at a
      // build every ghost anew with every field (80 reals).
      const double node_halo =
          r.neighbours * alpha + 48.0 * double(r.ghost_nodes + r.sent_nodes) / beta;
      const double interior = double(r.local_elements - r.boundary_elements) * c_e;
      const double elements = double(r.local_elements) * c_e;
      const double motion = m > 0 ? s.neighbours * alpha + 8.0 * 7.0 * 2.0 * s.ghosts / beta : 0.0;
      const double rates = m > 0 ? s.neighbours * alpha + 8.0 * 16.0 * 2.0 * s.ghosts / beta : 0.0;
      const double builds =
          m > 0 ? (s.neighbours * alpha + 8.0 * 80.0 * 2.0 * s.ghosts / beta) / build_every : 0.0;
      const double halo =
          (overlap ? std::max({0.0, node_halo - interior, node_halo + motion - elements})
                   : node_halo + motion) +
          rates + builds;
      ghost_p_max = std::max(ghost_p_max, s.ghosts);
      owned_p_max = std::max(owned_p_max, s.owned);
      if (compute + halo > worst)
        worst = compute + halo, worst_compute = compute, worst_halo = halo;
      owned_max = std::max(owned_max, r.owned_elements);
      local_max = std::max(local_max, r.local_elements);
      ghost_max = std::max(ghost_max, r.ghost_nodes);
      nbr_max = std::max(nbr_max, r.neighbours);
      local_sum += double(r.local_elements);
    }
    // The step's min-loc: one tree all-reduce of 12 bytes (core/parallel/comm.cpp).
    // With particles, one more (the list-build decision's max).
    const double reduce =
        (m > 0 ? 2.0 : 1.0) *
        (p == 1 ? 0.0 : alpha * std::ceil(std::log2(p)) + 12.0 * std::ceil(std::log2(p)) / beta);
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
    if (m > 0)
      std::printf("       particles: at most %.0f owned and %.0f ghosts per rank\n", owned_p_max,
                  ghost_p_max);
    std::fflush(stdout);
    if (js.is_open()) {
      js << (first ? "" : ", ") << "{\"ranks\": " << p << ", \"owned_max\": " << owned_max
         << ", \"local_max\": " << local_max << ", \"ghost_element_pct\": " << ghost_pct
         << ", \"ghost_nodes_max\": " << ghost_max << ", \"neighbours_max\": " << nbr_max
         << ", \"compute_us\": " << worst_compute * 1e6 << ", \"halo_us\": " << worst_halo * 1e6
         << ", \"reduce_us\": " << reduce * 1e6 << ", \"cycle_us\": " << cycle * 1e6
         << ", \"efficiency\": " << eff << ", \"particles_owned_max\": " << owned_p_max
         << ", \"particle_ghosts_max\": " << ghost_p_max << "}";
      first = false;
    }
  }
  if (js.is_open()) js << "]}\n";
  return 0;
}
