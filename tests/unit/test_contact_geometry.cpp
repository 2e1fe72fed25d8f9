/// \file
/// Contact geometry (kernels/contact/penalty.hpp): the closest point on a warped face, which
/// faces a slave may touch down on, the rounded edges of the surface and the springs one slave
/// holds on several faces. Every regression comes from the land mine bed with a contact on its
/// plain soil (issue 16), where each made energy from nowhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <utility>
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

/// One slave against a few faces of a rigid master (every face a candidate), with its
/// per-slot records kept from pass to pass as the contact system keeps them.
struct OneSlave {
  std::vector<Real> x;      ///< master node positions, 3 per node
  std::vector<Index> quad;  ///< 4 node ids per face, counter-clockwise seen from outside
  Real t = 0.05;            ///< contact thickness
  Real v[3] = {0, 0, 0};    ///< slave velocity over the last step
  Real dt_last = 0.0;       ///< the last step (0: the initial state, no history)
  HostArray<Index> seg{"seg", kContactSlots, -1};
  HostArray<Real> force{"f", 3 * kContactSlots, 0.0}, coord{"xi", 2 * kContactSlots, 0.0};
  HostArray<Real> pen{"pen", kContactSlots, 0.0}, stiff{"k", kContactSlots, 0.0};
  HostArray<Real> rest{"rest", kContactSlots, 0.0};

  Index node(Real a, Real b, Real c) {
    x.insert(x.end(), {a, b, c});
    return static_cast<Index>(x.size() / 3 - 1);
  }
  void face(Index a, Index b, Index c, Index d) { quad.insert(quad.end(), {a, b, c, d}); }
  /// A held spring on face g (the record an earlier pass left).
  void hold(Index g, Real k) { seg[0] = g, stiff[0] = k; }

  void pass(const Real p_slave[3]) {
    HostArray<Index> sg("sg"), ids("ids"), offset("o"), count("c"), list("l");
    HostArray<Real> xn("xn"), vn("vn"), mn("mn"), box("box"), xs("xs"), vs("vs"), ms("ms");
    HostArray<Real> thick("t");
    const Index nf = static_cast<Index>(quad.size() / 4);
    std::vector<Index> all(static_cast<std::size_t>(nf));
    for (Index g = 0; g < nf; ++g) all[g] = g;
    put<Index>(sg, quad), put<Real>(xn, x);
    put<Real>(vn, std::vector<Real>(x.size(), 0.0));
    put<Real>(mn, std::vector<Real>(x.size() / 3, 1.0));
    put<Real>(box, std::vector<Real>(6 * nf, 0.0));  // the pass itself does not read it
    put<Index>(ids, {0}), put<Index>(offset, {0}), put<Index>(count, {nf}), put<Index>(list, all);
    put<Real>(xs, {p_slave[0], p_slave[1], p_slave[2]}), put<Real>(vs, {v[0], v[1], v[2]});
    put<Real>(ms, {1.0}), put<Real>(thick, {t});
    PenaltyParams p{};
    p.dt = 1e-3, p.dt_last = dt_last, p.scale = 0.1, p.dt_factor = 0.5, p.rigid_master = 1;
    PenaltyForce f{SurfaceView{sg.cview(), xn.cview(), vn.cview(), mn.cview(), box.cview()},
                   SlaveViews{ids.cview(), xs.cview(), vs.cview(), ms.cview(), thick.cview()},
                   offset.cview(),
                   count.cview(),
                   list.cview(),
                   p,
                   seg.view(),
                   force.view(),
                   coord.view(),
                   pen.view(),
                   stiff.view(),
                   rest.view()};
    ValLoc<Real> dt_min{std::numeric_limits<Real>::max(), -1};
    f(0, dt_min);
  }
  int springs() const {
    int n = 0;
    for (int j = 0; j < kContactSlots; ++j) n += seg[j] >= 0 ? 1 : 0;
    return n;
  }
  Real F(int a) const {
    Real s = 0.0;
    for (int j = 0; j < kContactSlots; ++j) s += force[3 * j + a];
    return s;
  }
  /// Stored spring energy: sum of k p^2 / 2 over the springs.
  Real energy() const {
    Real e = 0.0;
    for (int j = 0; j < kContactSlots; ++j) e += 0.5 * stiff[j] * pen[j] * pen[j];
    return e;
  }
};

/// The stiffness a touch-down gives a unit slave mass: s m / dt^2 (OneSlave's parameters).
constexpr Real kTouchDown = 0.1 / (1e-3 * 1e-3);

// A slave not in contact is found 0.3 face sizes under the face, inside its outline: it came
// round the face's edge from beside it (no step lets an approaching slave move that far), so it
// does not touch down. A held slave at the same depth is pushed out, and a slave touching down
// within a quarter of the face's size is too.
TEST(ContactGeometry, NoTouchDownFromBehindAFace) {
  auto pass = [](const Real x[3], bool held) {
    OneSlave s;
    s.t = 0.1;
    s.face(s.node(0, 0, 0), s.node(1, 0, 0), s.node(1, 1, 0), s.node(0, 1, 0));
    if (held) s.hold(0, 1e5);
    s.pass(x);
    return s.F(2);
  };
  const Real deep[3] = {0.5, 0.5, -0.3}, shallow[3] = {0.5, 0.5, 0.05};
  EXPECT_EQ(pass(deep, false), 0.0);
  EXPECT_GT(pass(deep, true), 0.0);
  EXPECT_GT(pass(shallow, false), 0.0);
}

// A slave sliding in under the free edge of an overhang (a 0.2 thick slab's underside, tip
// and top), 0.3 t below the underside's plane. Beside the face it used to have no contact, and
// the spring appeared compressed by 0.7 t the moment it passed the 1 % margin of the face's
// outline: 90 J at once on the 2 mm land mine bed at 61 us. The slab's bottom edge is a rounded
// edge now: the penetration may change no faster than the slave moves (it is the thickness
// minus a distance), along the whole path, and ends at 0.7 t under the face.
TEST(ContactGeometry, SlidingUnderAnOverhangsEdgeLoadsTheSpringContinuously) {
  OneSlave s;
  const Real h = 0.2;
  const Index b0 = s.node(0, 0, 0), b1 = s.node(1, 0, 0), b2 = s.node(1, 1, 0),
              b3 = s.node(0, 1, 0);
  const Index t0 = s.node(0, 0, h), t1 = s.node(1, 0, h), t2 = s.node(1, 1, h),
              t3 = s.node(0, 1, h);
  s.face(b0, b3, b2, b1);  // underside, normal -z
  s.face(t0, t1, t2, t3);  // top, +z
  s.face(b1, b2, t2, t1);  // tip x = 1, +x
  const Real z = -0.3 * s.t, dx = 1e-4;
  Real pen_prev = 0.0, worst = 0.0;
  for (Real xs = 1.2; xs >= 0.8; xs -= dx) {
    const Real p[3] = {xs, 0.5, z};
    s.pass(p);
    ASSERT_LE(s.springs(), 1) << "x " << xs;  // underside and tip share the edge: one spring
    const Real pen = s.pen[0];
    worst = std::max(worst, std::fabs(pen - pen_prev));
    pen_prev = pen;
    ASSERT_LE(s.F(2), 0.0);  // pushed down, away from the slab, never up into it
  }
  EXPECT_LE(worst, dx * (1.0 + 1e-9));
  EXPECT_NEAR(pen_prev, 0.7 * s.t, 1e-12);
  EXPECT_EQ(s.F(0), 0.0);
  EXPECT_EQ(s.seg[0], 0);  // on the underside
}

// A slave squeezed in a crevice 1.5 t wide (a floor and a ceiling that share no node): both
// walls push it, so the force is continuous through the middle (with one spring on the nearer
// wall it flipped from +k t/4 to -k t/4 there, and each flip in a step made energy: 71 J at
// one switch on the 2 mm bed). At the middle the two forces cancel; off it the restoring force
// is 2 k times the offset.
TEST(ContactGeometry, BothWallsOfACrevicePush) {
  OneSlave s;
  const Real w = 1.5 * s.t;
  s.face(s.node(0, 0, 0), s.node(1, 0, 0), s.node(1, 1, 0), s.node(0, 1, 0));  // floor, +z
  s.face(s.node(0, 0, w), s.node(0, 1, w), s.node(1, 1, w), s.node(1, 0, w));  // ceiling, -z
  const Real mid[3] = {0.5, 0.5, 0.5 * w};
  s.pass(mid);
  ASSERT_EQ(s.springs(), 2);
  EXPECT_NEAR(s.pen[0], 0.25 * s.t, 1e-15);
  EXPECT_NEAR(s.pen[1], 0.25 * s.t, 1e-15);
  EXPECT_NEAR(s.F(2), 0.0, 1e-12 * kTouchDown * s.t);
  const Real e = 0.01 * s.t;
  const Real up[3] = {0.5, 0.5, 0.5 * w + e}, down[3] = {0.5, 0.5, 0.5 * w - e};
  s.pass(up);
  const Real f_up = s.F(2);
  s.pass(down);
  const Real f_down = s.F(2);
  EXPECT_NEAR(f_up, -2.0 * kTouchDown * e, 1e-9 * kTouchDown * s.t);
  EXPECT_NEAR(f_down, 2.0 * kTouchDown * e, 1e-9 * kTouchDown * s.t);
}

// The slave was held on face A; it now lies over A's coplanar neighbour A' (which takes the
// spring on). B, a flap folded under A from A's far edge, shares nodes with A but not with A';
// the slave is 0.5 t above the surface and so behind B. B does not continue A's spring (A' did)
// and a touch-down from behind is no touch-down: one spring, on A', pushing the slave out.
// Before, B inherited A's spring too and pushed the slave down through the surface (580 J on
// the 2 mm bed).
TEST(ContactGeometry, AFaceTheSlaveIsBehindTakesNoSpringOver) {
  OneSlave s;
  const Index a0 = s.node(0, 0, 0), a1 = s.node(0.5, 0, 0), a2 = s.node(0.5, 1, 0);
  const Index a3 = s.node(0, 1, 0), a4 = s.node(1, 0, 0), a5 = s.node(1, 1, 0);
  s.face(a0, a1, a2, a3);                                    // A', x in [0, 0.5]
  s.face(a1, a4, a5, a2);                                    // A, x in [0.5, 1]
  s.face(a4, s.node(0, 0, -0.01), s.node(0, 1, -0.01), a5);  // B, under both, normal -z
  s.hold(1, kTouchDown);
  const Real p[3] = {0.45, 0.5, 0.5 * s.t};
  s.pass(p);
  EXPECT_EQ(s.springs(), 1);
  EXPECT_EQ(s.seg[0], 0);
  EXPECT_NEAR(s.F(2), kTouchDown * 0.5 * s.t, 1e-12 * kTouchDown * s.t);
}

// A 2 x 2 patch of flat faces: a slave at a fixed height 0.4 t above it, moving across the
// shared edges and the middle vertex, has one spring all the way, with the same penetration and
// a force along the normal (the boundary distances of the neighbours tie with the interior one
// on the edges and never add a second spring).
TEST(ContactGeometry, OneSpringAcrossTheEdgesOfAFlatPatch) {
  OneSlave s;
  Index n[3][3];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) n[j][i] = s.node(0.5 * i, 0.5 * j, 0.0);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) s.face(n[j][i], n[j][i + 1], n[j + 1][i + 1], n[j + 1][i]);
  s.hold(0, kTouchDown);
  for (int k = 0; k <= 100; ++k) {
    const Real u = 0.3 + 0.4 * k / 100.0;  // through (0.5, 0.5) diagonally
    const Real p[3] = {u, u, 0.4 * s.t};
    s.pass(p);
    ASSERT_EQ(s.springs(), 1) << "u " << u;
    EXPECT_NEAR(s.pen[0], 0.6 * s.t, 1e-15);
    EXPECT_EQ(s.stiff[0], kTouchDown);  // held across the faces
    EXPECT_NEAR(s.F(0), 0.0, 1e-12 * kTouchDown * s.t);
    EXPECT_NEAR(s.F(1), 0.0, 1e-12 * kTouchDown * s.t);
  }
}

// A spring touches down compressed by what the slave came in by during the last step, not by
// the depth it lies at: the fault of the 1.6 mm land mine bed at 60 us (a soil particle lay
// 0.86 t inside a plain-soil face with no spring, having moved away from it; when it turned
// back the spring appeared compressed by 0.86 t and threw it out: 790 J from nowhere).
// The slave comes in by 0.01 t in the step: the spring pushes from 0.85 t (its rest depth),
// with k x 0.01 t. One that arrives from outside the thickness in the step (the usual
// touch-down) gets the whole penetration, as before.
TEST(ContactGeometry, TouchDownCompressesOnlyBySlavesLastStep) {
  auto touch = [](Real depth_now, Real came_in) {
    OneSlave s;
    s.face(s.node(0, 0, 0), s.node(1, 0, 0), s.node(1, 1, 0), s.node(0, 1, 0));
    s.dt_last = 1e-3;
    s.v[2] = -came_in * s.t / s.dt_last;
    const Real p[3] = {0.5, 0.5, (1.0 - depth_now) * s.t};
    s.pass(p);
    EXPECT_EQ(s.springs(), 1);
    return std::pair<Real, Real>{s.F(2), s.rest[0]};
  };
  const auto [f_inside, rest_inside] = touch(0.86, 0.01);
  EXPECT_NEAR(rest_inside, 0.85 * 0.05, 1e-15);
  EXPECT_NEAR(f_inside, kTouchDown * 0.01 * 0.05, 1e-9 * kTouchDown * 0.05);
  const auto [f_outside, rest_outside] = touch(0.3, 0.5);  // was 0.2 t in front of the thickness
  EXPECT_EQ(rest_outside, 0.0);
  EXPECT_NEAR(f_outside, kTouchDown * 0.3 * 0.05, 1e-9 * kTouchDown * 0.05);
}

// A slave that lay behind the face's plane and beside it a step ago came round the face's
// edge (it is in front of the rounded edge now, 0.78 t in): nothing compressed its spring, which
// starts relaxed and pushes from there as the slave goes deeper. Withdrawing past the rest depth
// takes the rest depth with it (the spring never pulls the slave back in) and the spring pushes
// from the new depth when the slave returns.
TEST(ContactGeometry, ASpringFromRoundAnEdgeStartsRelaxedAndFollowsAWithdrawal) {
  OneSlave s;
  s.face(s.node(0, 0, 0), s.node(1, 0, 0), s.node(1, 1, 0), s.node(0, 1, 0));
  s.dt_last = 1e-3;
  auto at = [&](Real x, Real z) {
    const Real p[3] = {x, 0.5, z};
    s.pass(p);
    return std::hypot(s.F(0), s.F(2));
  };
  auto pen = [&](Real x, Real z) { return s.t - std::hypot(x - 1.0, z); };
  // A step ago at (1.03, -0.005): beside the face and below its plane; now at (1.01, 0.005),
  // approaching the edge (v_n < 0 along the edge's direction).
  s.v[0] = -0.02 / s.dt_last, s.v[2] = 0.01 / s.dt_last;
  EXPECT_EQ(at(1.01, 0.005), 0.0);
  ASSERT_EQ(s.springs(), 1);
  EXPECT_NEAR(s.rest[0], pen(1.01, 0.005), 1e-15);
  EXPECT_NEAR(s.rest[0], 0.78 * s.t, 0.01 * s.t);
  const Real rest = s.rest[0];
  EXPECT_NEAR(at(1.005, 0.005), kTouchDown * (pen(1.005, 0.005) - rest), 1e-9 * kTouchDown * s.t);
  EXPECT_EQ(s.rest[0], rest);       // held
  EXPECT_EQ(at(1.03, 0.005), 0.0);  // withdrawn past the rest depth
  EXPECT_NEAR(s.rest[0], pen(1.03, 0.005), 1e-15);
  const Real rest2 = s.rest[0];
  EXPECT_NEAR(at(1.02, 0.005), kTouchDown * (pen(1.02, 0.005) - rest2), 1e-9 * kTouchDown * s.t);
}

// A slave that sat 0.07 t behind face A (inside its outline: deeper than its thickness, so no
// touch-down) touches the rounded edge of A's folded neighbour B barely (0.008 t): a relaxed
// spring on B. At the next pass A is nearer and takes the spring over (they share an edge).
// A a step ago was already 1.07 t deep, deeper than the spring measured on B: the excess was
// never compressed, and the rest depth takes it up (no force). Before, A's whole depth was the
// spring's compression: the 1.6 mm land mine bed's particle thrown out at 9 km/s, 178 J.
TEST(ContactGeometry, ASpringTakenOverByAFacePassedOverKeepsItsCompression) {
  OneSlave s;
  const Index a0 = s.node(0, 0, 0), a1 = s.node(1, 0, 0), a2 = s.node(1, 1, 0),
              a3 = s.node(0, 1, 0);
  s.face(a0, a1, a2, a3);                                    // A, +z
  s.face(a1, s.node(1.5, 0, 0.5), s.node(1.5, 1, 0.5), a2);  // B, folded up, (-1, 0, 1)
  s.dt_last = 1e-3;                                          // at rest for the last step
  const Real p[3] = {1.0 - 0.0495, 0.5, -0.07 * s.t};
  const Real pen_b = s.t - std::hypot(0.0495, 0.07 * s.t);
  ASSERT_GT(pen_b, 0.0);
  ASSERT_LT(pen_b, 0.01 * s.t);
  s.hold(1, kTouchDown);
  s.pen[0] = pen_b, s.rest[0] = pen_b;  // the relaxed spring the touch-down on B left
  s.pass(p);
  ASSERT_EQ(s.springs(), 1);
  EXPECT_EQ(s.seg[0], 0);  // A took it over
  EXPECT_NEAR(s.pen[0], 1.07 * s.t, 1e-12);
  EXPECT_NEAR(s.rest[0], s.pen[0], 1e-12);
  EXPECT_NEAR(s.F(2), 0.0, 1e-9 * kTouchDown * s.t);
}

// The initial state has no step behind it: a slave placed within its thickness is pushed out
// from its whole depth (no rest depth), as before the rest depth existed.
TEST(ContactGeometry, InitialPenetrationPushesFromTheWholeDepth) {
  OneSlave s;
  s.face(s.node(0, 0, 0), s.node(1, 0, 0), s.node(1, 1, 0), s.node(0, 1, 0));
  const Real p[3] = {0.5, 0.5, 0.4 * s.t};
  s.pass(p);
  EXPECT_EQ(s.rest[0], 0.0);
  EXPECT_NEAR(s.F(2), kTouchDown * 0.6 * s.t, 1e-9 * kTouchDown * s.t);
}

}  // namespace
}  // namespace ejecta
