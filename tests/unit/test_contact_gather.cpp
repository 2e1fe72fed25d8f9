/// \file
/// The contact force gather (kernels/contact/force_gather.hpp) against the serial loop it
/// replaced: on a quad surface with slaves touching random segments, some of them master nodes
/// themselves, the node and particle forces must be bit-identical to adding each slave's
/// force in slave order, on every backend and thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "backends/array.hpp"
#include "backends/parallel.hpp"
#include "kernels/contact/force_gather.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

using namespace contact;

struct Surface {
  Index nx = 0, ny = 0;
  std::vector<Index> seg;     // 4 per quad
  std::vector<Index> master;  // sorted unique nodes
  std::vector<Index> face_offset, face;
};

/// (nx x ny) nodes, (nx-1)(ny-1) quads; the master nodes and their faces as set-up builds them.
Surface gridSurface(Index nx, Index ny) {
  Surface s;
  s.nx = nx, s.ny = ny;
  for (Index j = 0; j + 1 < ny; ++j)
    for (Index i = 0; i + 1 < nx; ++i) {
      const Index n0 = j * nx + i;
      for (Index n : {n0, n0 + 1, n0 + nx + 1, n0 + nx}) s.seg.push_back(n);
    }
  for (Index n = 0; n < nx * ny; ++n) s.master.push_back(n);
  s.face_offset.assign(s.master.size() + 1, 0);
  for (Index n : s.seg) ++s.face_offset[n + 1];
  for (std::size_t m = 0; m < s.master.size(); ++m) s.face_offset[m + 1] += s.face_offset[m];
  std::vector<Index> fill(s.face_offset.begin(), s.face_offset.end() - 1);
  s.face.resize(s.seg.size());
  for (Index k = 0; k < static_cast<Index>(s.seg.size()); ++k) s.face[fill[s.seg[k]]++] = k;
  return s;
}

template <class Exec>
void gather(const Surface& S, const std::vector<Index>& ids, const std::vector<Index>& seg,
            const std::vector<Real>& force, const std::vector<Real>& coord,
            std::vector<Real>& node_force) {
  HostArray<Index> master("m"), face_offset("fo"), face("f"), sids("ids"), sseg("seg");
  HostArray<Real> f("f"), xi("xi"), out("out");
  assignFromHost<Index>(master, S.master), assignFromHost<Index>(face_offset, S.face_offset);
  assignFromHost<Index>(face, S.face), assignFromHost<Index>(sids, ids);
  assignFromHost<Index>(sseg, seg), assignFromHost<Real>(f, force);
  assignFromHost<Real>(xi, coord), assignFromHost<Real>(out, node_force);
  // Which slaves are master nodes, and each master node's slave index.
  HostArray<Index> self("self", static_cast<Index>(S.master.size()), -1);
  HostArray<std::uint8_t> on("on", static_cast<Index>(ids.size()), 0);
  for (Index q = 0; q < static_cast<Index>(ids.size()); ++q) self[ids[q]] = q, on[q] = 1;
  const Index n = static_cast<Index>(ids.size()), nseg = static_cast<Index>(S.seg.size() / 4);
  parallel_for<Exec>(
      "t::slaves", Range{0, n},
      ApplySlaveForces{sids.cview(), sseg.cview(), on.cview(), f.cview(), out.view()});
  HostArray<Index> offset("o", nseg + 1, 0), cursor("c", nseg, 0), bucket("b", n);
  parallel_for<Exec>("t::count", Range{0, n}, CountSlavesBySegment{sseg.cview(), cursor.view()});
  for (Index g = 0; g < nseg; ++g) offset[g + 1] = offset[g] + cursor[g];
  for (Index g = 0; g < nseg; ++g) cursor[g] = offset[g];
  parallel_for<Exec>("t::fill", Range{0, n},
                     FillSlavesBySegment{sseg.cview(), cursor.view(), bucket.view()});
  // Keys in slave order (slaves given in the order of their global ids).
  HostArray<GlobalId> key("key", n);
  for (Index q = 0; q < n; ++q) key[q] = q;
  parallel_for<Exec>("t::sort", Range{0, nseg},
                     SortBucket{offset.cview(), key.cview(), bucket.view()});
  parallel_for<Exec>("t::gather", Range{0, master.size()},
                     GatherMasterForces{master.cview(), face_offset.cview(), face.cview(),
                                        offset.cview(), bucket.cview(), self.cview(), sseg.cview(),
                                        key.cview(), f.cview(), xi.cview(), out.view()});
  std::copy(out.begin(), out.end(), node_force.begin());
}

TEST(ContactGather, BitIdenticalToTheSerialSlaveLoop) {
  test::onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Surface S = gridSurface(41, 37);
    const Index nn = S.nx * S.ny, nseg = static_cast<Index>(S.seg.size() / 4);
    std::mt19937 rng(12345);
    // Slaves: a random third of the nodes (all of them master nodes: the ordering case).
    std::vector<Index> ids;
    for (Index n = 0; n < nn; ++n)
      if (rng() % 3 == 0) ids.push_back(n);
    const Index n = static_cast<Index>(ids.size());
    std::vector<Index> seg(n);
    std::vector<Real> force(3 * n), coord(2 * n);
    std::uniform_real_distribution<Real> u(-1.0, 1.0);
    for (Index q = 0; q < n; ++q) {
      const auto r = rng() % 10;
      seg[q] = r == 0   ? -1
               : r == 1 ? kPunchedThrough
                        : static_cast<Index>(rng() % static_cast<unsigned>(nseg));
      for (int a = 0; a < 3; ++a) force[3 * q + a] = u(rng) * std::pow(10.0, 3.0 * u(rng));
      coord[2 * q] = u(rng), coord[2 * q + 1] = u(rng);
    }
    // Crowd a few segments with many slaves (the per-bucket sort and the merge).
    for (Index q = 0; q < n; q += 7) seg[q] = (q / 7) % 3;
    std::vector<Real> start(3 * nn);
    for (Real& x : start) x = u(rng);
    // Reference: the serial loop over the slaves.
    std::vector<Real> ref = start;
    for (Index q = 0; q < n; ++q) {
      const Index g = seg[q];
      if (g < 0) continue;
      for (int a = 0; a < 3; ++a) ref[3 * ids[q] + a] += force[3 * q + a];
      Real N[4];
      quadShape(coord[2 * q], coord[2 * q + 1], N);
      for (int v = 0; v < 4; ++v)
        for (int a = 0; a < 3; ++a) ref[3 * S.seg[4 * g + v] + a] -= N[v] * force[3 * q + a];
    }
    std::vector<Real> got = start;
    gather<Exec>(S, ids, seg, force, coord, got);
    ASSERT_EQ(got.size(), ref.size());
    Index differ = 0;
    for (std::size_t k = 0; k < ref.size(); ++k)
      differ += std::memcmp(&got[k], &ref[k], sizeof(Real)) != 0 ? 1 : 0;
    EXPECT_EQ(differ, 0) << "node force components not bit-identical to the serial loop";
  });
}

TEST(ContactGather, PassTotalsCountAndSum) {
  test::onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    HostArray<Index> seg("seg"), cseg("cseg");
    HostArray<Real> force("force"), pen("pen"), coord("coord"), x("x");
    const std::vector<Index> s{0, -1, kPunchedThrough, 3, 3, -1};
    const std::vector<Real> f{1, 2, 3, 9, 9, 9, 9, 9, 9, 4, 5, 6, 0.5, 0.25, 0.125, 9, 9, 9};
    const std::vector<Real> p{0.1, 9, 9, 0.3, 0.2, 9};
    // Segment 0: the square [0, 2]^2 at z = 0 (nodes 0-3); segment 3: the same at z = 1
    // (nodes 4-7); segments 1, 2 unused. Slave 0 at the centre of segment 0, slave 3 at
    // (0.5, -0.5) of segment 3, slave 4 at its centre.
    const std::vector<Index> c{0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0, 4, 5, 6, 7};
    const std::vector<Real> xn{0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0,
                               0, 0, 1, 2, 0, 1, 2, 2, 1, 0, 2, 1};
    const std::vector<Real> xi{0, 0, 9, 9, 9, 9, 0.5, -0.5, 0, 0, 9, 9};
    assignFromHost<Index>(seg, s), assignFromHost<Real>(force, f), assignFromHost<Real>(pen, p);
    assignFromHost<Index>(cseg, c), assignFromHost<Real>(x, xn), assignFromHost<Real>(coord, xi);
    PassTotals t;
    parallel_reduce<Exec>("t::totals", Range{0, 6},
                          SumPassTotals{seg.cview(),
                                        cseg.cview(),
                                        force.cview(),
                                        pen.cview(),
                                        coord.cview(),
                                        x.cview(),
                                        {1, 0, 0}},
                          PassTotalsReducer{t});
    EXPECT_EQ(t.active, 3);
    EXPECT_EQ(t.punched, 1);
    EXPECT_EQ(t.max_penetration, 0.3);
    EXPECT_EQ(t.force[0], 5.5);
    EXPECT_EQ(t.force[1], 7.25);
    EXPECT_EQ(t.force[2], 9.125);
    // About (1, 0, 0), the contact points (1, 1, 0), (1.5, 0.5, 1), (1, 1, 1): r x f summed by
    // hand, (3, 0, -1) + (-2, 1, 0.5) + (-0.125, 0.5, -0.5); every term exact in binary.
    EXPECT_EQ(t.moment[0], 0.875);
    EXPECT_EQ(t.moment[1], 1.5);
    EXPECT_EQ(t.moment[2], -1.0);
  });
}

}  // namespace
}  // namespace ejecta
