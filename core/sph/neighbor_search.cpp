/// \file
/// Host side of the neighbour search: grids per h level, list passes, staleness test.
#include "core/sph/neighbor_search.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "backends/parallel.hpp"

namespace ejecta::sph {

namespace {

/// Level of h: floor(log2(h / h_min)), at most kMaxLevels - 1.
int levelOf(Real h, Real h_min) {
  const int l = static_cast<int>(std::floor(std::log2(h / h_min)));
  return std::clamp(l, 0, kHLevels - 1);
}

}  // namespace

template <class Exec>
void NeighborSearch::build(const Array<Real>& x, const Array<Real>& h, const Array<Index>& part,
                           const Array<std::uint8_t>& status, const std::vector<Index>& part_memory,
                           Real skin, const Periodic& periodic, const Mirror& mirror) {
  const Index n = h.size();
  skin_ = skin;
  Real h_min = 1e300;
  for (Index i = 0; i < n; ++i) h_min = std::min(h_min, h[i]);
  // Particles per level (free levels first, then bonded), in index order.
  std::vector<std::vector<Index>> members(kMaxLevels);
  const bool has_status = status.size() == n;
  for (Index i = 0; i < n; ++i) {
    if (has_status && status[i] == kDeadStatus) continue;  // out of the sums
    const bool bonded = has_status && status[i] == kBondedStatus;
    members[levelOf(h[i], h_min) + (bonded ? kHLevels : 0)].push_back(i);
  }
  n_levels_ = 0;
  for (int l = 0; l < kMaxLevels; ++l) {
    if (members[l].empty()) continue;
    Level& L = levels_[n_levels_++];
    L.view.bonded = l >= kHLevels ? 1 : 0;
    Real lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, hmax = 0.0;
    for (Index i : members[l]) {
      hmax = std::max(hmax, h[i]);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], x[3 * i + a]);
        hi[a] = std::max(hi[a], x[3 * i + a]);
      }
    }
    // Cell (2 hmax + skin) / 2: a same-level query spans 5^3 cells, testing ~1.9x fewer
    // candidates than 3^3 cells of the full radius. Enlarged while the grid would have more than
    // 8 cells per particle (sparse clouds of flying particles must not allocate a huge grid).
    for (int a = 0; a < 3; ++a)
      if (periodic.on[a]) {
        lo[a] = periodic.lo[a];
        hi[a] = periodic.lo[a] + periodic.len[a];
      }
    Real cell = 0.5 * (2.0 * hmax + skin);
    auto cellsFor = [&](Real c) {
      double total = 1.0;
      for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / c) + 1.0;
      return total;
    };
    while (cellsFor(cell) > 8.0 * double(members[l].size()) + 27.0) cell *= 1.5;
    GridLevel& g = L.view;
    g.hmax = hmax;
    Index ncell = 1;
    for (int a = 0; a < 3; ++a) {
      g.origin[a] = lo[a];
      if (periodic.on[a]) {
        // Whole cells across the period, none smaller than the cubic size.
        g.dims[a] = std::max<Index>(1, static_cast<Index>(std::floor(periodic.len[a] / cell)));
        g.cell[a] = periodic.len[a] / g.dims[a];
      } else {
        g.dims[a] = static_cast<Index>(std::floor((hi[a] - lo[a]) / cell)) + 1;
        g.cell[a] = cell;
      }
      ncell *= g.dims[a];
    }
    // Counting sort by cell (stable: increasing index within a cell).
    L.start = Array<Index>("ejecta::sph::grid_start", ncell + 1, 0);
    L.items = Array<Index>("ejecta::sph::grid_items", static_cast<Index>(members[l].size()));
    std::vector<Index> key(members[l].size());
    for (std::size_t k = 0; k < members[l].size(); ++k) {
      const Index i = members[l][k];
      Index c[3];
      for (int a = 0; a < 3; ++a)
        c[a] = std::clamp(static_cast<Index>(std::floor((x[3 * i + a] - g.origin[a]) / g.cell[a])),
                          Index(0), g.dims[a] - 1);
      key[k] = (c[2] * g.dims[1] + c[1]) * g.dims[0] + c[0];
      ++L.start[key[k] + 1];
    }
    for (Index c = 0; c < ncell; ++c) L.start[c + 1] += L.start[c];
    std::vector<Index> fill(L.start.data(), L.start.data() + ncell);
    for (std::size_t k = 0; k < members[l].size(); ++k) L.items[fill[key[k]]++] = members[l][k];
    g.start = L.start.cview();
    g.items = L.items.cview();
  }

  NeighborQuery q;
  q.x = x.cview();
  q.h = h.cview();
  if (has_status) q.status = status.cview();
  q.levels = n_levels_;
  q.skin = skin;
  q.periodic = periodic;
  q.mirror = mirror;
  for (int l = 0; l < n_levels_; ++l) {
    q.level[l] = levels_[l].view;
    q.hmax = std::max(q.hmax, levels_[l].view.hmax);
  }

  // Reused across rebuilds: every entry is written below.
  count_.resize(n);
  offset_.resize(n + 1);
  overflow_.resize(n);
  offset_[0] = 0;
  parallel_for<Exec>("ejecta::sph::count_neighbors", Range{0, n}, CountNeighbors{q, count_.view()});
  for (Index i = 0; i < n; ++i) offset_[i + 1] = offset_[i] + count_[i];
  const Index total = offset_[n];
  if (list_.size() < total) {
    list_ = Array<Index>("ejecta::sph::neighbor_list", total);
    dist2_ = Array<Real>("ejecta::sph::neighbor_dist2", total);
  }
  memory_.resize(static_cast<Index>(part_memory.size()));
  std::copy(part_memory.begin(), part_memory.end(), memory_.begin());
  parallel_for<Exec>("ejecta::sph::fill_neighbors", Range{0, n},
                     FillNeighbors{q, offset_.cview(), part.cview(), memory_.cview(), list_.view(),
                                   dist2_.view(), count_.view(), overflow_.view()});
  deep_copy(x_build_, x);
  deep_copy(h_build_, h);
  stats_.particles = n;
  stats_.pairs = 0;
  stats_.overflow = 0;
  stats_.max_count = 0;
  for (Index i = 0; i < n; ++i) {
    stats_.pairs += count_[i];
    stats_.overflow += overflow_[i];
    stats_.max_count = std::max(stats_.max_count, count_[i]);
  }
  stats_.levels = n_levels_;
  ++stats_.builds;
}

template <class Exec>
Real NeighborSearch::motion(const Array<Real>& x, const Array<Real>& h,
                            const Array<std::uint8_t>& status) const {
  const auto xb = x_build_.cview(), hb = h_build_.cview(), xv = x.cview(), hv = h.cview();
  const auto st = status.cview();
  const bool has_status = status.size() == h.size();
  Real worst = 0.0;
  parallel_reduce<Exec>(
      "ejecta::sph::neighbor_staleness", Range{0, h.size()},
      [=](Index i, Real& m) {
        if (has_status && st[i] == kDeadStatus) return;
        Real d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          const Real d = xv[3 * i + a] - xb[3 * i + a];
          d2 += d * d;
        }
        const Real dh = hv[i] > hb[i] ? hv[i] - hb[i] : 0.0;
        const Real s = std::sqrt(d2) + dh;
        if (s > m) m = s;
      },
      Max<Real>(worst));
  return worst;
}

std::vector<Index> NeighborSearch::cellOrder(const Array<Real>& x, const Array<Real>& h,
                                             const Array<Index>& part) const {
  const Index n = h.size();
  Real lo[3] = {1e300, 1e300, 1e300}, h_min = 1e300;
  for (Index i = 0; i < n; ++i) {
    h_min = std::min(h_min, h[i]);
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[3 * i + a]);
  }
  const Real cell = 2.0 * h_min;
  std::vector<std::uint64_t> key(n);
  for (Index i = 0; i < n; ++i) {
    std::uint64_t c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = static_cast<std::uint64_t>(std::floor((x[3 * i + a] - lo[a]) / cell)) & 0x1fffff;
    key[i] = (c[2] << 42) | (c[1] << 21) | c[0];
  }
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) {
    return part[a] != part[b] ? part[a] < part[b] : key[a] < key[b];
  });
  return order;
}

#define EJECTA_NEIGHBOR_INSTANTIATE(Exec)                                                      \
  template void NeighborSearch::build<Exec>(                                                   \
      const Array<Real>&, const Array<Real>&, const Array<Index>&, const Array<std::uint8_t>&, \
      const std::vector<Index>&, Real, const Periodic&, const Mirror&);                        \
  template Real NeighborSearch::motion<Exec>(const Array<Real>&, const Array<Real>&,           \
                                             const Array<std::uint8_t>&) const;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_NEIGHBOR_INSTANTIATE)

}  // namespace ejecta::sph
