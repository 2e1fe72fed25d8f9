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

void NeighborSearch::binLevels(const Array<Real>& x_array, const Array<Real>& h_array,
                               const Array<std::uint8_t>& status_array,
                               const Array<GlobalId>& gid_array, Real skin,
                               const Periodic& periodic, const ParticleLinks* links, Index owned) {
  const Index n = h_array.size();
  const auto x = hostRead(x_array);
  const auto h = hostRead(h_array);
  const auto status = hostRead(status_array);
  const auto gid = hostRead(gid_array);
  // The levels, the levels' hmax, extents and counts, and so the cells, are the model's: from
  // every rank's particles (D-64).
  Real h_min = 1e300;
  for (Index i = 0; i < n; ++i) h_min = std::min(h_min, h[i]);
  if (links) h_min = -links->max(-h_min);
  // Particles per level (free levels first, then bonded), by global id (their index without
  // ids): the order of items in a cell.
  std::vector<std::vector<Index>> members(kMaxLevels);
  const bool has_status = status.size() == n;
  for (Index i = 0; i < n; ++i) {
    if (has_status && status[i] == kDeadStatus) continue;  // out of the sums
    const bool bonded = has_status && status[i] == kBondedStatus;
    members[levelOf(h[i], h_min) + (bonded ? kHLevels : 0)].push_back(i);
  }
  if (gid.size() == n)
    for (auto& m : members)
      std::sort(m.begin(), m.end(), [&](Index a, Index b) { return gid[a] < gid[b]; });
  // Per level: hmax, -lo[3], hi[3] (a max over the ranks) and the count (a sum).
  constexpr int kStat = 7;
  std::vector<Real> stat(kStat * kMaxLevels, -1e300), count(kMaxLevels, 0.0);
  Real local_lo[kMaxLevels][3], local_hi[kMaxLevels][3];
  for (int l = 0; l < kMaxLevels; ++l) {
    Real* st = &stat[kStat * l];
    for (int a = 0; a < 3; ++a) local_lo[l][a] = 1e300, local_hi[l][a] = -1e300;
    for (Index i : members[l]) {
      st[0] = std::max(st[0], h[i]);
      for (int a = 0; a < 3; ++a) {
        local_lo[l][a] = std::min(local_lo[l][a], x[3 * i + a]);
        local_hi[l][a] = std::max(local_hi[l][a], x[3 * i + a]);
      }
    }
    for (int a = 0; a < 3; ++a) st[1 + a] = -local_lo[l][a], st[4 + a] = local_hi[l][a];
    // The model's count: the owned ones (ghosts summed too would make the count, and so the
    // cell size of a sparse level, depend on the rank count).
    for (const Index i : members[l]) count[l] += i < owned ? 1.0 : 0.0;
  }
  if (links) {
    links->maxInPlace(stat.data(), static_cast<int>(stat.size()));
    links->sumInPlace(count.data(), static_cast<int>(count.size()));
  }
  n_levels_ = 0;
  for (int l = 0; l < kMaxLevels; ++l) {
    if (count[l] == 0.0) continue;  // no rank has such a particle
    const Real* st = &stat[kStat * l];
    Level& L = levels_[n_levels_++];
    L.view.bonded = l >= kHLevels ? 1 : 0;
    const Real hmax = st[0];
    Real lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = -st[1 + a], hi[a] = st[4 + a];
      if (periodic.on[a]) {
        lo[a] = periodic.lo[a];
        hi[a] = periodic.lo[a] + periodic.len[a];
      }
    }
    // Cell (2 hmax + skin) / 2: a same-level query spans 5^3 cells, testing ~1.9x fewer
    // candidates than 3^3 cells of the full radius. Enlarged while the model's grid would have
    // more than 8 cells per particle (sparse clouds of flying particles must not allocate a
    // huge grid).
    Real cell = 0.5 * (2.0 * hmax + skin);
    auto cellsFor = [&](Real c) {
      double total = 1.0;
      for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / c) + 1.0;
      return total;
    };
    while (cellsFor(cell) > 8.0 * count[l] + 27.0) cell *= 1.5;
    GridLevel& g = L.view;
    g.hmax = hmax;
    Index ncell = 1;
    for (int a = 0; a < 3; ++a) {
      g.origin[a] = lo[a];
      if (periodic.on[a]) {
        // Whole cells across the period, none smaller than the cubic size.
        g.dims[a] = std::max<Index>(1, static_cast<Index>(std::floor(periodic.len[a] / cell)));
        g.cell[a] = periodic.len[a] / g.dims[a];
        g.base[a] = 0;
      } else {
        // This rank's cells of the model's grid (none when it holds none of the level).
        g.cell[a] = cell;
        g.base[a] = 0;
        if (members[l].empty()) {
          g.dims[a] = 1;
        } else {
          g.base[a] = static_cast<Index>(g.cellOf(local_lo[l][a], a));
          g.dims[a] = static_cast<Index>(g.cellOf(local_hi[l][a], a)) + 1;
        }
      }
      ncell *= g.dims[a];
    }
    // Counting sort by cell (stable: by global id within a cell).
    std::vector<Index> start(static_cast<std::size_t>(ncell) + 1, 0), items(members[l].size());
    std::vector<Index> key(members[l].size());
    for (std::size_t k = 0; k < members[l].size(); ++k) {
      const Index i = members[l][k];
      Index c[3];
      for (int a = 0; a < 3; ++a)
        c[a] = std::clamp(static_cast<Index>(g.cellOf(x[3 * i + a], a)), Index(0), g.dims[a] - 1);
      key[k] = (c[2] * g.dims[1] + c[1]) * g.dims[0] + c[0];
      ++start[key[k] + 1];
    }
    for (Index c = 0; c < ncell; ++c) start[c + 1] += start[c];
    std::vector<Index> fill(start.begin(), start.begin() + ncell);
    for (std::size_t k = 0; k < members[l].size(); ++k) items[fill[key[k]]++] = members[l][k];
    assignFromHost<Index>(L.start, start);
    assignFromHost<Index>(L.items, items);
    g.start = L.start.cview();
    g.items = L.items.cview();
  }
}

namespace {

/// The list's statistics in one pass: pairs, dropped pairs, largest count (integers: exact in
/// any order).
struct ListStats {
  std::int64_t pairs = 0, overflow = 0;
  Index max_count = 0;
  Index max_wanted = 0;  ///< largest kept + dropped: the budget that would drop nothing
};
struct ListStatsReducer {
  using value_type = ListStats;
  ListStats& result;
  static ListStats identity() { return {}; }
  static void join(ListStats& a, const ListStats& b) {
    a.pairs += b.pairs, a.overflow += b.overflow;
    a.max_count = b.max_count > a.max_count ? b.max_count : a.max_count;
    a.max_wanted = b.max_wanted > a.max_wanted ? b.max_wanted : a.max_wanted;
  }
};

}  // namespace

template <class Exec>
bool NeighborSearch::fillBlocks(const NeighborQuery& q, const Array<Index>& part, Index nl) {
  const Index nb = (nl + kListBlock - 1) / kListBlock;
  // A block's room is what its lists wanted when it was last laid out, a 32nd more and 16
  // entries: the lists of 64 particles change by far less between builds unless the body
  // compresses, so most rebuilds are one query pass (the count pass of a count-scan-fill build
  // was half its time), for about 3 % more list. Blocks new since the last layout have none.
  const Index end = block_begin_.size() > 0 ? hostRead(block_begin_)[block_begin_.size() - 1] : 0;
  block_begin_.resize(nb + 1, end);
  block_need_.resize(nb);
  auto pass = [&] {
    parallel_for_uneven<Exec>(
        "ejecta::sph::fill_neighbors", Range{0, nb},
        FillListBlocks{q, part.cview(), memory_.cview(), block_begin_.cview(), nl, list_.view(),
                       offset_.view(), count_.view(), block_need_.view()});
  };
  pass();
  auto roomFor = [](Index wanted) { return wanted + wanted / 32 + 16; };
  const auto need = hostRead(block_need_);
  Index roomy = 0, fresh = 0;
  bool outgrown = false;
  {
    const auto begin = hostRead(block_begin_);
    for (Index b = 0; b < nb; ++b) {
      const Index room = begin[b + 1] - begin[b];
      outgrown = outgrown || need[b] > room;
      roomy += room, fresh += roomFor(need[b]);
    }
  }
  // Laid out again when a block outgrew its room, or when the rooms hold a quarter more than a
  // fresh layout's (a spreading body's lists shrink).
  if (!outgrown && !(roomy > fresh + fresh / 4)) return false;
  {
    auto begin = hostEdit(block_begin_);
    for (Index b = 0; b < nb; ++b) begin[b + 1] = begin[b] + roomFor(need[b]);
  }
  const Index total = fresh;
  if (list_.capacity() < total) {
    // The first layout takes what it needs. Once the lists have outgrown a block, a quarter
    // more: the lists of a compressing body grow by small steps, and each exact reallocation
    // took fresh pages (zeroing them was a seventh of an SPH Noh run's time).
    const Index capacity = list_.capacity() == 0 ? total : total + total / 4;
    list_.clear();  // (nothing to keep: every list is written again)
    list_.reserve(capacity);
  }
  if (list_.size() < total) list_.resize(total);
  pass();
  return true;
}

template <class Exec>
void NeighborSearch::keepClosest(const NeighborQuery& q, const Array<Index>& part,
                                 const Array<GlobalId>& gid, Index nl) {
  // The particles over their budget, and a squared distance per kept entry of theirs.
  std::vector<Index> over, at;
  Index scratch = 0;
  {
    const auto count = hostRead(count_);
    const auto prt = hostRead(part);
    const auto mem = hostRead(memory_);
    for (Index i = 0; i < nl; ++i)
      if (count[i] > mem[prt[i]]) {
        over.push_back(i), at.push_back(scratch);
        scratch += mem[prt[i]];
      }
  }
  dist2_.resize(scratch);
  Array<Index> over_a{"ejecta::sph::over_budget"}, at_a{"ejecta::sph::over_budget_offset"};
  assignFromHost<Index>(over_a, over);
  assignFromHost<Index>(at_a, at);
  parallel_for_uneven<Exec>(
      "ejecta::sph::keep_closest", Range{0, static_cast<Index>(over.size())},
      KeepClosest{q, over_a.cview(), at_a.cview(), part.cview(), memory_.cview(), gid.cview(),
                  offset_.cview(), dist2_.view(), list_.view(), count_.view()});
}

template <class Exec>
void NeighborSearch::build(const Array<Real>& x, const Array<Real>& h, const Array<Index>& part,
                           const Array<std::uint8_t>& status, const Array<GlobalId>& gid,
                           const std::vector<Index>& part_memory, Real skin,
                           const Periodic& periodic, const Mirror& mirror, Index listed,
                           const ParticleLinks* links, const Array<Real>* shape) {
  const Index n = h.size();
  const Index nl = listed < 0 ? n : listed;
  skin_ = skin;
  binLevels(x, h, status, gid, skin, periodic, links, nl);
  NeighborQuery q;
  q.x = x.cview();
  q.h = h.cview();
  if (status.size() == n) q.status = status.cview();
  q.levels = n_levels_;
  q.skin = skin;
  q.periodic = periodic;
  q.mirror = mirror;
  for (int l = 0; l < n_levels_; ++l) {
    q.level[l] = levels_[l].view;
    q.hmax = std::max(q.hmax, levels_[l].view.hmax);
  }
  if (shape) {
    short_axis_.resize(n);
    const auto S = shape->cview();
    const auto hv = h.cview();
    const auto a = short_axis_.view();
    parallel_for<Exec>("ejecta::sph::short_axis", Range{0, n},
                       [=](Index i) { a[i] = shortestSemiAxis(hv[i], &S[6 * i]); });
    q.shape = S;
    q.short_axis = short_axis_.cview();
  }

  // Reused across rebuilds: every entry is written below.
  count_.resize(n);
  offset_.resize(n);
  if (nl < n) {
    const auto unlisted = count_.view();
    const auto unlisted_at = offset_.view();
    parallel_for<Exec>("ejecta::sph::unlisted_neighbors", Range{nl, n},
                       [=](Index i) { unlisted[i] = 0, unlisted_at[i] = 0; });
  }
  assignFromHost<Index>(memory_, part_memory);
  if (fillBlocks<Exec>(q, part, nl)) ++stats_.second_passes;
  const auto count = count_.cview();
  const auto mem = memory_.cview();
  const auto prt = part.cview();
  ListStats ls;
  parallel_reduce<Exec>(
      "ejecta::sph::neighbor_stats", Range{0, n},
      [=](Index i, ListStats& a) {
        const Index wanted = count[i], budget = mem[prt[i]];  // (unlisted: 0)
        const Index kept = wanted < budget ? wanted : budget;
        a.pairs += kept, a.overflow += wanted - kept;
        a.max_count = kept > a.max_count ? kept : a.max_count;
        a.max_wanted = wanted > a.max_wanted ? wanted : a.max_wanted;
      },
      ListStatsReducer{ls});
  if (ls.overflow > 0) keepClosest<Exec>(q, part, gid, nl);
  deep_copy(x_build_, x);
  deep_copy(h_build_, h);
  if (shape)
    deep_copy(shape_build_, *shape);
  else
    shape_build_.resize(0);
  stats_.particles = n;
  stats_.pairs = ls.pairs;
  stats_.overflow = ls.overflow;
  stats_.max_count = ls.max_count;
  stats_.max_wanted = std::max(stats_.max_wanted, ls.max_wanted);
  stats_.levels = n_levels_;
  ++stats_.builds;
}

template <class Exec>
Real NeighborSearch::motion(const Array<Real>& x, const Array<Real>& h,
                            const Array<std::uint8_t>& status, const Array<Real>* shape) const {
  const auto xb = x_build_.cview(), hb = h_build_.cview(), xv = x.cview(), hv = h.cview();
  const auto st = status.cview();
  const bool has_status = status.size() == h.size();
  const bool ellipsoids = shape && shape_build_.size() == shape->size();
  const auto S = ellipsoids ? shape->cview() : View<const Real>{};
  const auto Sb = shape_build_.cview();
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
        Real dh = hv[i] > hb[i] ? hv[i] - hb[i] : 0.0;
        if (ellipsoids) {
          Real f2 = 0.0;  // |h S - h_b S_b|_F^2, off-diagonal components twice
          for (int k = 0; k < 6; ++k) {
            const Real c = hv[i] * S[6 * i + k] - hb[i] * Sb[6 * i + k];
            f2 += (k < 3 ? 1.0 : 2.0) * c * c;
          }
          dh = std::sqrt(f2);
        }
        const Real s = std::sqrt(d2) + dh;
        if (s > m) m = s;
      },
      Max<Real>(worst));
  return worst;
}

std::vector<Index> NeighborSearch::cellOrder(const Array<Real>& x_array, const Array<Real>& h_array,
                                             const Array<Index>& part_array) const {
  const Index n = h_array.size();
  const auto x = hostRead(x_array);
  const auto h = hostRead(h_array);
  const auto part = hostRead(part_array);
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
      const Array<GlobalId>&, const std::vector<Index>&, Real, const Periodic&, const Mirror&, \
      Index, const ParticleLinks*, const Array<Real>*);                                        \
  template Real NeighborSearch::motion<Exec>(const Array<Real>&, const Array<Real>&,           \
                                             const Array<std::uint8_t>&, const Array<Real>*)   \
      const;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_NEIGHBOR_INSTANTIATE)

}  // namespace ejecta::sph
