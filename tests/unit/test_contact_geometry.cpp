/// \file
/// Contact geometry (kernels/contact/penalty.hpp): the closest point on a warped face, and
/// which faces a slave may touch down on. Both regressions come from the land mine bed with a
/// contact on its plain soil (issue 16), where each made energy from nowhere.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "backends/array.hpp"
#include "kernels/contact/penalty.hpp"

namespace ejecta {
namespace {

using namespace contact;

// A face of the 2 mm land mine mesh at 37 us, folded into a sliver (node positions in mm, in
// the segment's order), and a particle 10 mm beside it. Four Gauss-Newton steps ended with
// natural coordinates in range and s = 0.5 mm along a normal the particle is nowhere near: the
// particle took a 2 MN force from a face 10 mm away. Whenever the answer says "inside", the
// offset to the closest point must lie along the normal: its part off the normal at most 5 %
// of the face's size (the clamp to the face's outline, within its 1 % margin, leaves less).
TEST(ContactGeometry, ClosestPointOnAWarpedFaceIsOnTheNormal) {
  const Real X[4][3] = {{18.00e-3, 23.96e-3, -3.58e-3},
                        {18.22e-3, 23.59e-3, -2.97e-3},
                        {20.62e-3, 26.28e-3, -3.45e-3},
                        {19.39e-3, 25.84e-3, -5.50e-3}};
  const Real p[3] = {8.70e-3, 20.70e-3, -13.23e-3};
  auto onNormal = [](const QuadPoint& q, const Real* x) {
    Real d2 = 0.0;
    for (int a = 0; a < 3; ++a) d2 += (x[a] - q.c[a]) * (x[a] - q.c[a]);
    return d2 - q.s * q.s <= 0.0025 * q.size * q.size * (1.0 + 1e-9);
  };
  const QuadPoint q = closestPoint(X, p);
  if (q.inside) {
    EXPECT_TRUE(onNormal(q, p)) << "s " << q.s;
  }
  // The same property over random warped faces and points around them.
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-1.0, 1.0);
  int inside = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Real Y[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (auto& c : Y)
      for (Real& v : c) v += 0.6 * u(rng);
    const Real x[3] = {0.5 + 1.5 * u(rng), 0.5 + 1.5 * u(rng), 2 * u(rng)};
    const QuadPoint r = closestPoint(Y, x);
    if (!r.inside) continue;
    ++inside;
    ASSERT_TRUE(onNormal(r, x)) << "trial " << trial;
  }
  EXPECT_GT(inside, 1000);  // the sweep exercises the property
}

template <class T>
void put(HostArray<T>& a, const std::vector<T>& v) {
  assignFromHost<T>(a, std::span<const T>(v));
}

/// One slave against one flat face z = 0 (unit square, normal +z, a rigid master): the
/// penalty pass's force on it, for a slave at x with contact thickness t, held (a stiffness
/// from an earlier touch-down) or not.
Real passForce(const Real x[3], Real t, Real held) {
  HostArray<Index> seg("seg"), ids("ids"), offset("o"), count("c"), list("l"), slave_seg("ss");
  HostArray<Real> xn("xn"), vn("vn"), mn("mn"), box("box"), xs("xs"), vs("vs"), ms("ms");
  HostArray<Real> thick("t"), force("f"), coord("xi"), pen("pen"), stiff("k");
  put<Index>(seg, {0, 1, 2, 3});
  put<Real>(xn, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  put<Real>(vn, std::vector<Real>(12, 0.0));
  put<Real>(mn, std::vector<Real>(4, 1.0));
  put<Real>(box, {-1, -1, -1, 2, 2, 1});
  put<Index>(ids, {0}), put<Index>(offset, {0});
  put<Index>(count, {1}), put<Index>(list, {0});
  put<Index>(slave_seg, {-1});
  put<Real>(xs, {x[0], x[1], x[2]}), put<Real>(vs, {0, 0, 0});
  put<Real>(ms, {1.0}), put<Real>(thick, {t});
  put<Real>(force, {0, 0, 0}), put<Real>(coord, {0, 0});
  put<Real>(pen, {0}), put<Real>(stiff, {held});
  PenaltyParams p{};
  p.dt = 1e-3, p.scale = 0.1, p.dt_factor = 0.5, p.rigid_master = 1;
  PenaltyForce f{SurfaceView{seg.cview(), xn.cview(), vn.cview(), mn.cview(), box.cview()},
                 SlaveViews{ids.cview(), xs.cview(), vs.cview(), ms.cview(), thick.cview()},
                 offset.cview(),
                 count.cview(),
                 list.cview(),
                 p,
                 slave_seg.view(),
                 force.view(),
                 coord.view(),
                 pen.view(),
                 stiff.view()};
  ValLoc<Real> dt_min{std::numeric_limits<Real>::max(), -1};
  f(0, dt_min);
  return hostRead(force)[2];
}

// A slave not in contact is found 0.3 face sizes under the face, inside its outline: it came
// round the face's edge from beside it (no step lets an approaching slave move that far), so it
// does not touch down. A held slave at the same depth is pushed out, and a slave touching down
// within a quarter of the face's size is too.
TEST(ContactGeometry, NoTouchDownFromBehindAFace) {
  const Real t = 0.1;
  const Real deep[3] = {0.5, 0.5, -0.3}, shallow[3] = {0.5, 0.5, 0.05};
  EXPECT_EQ(passForce(deep, t, 0.0), 0.0);
  EXPECT_GT(passForce(deep, t, 1e5), 0.0);
  EXPECT_GT(passForce(shallow, t, 0.0), 0.0);
}

}  // namespace
}  // namespace ejecta
