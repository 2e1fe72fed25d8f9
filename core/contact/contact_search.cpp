/// \file
/// ContactSystem's search upkeep: segment boxes, the segment grid, each side's candidate
/// segments per slave, and the staleness test that decides when to search again.
#include <algorithm>
#include <cmath>
#include <vector>

#include "backends/parallel.hpp"
#include "core/contact/contact_system.hpp"

namespace ejecta::contact {

namespace {

/// Box of every segment, inflated by the reach and at least by half the segment's size (a
/// slave stays a candidate down to the depth at which it is dropped,
/// kernels/contact/penalty.hpp); lo, hi: the boxes' bounds; returns the largest box extent.
Real segmentBoxes(const Array<Index>& seg_array, const Array<Real>& x_array, Real reach,
                  const std::vector<std::uint8_t>& near, Array<Real>& box_array, Real lo[3],
                  Real hi[3]) {
  const Index nseg = seg_array.size() / 4;
  const auto seg = hostRead(seg_array);
  const auto x = hostRead(x_array);
  box_array.resize(6 * nseg);
  auto box = hostEdit(box_array);
  Real cell = 0.0;
  for (int a = 0; a < 3; ++a) lo[a] = 1e300, hi[a] = -1e300;
  for (Index g = 0; g < nseg; ++g) {
    Real* b = &box[6 * g];
    for (int a = 0; a < 3; ++a) {
      b[a] = 1e300;
      b[3 + a] = -1e300;
    }
    if (!near.empty() && !near[g]) continue;  // far from every slave here: an empty box
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) {
        const Real v = x[3 * seg[4 * g + k] + a];
        b[a] = std::min(b[a], v);
        b[3 + a] = std::max(b[3 + a], v);
      }
    const Real pad = std::max(reach, 0.5 * std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]}));
    for (int a = 0; a < 3; ++a) {
      b[a] -= pad;
      b[3 + a] += pad;
      lo[a] = std::min(lo[a], b[a]);
      hi[a] = std::max(hi[a], b[3 + a]);
      cell = std::max(cell, b[3 + a] - b[a]);
    }
  }
  if (lo[0] > hi[0])  // no segment near: a one-cell grid holding none
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = 0.0, cell = 1.0;
  return cell;
}

}  // namespace

void ContactSystem::binSegments(Contact& c, const Real lo[3], const Real hi[3], Real cell) {
  // Cells half as large as the largest inflated box: a segment touches at most 27 (on a flat
  // face about 9), and a slave tests about 9 boxes of its cell (about 16 with cells as large as
  // the box, which cost the search 40 % more: perf/RESULTS.md). The candidates, and their order
  // (increasing segment), do not depend on the cell. Enlarged while the grid would hold more
  // than 4 cells per segment.
  const Index nseg = c.seg.size() / 4;
  auto cellsFor = [&](Real h) {
    double n = 1.0;
    for (int a = 0; a < 3; ++a) n *= std::floor((hi[a] - lo[a]) / h) + 1.0;
    return n;
  };
  cell *= 0.5;
  while (cellsFor(cell) > 4.0 * double(nseg) + 64.0) cell *= 1.5;
  SegmentGrid& G = c.grid;
  G.cell = cell;
  G.inv_cell = 1.0 / cell;
  Index ncell = 1;
  for (int a = 0; a < 3; ++a) {
    G.origin[a] = lo[a];
    G.dims[a] = static_cast<Index>(G.coord(hi[a], a)) + 1;
    ncell *= G.dims[a];
  }
  const auto box = hostRead(c.box);
  // f(cell) for every cell segment g's box touches.
  auto forCells = [&](Index g, auto&& f) {
    Index r0[3], r1[3];
    const Real* b = &box[6 * g];
    for (int a = 0; a < 3; ++a) {
      r0[a] = std::clamp(static_cast<Index>(G.coord(b[a], a)), Index(0), G.dims[a] - 1);
      r1[a] = std::clamp(static_cast<Index>(G.coord(b[3 + a], a)), Index(0), G.dims[a] - 1);
    }
    for (Index k = r0[2]; k <= r1[2]; ++k)
      for (Index j = r0[1]; j <= r1[1]; ++j)
        for (Index i = r0[0]; i <= r1[0]; ++i) f((k * G.dims[1] + j) * G.dims[0] + i);
  };
  std::vector<Index> start(static_cast<std::size_t>(ncell) + 1, 0);
  for (Index g = 0; g < nseg; ++g) forCells(g, [&](Index q) { ++start[q + 1]; });
  for (Index q = 0; q < ncell; ++q) start[q + 1] += start[q];
  std::vector<Index> items(static_cast<std::size_t>(start[ncell]));
  std::vector<Index> fill(start.begin(), start.begin() + ncell);
  for (Index g = 0; g < nseg; ++g) forCells(g, [&](Index q) { items[fill[q]++] = g; });
  assignFromHost<Index>(c.grid_start, start);
  assignFromHost<Index>(c.grid_items, items);
  G.start = c.grid_start.cview();
  G.items = c.grid_items.cview();
}

std::vector<Index> ContactSystem::forceCuts(const Side& sd, Index parts) {
  // The slaves near the surface, which cost nearly all of the pass, lie together (a slave's
  // closest-point solves against the clearing of its slots: about 8 to 1).
  const auto count = hostRead(sd.count);
  return weightedCuts(sd.ids.size(), parts, [&](Index q) { return 1 + 8 * count[q]; });
}

template <class Exec>
void ContactSystem::findCandidates(const Contact& c, Side& sd, const NodeState& nodes,
                                   const ParticleState& particles) {
  const Index n = sd.ids.size();
  SurfaceView m;
  m.seg = c.seg.cview();
  m.x = nodes.position().cview();
  m.box = c.box.cview();
  CandidateQuery cq{c.grid, m, slaveViews(sd, nodes, particles)};
  sd.count.resize(n);
  sd.offset.resize(n + 1);
  parallel_for<Exec>("ejecta::contact::count_candidates", Range{0, n},
                     CountCandidates{cq, sd.count.view()});
  const auto count = sd.count.cview();
  const auto offset = sd.offset.view();
  const Index total = parallel_scan<Exec, Index>("ejecta::contact::candidate_offsets", Range{0, n},
                                                 [=](Index q, Index& acc, bool final) {
                                                   if (final) offset[q] = acc;
                                                   acc += count[q];
                                                 });
  hostEdit(sd.offset)[n] = total;
  if (sd.list.size() < total) sd.list.resize(total);
  parallel_for<Exec>("ejecta::contact::fill_candidates", Range{0, n},
                     FillCandidates{cq, sd.offset.cview(), sd.list.view()});
  sd.cut = forceCuts(sd, static_cast<Index>(Exec::concurrency()));
  sd.x_build.resize(3 * n);
  recordPositions<Exec>(sd.particles ? particles.position() : nodes.position(), sd.ids, sd.x_build);
}

template <class Exec>
void ContactSystem::search(Contact& c, const NodeState& nodes, const ParticleState& particles) {
  Real lo[3], hi[3];
  const Real cell = segmentBoxes(c.seg, nodes.position(), c.reach, c.near, c.box, lo, hi);
  binSegments(c, lo, hi, cell);
  for (int k = 0; k < c.n_sides; ++k) findCandidates<Exec>(c, c.sides[k], nodes, particles);
  c.master_x_build.resize(3 * c.master_nodes.size());
  recordPositions<Exec>(nodes.position(), c.master_nodes, c.master_x_build);
  ++c.builds;
}

template <class Exec>
void ContactSystem::recordPositions(const Array<Real>& x_array, const Array<Index>& ids_array,
                                    Array<Real>& x_build) {
  const auto x = x_array.cview();
  const auto ids = ids_array.cview();
  const auto xb = x_build.view();
  parallel_for<Exec>("ejecta::contact::positions_at_build", Range{0, ids.size()}, [=](Index q) {
    for (int a = 0; a < 3; ++a) xb[3 * q + a] = x[3 * ids[q] + a];
  });
}

template <class Exec>
void ContactSystem::motions(const Contact& c, const NodeState& nodes,
                            const ParticleState& particles, Real* moves) const {
  auto maxMove = [](const Array<Real>& x_build, View<const Real> x, View<const Index> ids,
                    Index count) {
    const auto xb = x_build.cview();
    Real worst = 0.0;
    parallel_reduce<Exec>(
        "ejecta::contact::staleness", Range{0, count},
        [=](Index q, Real& m) {
          Real d2 = 0.0;
          for (int a = 0; a < 3; ++a) {
            const Real d = x[3 * ids[q] + a] - xb[3 * q + a];
            d2 += d * d;
          }
          if (d2 > m) m = d2;
        },
        Max<Real>(worst));
    return std::sqrt(worst);
  };
  // On ranks the owned master nodes (the first ones: they ascend in local index); the others
  // may not have travelled since the search, and their owners measure them.
  Index masters = c.master_nodes.size();
  if (links_) {
    const auto m = hostRead(c.master_nodes);
    masters =
        static_cast<Index>(std::lower_bound(m.begin(), m.end(), nodes.ownedCount()) - m.begin());
  }
  moves[0] = maxMove(c.master_x_build, nodes.position().cview(), c.master_nodes.cview(), masters);
  for (int k = 0; k < c.n_sides; ++k) {
    const Side& sd = c.sides[k];
    const auto x = sd.particles ? particles.position().cview() : nodes.position().cview();
    moves[1 + k] = maxMove(sd.x_build, x, sd.ids.cview(), sd.ids.size());
  }
}

template <class Exec>
bool ContactSystem::stale(const Contact& c, const NodeState& nodes,
                          const ParticleState& particles) const {
  Real moves[3] = {0, 0, 0};
  motions<Exec>(c, nodes, particles, moves);
  for (int k = 0; k < c.n_sides; ++k)
    if (moves[1 + k] + moves[0] >= c.skin) return true;
  return false;
}

#define EJECTA_CONTACT_SEARCH_INSTANTIATE(Exec)                                                    \
  template void ContactSystem::search<Exec>(Contact&, const NodeState&, const ParticleState&);     \
  template bool ContactSystem::stale<Exec>(const Contact&, const NodeState&, const ParticleState&) \
      const;                                                                                       \
  template void ContactSystem::motions<Exec>(const Contact&, const NodeState&,                     \
                                             const ParticleState&, Real*) const;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_CONTACT_SEARCH_INSTANTIATE)

}  // namespace ejecta::contact
