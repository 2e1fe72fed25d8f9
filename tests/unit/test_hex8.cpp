/// \file
/// Hexahedron kernels against independent references: shape functions, the exact volume by
/// 2x2x2 Gauss quadrature of det J (Eigen), dV/dx by finite differences of that volume, and the
/// hourglass shape vectors' orthogonality to linear fields.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <random>

#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/fem/hex8_hourglass.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::fem {
namespace {

/// A unit cube with every node moved randomly by up to `amp` (still a valid element).
Hex8Coords distortedHex(unsigned seed, Real amp) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-amp, amp);
  Hex8Coords X;
  for (int I = 0; I < 8; ++I)
    for (int i = 0; i < 3; ++i) X.x[i][I] = 0.5 * (1 + hex8NodeNatural(I, i)) + u(rng);
  return X;
}

/// Independent volume: integral of det(dx/dxi) by 2x2x2 Gauss (exact: det J is at most
/// quadratic in each natural coordinate for a trilinear map).
Real gaussVolume(const Hex8Coords& X) {
  const Real g = 1.0 / std::sqrt(3.0);
  Real vol = 0;
  for (int a = 0; a < 8; ++a) {
    const Real p[3] = {hex8NodeNatural(a, 0) * g, hex8NodeNatural(a, 1) * g,
                       hex8NodeNatural(a, 2) * g};
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    for (int I = 0; I < 8; ++I) {
      Real dN[3];
      for (int d = 0; d < 3; ++d) {
        dN[d] = 0.125 * hex8NodeNatural(I, d);
        for (int o = 0; o < 3; ++o)
          if (o != d) dN[d] *= 1 + p[o] * hex8NodeNatural(I, o);
      }
      for (int i = 0; i < 3; ++i)
        for (int d = 0; d < 3; ++d) J(i, d) += X.x[i][I] * dN[d];
    }
    vol += J.determinant();
  }
  return vol;
}

TEST(Hex8, ShapeFunctionsPartitionUnityAndInterpolateNodes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-1, 1);
  for (int k = 0; k < 100; ++k) {
    Real N[8];
    hex8ShapeFunctions(u(rng), u(rng), u(rng), N);
    Real sum = 0;
    for (Real n : N) sum += n;
    EXPECT_NEAR(sum, 1.0, 1e-15);
  }
  for (int J = 0; J < 8; ++J) {
    Real N[8];
    hex8ShapeFunctions(hex8NodeNatural(J, 0), hex8NodeNatural(J, 1), hex8NodeNatural(J, 2), N);
    for (int I = 0; I < 8; ++I) EXPECT_EQ(N[I], I == J ? 1.0 : 0.0);
  }
}

TEST(Hex8, VolumeOfDistortedElementsMatchesGaussQuadrature) {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const Hex8Coords X = distortedHex(seed, 0.25);
    Hex8Geometry g;
    computeHex8Geometry(X, g);
    // Both are exact for the trilinear volume: agreement to round-off (1e-13 relative).
    EXPECT_NEAR(g.volume, gaussVolume(X), 1e-13 * std::fabs(g.volume)) << "seed " << seed;
  }
}

TEST(Hex8, GradientOperatorIsTheVolumeDerivativeAndSumsToZero) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Hex8Coords X = distortedHex(seed, 0.3);
    Hex8Geometry g;
    computeHex8Geometry(X, g);
    for (int i = 0; i < 3; ++i) {
      Real sum = 0;
      for (int I = 0; I < 8; ++I) sum += g.B[i][I];
      EXPECT_NEAR(sum, 0.0, 1e-14);  // gradient of a constant field vanishes
      for (int I = 0; I < 8; ++I) {
        // Central difference of the independent volume; V is cubic in x, so the error is
        // h^2/6 * V''' ~ 1e-13 with h = 1e-5.
        const Real h = 1e-5;
        Hex8Coords Xp = X, Xm = X;
        Xp.x[i][I] += h;
        Xm.x[i][I] -= h;
        const Real fd = (gaussVolume(Xp) - gaussVolume(Xm)) / (2 * h);
        EXPECT_NEAR(g.B[i][I], fd, 1e-9) << "seed " << seed << " i " << i << " I " << I;
      }
    }
    // Linear completeness: sum_I x_jI B_iI = V delta_ij.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        Real s = 0;
        for (int I = 0; I < 8; ++I) s += X.x[j][I] * g.B[i][I];
        EXPECT_NEAR(s, i == j ? g.volume : 0.0, 1e-14);
      }
  }
}

TEST(Hex8, UnitCubeFaceAreasAndCharacteristicLength) {
  const Hex8Coords X = distortedHex(1, 0.0);
  Hex8Geometry g;
  computeHex8Geometry(X, g);
  EXPECT_NEAR(g.volume, 1.0, 1e-15);
  EXPECT_NEAR(g.max_face_area, 1.0, 1e-15);
}

TEST(Hex8, HourglassShapeVectorsAreOrthogonalToLinearFields) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Hex8Coords X = distortedHex(seed, 0.25);
    Hex8Geometry geo;
    computeHex8Geometry(X, geo);
    Real g[4][8];
    hourglassShapeVectors(X, geo, g);
    for (int a = 0; a < 4; ++a) {
      Real s1 = 0;
      for (int I = 0; I < 8; ++I) s1 += g[a][I];
      EXPECT_NEAR(s1, 0.0, 1e-13);
      for (int j = 0; j < 3; ++j) {
        Real s = 0;
        for (int I = 0; I < 8; ++I) s += g[a][I] * X.x[j][I];
        EXPECT_NEAR(s, 0.0, 1e-13) << "mode " << a << " axis " << j;
      }
    }
    // Any linear velocity field v = v0 + A x excites no hourglass mode.
    Real v[3][8], q[3][4];
    for (int I = 0; I < 8; ++I)
      for (int i = 0; i < 3; ++i)
        v[i][I] = 0.3 * i + 1.7 * X.x[0][I] - 0.4 * X.x[1][I] * (i + 1) + 2.2 * X.x[2][I];
    hourglassModeRates(v, g, q);
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 4; ++a) EXPECT_NEAR(q[i][a], 0.0, 1e-12);
    // ...while a pure hourglass pattern does.
    for (int I = 0; I < 8; ++I) v[0][I] = hourglassBase(2, I);
    hourglassModeRates(v, g, q);
    EXPECT_GT(std::fabs(q[0][2]), 1.0);
  }
}

}  // namespace
}  // namespace ejecta::fem

// The element update applies the FB hourglass force through the split g = Gamma - h B; on a
// distorted element with an arbitrary velocity field it must equal the explicit -kv q g form.
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/j2_plastic.hpp"
#include "kernels/materials/null_eos.hpp"

namespace ejecta::fem {
namespace {

struct OneElement {
  Index conn[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  Real x[24], v[24], mass[1] = {8.0};
  std::uint8_t status[1] = {kAlive};
  Real stress[6] = {}, strain[6] = {}, eps_p[1] = {}, energy[1] = {}, rho[1] = {}, vol[1] = {};
  Real hg[12] = {}, q[1] = {}, corner[24] = {}, node_force[24] = {};
  Index slot[1] = {0};  // every corner stored, none summed into a node
  std::uint8_t gathered[8] = {1, 1, 1, 1, 1, 1, 1, 1};

  HexUpdateViews views() {
    HexUpdateViews s;
    s.connectivity = {conn, 8};
    s.x = {x, 24};
    s.v = {v, 24};
    s.mass = {mass, 1};
    s.status = {status, 1};
    s.stress = {stress, 6};
    s.strain = {strain, 6};
    s.plastic_strain = {eps_p, 1};
    s.energy = {energy, 1};
    s.density = {rho, 1};
    s.volume = {vol, 1};
    s.hourglass = {hg, 12};
    s.bulk_viscosity = {q, 1};
    s.history = {nullptr, 0};
    s.corners = {{node_force, 24}, {gathered, 8}, {slot, 1}, {corner, 24}};
    return s;
  }
};

TEST(Hex8, FastHourglassForcesEqualTheExplicitShapeVectorForm) {
  const Hex8Coords X = distortedHex(11, 0.2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> u(-1, 1);
  Real vel[3][8];
  for (int I = 0; I < 8; ++I)
    for (int i = 0; i < 3; ++i) vel[i][I] = u(rng);
  const materials::ElasticModel model{1e9, 5e8};
  Real forces[2][24];
  for (int run = 0; run < 2; ++run) {
    OneElement el;
    for (int I = 0; I < 8; ++I)
      for (int i = 0; i < 3; ++i) {
        el.x[3 * I + i] = X.x[i][I];
        el.v[3 * I + i] = vel[i][I];
      }
    el.vol[0] = gaussVolume(X);
    HexStepParams p{};
    p.dt = 1e-12;  // tiny: geometry and stress barely move, rate forces are active
    p.hourglass_form = run == 0 ? HourglassForm::None : HourglassForm::Viscous;
    p.hourglass_coef = 0.1;
    HexUpdate<materials::ElasticModel> f{el.views(), p, model};
    HexPassSums sums{{1e300, -1}, 0.0, 0.0, 0};
    f(0, sums);
    std::copy(el.corner, el.corner + 24, forces[run]);
  }
  Hex8Geometry geo;
  computeHex8Geometry(X, geo);
  Real g[4][8], q[3][4], Q[3][4], ref[3][8] = {};
  hourglassShapeVectors(X, geo, g);
  hourglassModeRates(vel, g, q);
  const Real rho = 8.0 / geo.volume, c = std::sqrt((1e9 + 4 * 5e8 / 3) / rho);
  const Real l = geo.volume / geo.max_face_area, kv = 0.25 * 0.1 * rho * c * l * l;
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 4; ++a) Q[i][a] = kv * q[i][a];
  addHourglassForces(Q, g, ref);
  for (int I = 0; I < 8; ++I)
    for (int i = 0; i < 3; ++i) {
      const Real fast = forces[1][3 * I + i] - forces[0][3 * I + i];
      // 1e-9 relative: the two runs differ by round-off in stress and geometry over dt.
      EXPECT_NEAR(fast, ref[i][I], 1e-9 * std::fabs(kv)) << "node " << I << " axis " << i;
    }
}

}  // namespace
}  // namespace ejecta::fem

// The update in vector lanes across 8 elements must give bitwise the element state, corner
// forces and pass sums of one element at a time: for each hourglass form, for a plastic and an
// equation-of-state material, with a dead lane and an inverted one (eroding, or stopping).
namespace ejecta::fem {
namespace {

constexpr int kLaneElems = 8;

struct LaneCase {
  Index conn[8 * kLaneElems];
  Real x[24 * kLaneElems], v[24 * kLaneElems], mass[kLaneElems];
  std::uint8_t status[kLaneElems];
  Real stress[6 * kLaneElems] = {}, eps_p[kLaneElems] = {}, energy[kLaneElems] = {};
  Real rho[kLaneElems] = {}, vol[kLaneElems] = {}, hg[12 * kLaneElems] = {};
  Real q[kLaneElems] = {}, c[kLaneElems] = {}, dt[kLaneElems] = {};
  Real corner[24 * kLaneElems] = {}, node_force[24 * kLaneElems] = {};
  Index slot[kLaneElems];
  std::uint8_t gathered[8 * kLaneElems];

  /// sink 0: every corner stored; 1: the even elements' corners stored, the odd ones' summed
  /// into their nodes, and the even elements' odd corners too (their nodes not gathered).
  explicit LaneCase(int sink = 0) {
    for (int e = 0; e < kLaneElems; ++e) {
      slot[e] = sink == 0 || e % 2 == 0 ? e : -1;
      for (int I = 0; I < 8; ++I) gathered[8 * e + I] = sink == 0 || (e % 2 == 0 && I % 2 == 0);
    }
    std::mt19937 r2(3);
    std::uniform_real_distribution<Real> u2(-1, 1);
    for (int e = 0; e < kLaneElems; ++e) {
      Hex8Coords X = distortedHex(100 + e, 0.2);
      if (e == 6)  // inverted: mirrored through z = 0
        for (int I = 0; I < 8; ++I) X.x[2][I] = -X.x[2][I];
      for (int I = 0; I < 8; ++I) {
        conn[8 * e + I] = 8 * e + I;
        for (int i = 0; i < 3; ++i) {
          x[24 * e + 3 * I + i] = X.x[i][I];
          v[24 * e + 3 * I + i] = 30.0 * u2(r2);
        }
      }
      mass[e] = 8.0;
      vol[e] = std::fabs(gaussVolume(X));
      energy[e] = 1e4 * (1.5 + u2(r2));
      status[e] = e == 5 ? kEroded : kAlive;
      for (int k = 0; k < 6; ++k) stress[6 * e + k] = 1e6 * u2(r2);
      for (int k = 0; k < 12; ++k) hg[12 * e + k] = 10.0 * u2(r2);
      q[e] = 1e5 * (1.0 + u2(r2));
    }
  }
  HexUpdateViews views() {
    HexUpdateViews s;
    s.connectivity = {conn, 8 * kLaneElems};
    s.x = {x, 24 * kLaneElems};
    s.v = {v, 24 * kLaneElems};
    s.mass = {mass, kLaneElems};
    s.status = {status, kLaneElems};
    s.stress = {stress, 6 * kLaneElems};
    s.strain = {nullptr, 0};
    s.plastic_strain = {eps_p, kLaneElems};
    s.energy = {energy, kLaneElems};
    s.density = {rho, kLaneElems};
    s.volume = {vol, kLaneElems};
    s.hourglass = {hg, 12 * kLaneElems};
    s.bulk_viscosity = {q, kLaneElems};
    s.sound_speed = {c, kLaneElems};
    s.stable_step = {dt, kLaneElems};
    s.history = {nullptr, 0};
    s.corners = {{node_force, 24 * kLaneElems},
                 {gathered, 8 * kLaneElems},
                 {slot, kLaneElems},
                 {corner, 24 * kLaneElems}};
    return s;
  }
};

template <class Model>
void expectLanesMatchOneAtATime(const Model& model, HourglassForm form, int erode, int sink) {
  SCOPED_TRACE(testing::Message() << "hourglass form " << static_cast<int>(form) << ", erode "
                                  << erode << ", sink " << sink);
  LaneCase a(sink), b(sink);
  HexStepParams p{};
  p.dt = 1e-7;
  p.time = 1e-6;
  p.hourglass_form = form;
  p.hourglass_coef = 0.05;
  p.erode_on_failure = erode;
  const HexUpdate<Model> fa{a.views(), p, model}, fb{b.views(), p, model};
  HexPassSums sa{{1e300, -1}, 0.0, 0.0, 0}, sb{{1e300, -1}, 0.0, 0.0, 0};
  for (Index e = 0; e < kLaneElems; ++e) fa(e, sa);
  HexUpdateBatch<Model, kLaneElems>{fb, 0}(0, sb);
  // The case must reach the failure path it is meant to cover (the plastic return: below).
  EXPECT_EQ(a.status[6], erode ? kEroded : kAlive);
  auto same = [](const auto& x, const auto& y, const char* what) {
    static_assert(sizeof x == sizeof y);
    EXPECT_EQ(std::memcmp(x, y, sizeof x), 0) << what;
  };
  same(a.status, b.status, "status");
  same(a.stress, b.stress, "stress");
  same(a.eps_p, b.eps_p, "plastic strain");
  same(a.energy, b.energy, "energy");
  same(a.rho, b.rho, "density");
  same(a.vol, b.vol, "volume");
  same(a.hg, b.hg, "hourglass forces");
  same(a.q, b.q, "bulk viscosity");
  same(a.c, b.c, "sound speed");
  same(a.dt, b.dt, "element step");
  same(a.corner, b.corner, "stored corner forces");
  same(a.node_force, b.node_force, "forces summed into the nodes");
  if (sink == 1) {  // the odd elements' corners went to their nodes only, the even ones' both
    for (int k = 0; k < 24; ++k) {
      if (k / 3 % 2)
        EXPECT_EQ(a.node_force[24 * 2 + k], a.corner[24 * 2 + k]);
      else
        EXPECT_EQ(a.node_force[24 * 2 + k], 0.0);  // a gathered node: not summed into
      EXPECT_EQ(a.corner[24 * 3 + k], 0.0);
    }
    EXPECT_NE(a.node_force[24 * 3], 0.0);
  }
  EXPECT_EQ(sa.dt.loc, sb.dt.loc);
  EXPECT_EQ(std::memcmp(&sa.dt.val, &sb.dt.val, sizeof(Real)), 0);
  EXPECT_EQ(std::memcmp(&sa.hourglass_work, &sb.hourglass_work, sizeof(Real)), 0);
  EXPECT_EQ(std::memcmp(&sa.viscous_work, &sb.viscous_work, sizeof(Real)), 0);
  EXPECT_EQ(sa.eroded, sb.eroded);
}

TEST(Hex8, UpdateInLanesIsBitwiseTheOneElementUpdate) {
  materials::J2PlasticModel j2{};
  j2.K = 1.6e11;
  j2.G = 8e10;
  j2.curve.n = 2;
  j2.curve.extend = materials::Table::Extend::Slope;
  j2.curve.x[0] = 0.0;
  j2.curve.x[1] = 1.0;
  j2.curve.y[0] = 1e6;
  j2.curve.y[1] = 5e8;
  materials::NullModel<materials::LinearPolynomialEos> gas{};
  gas.eos.C[4] = gas.eos.C[5] = 0.4;  // ideal gas, gamma = 1.4
  gas.rho0 = 1.0;
  gas.p_min = 0.0;
  gas.c_floor = 1.0;
  for (const HourglassForm form :
       {HourglassForm::None, HourglassForm::Viscous, HourglassForm::Stiffness})
    for (const int erode : {0, 1})
      for (const int sink : {0, 1}) {
        expectLanesMatchOneAtATime(j2, form, erode, sink);
        expectLanesMatchOneAtATime(gas, form, erode, sink);
      }
  // The J2 case yields: the random stresses (about 1 MPa) lie outside the 1 MPa initial surface.
  LaneCase c;
  HexStepParams p{};
  p.dt = 1e-7;
  HexPassSums s{{1e300, -1}, 0.0, 0.0, 0};
  HexUpdateBatch<materials::J2PlasticModel, kLaneElems>{{c.views(), p, j2}, 0}(0, s);
  int yielded = 0;
  for (int e = 0; e < kLaneElems; ++e) yielded += c.eps_p[e] > 0.0;
  EXPECT_GE(yielded, 4);
}

}  // namespace
}  // namespace ejecta::fem

namespace ejecta::fem {
namespace {

/// The closed-form eigenvalues (conversion's principal-strain trigger) against Eigen's
/// SelfAdjointEigenSolver on random symmetric tensors, a diagonal one and a repeated root.
TEST(SymTensor, EigenvaluesMatchEigen) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto check = [](const math::Sym& a) {
    Eigen::Matrix3d m;
    m << a.c[0], a.c[3], a.c[5], a.c[3], a.c[1], a.c[4], a.c[5], a.c[4], a.c[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    Real l[3];
    math::eigenvalues(a, l);
    const double scale = std::max(1.0, m.norm());
    // Eigen sorts ascending; ours is largest first.
    EXPECT_NEAR(l[0], es.eigenvalues()[2], 1e-12 * scale);
    EXPECT_NEAR(l[1], es.eigenvalues()[1], 1e-12 * scale);
    EXPECT_NEAR(l[2], es.eigenvalues()[0], 1e-12 * scale);
  };
  for (int k = 0; k < 1000; ++k) {
    math::Sym a;
    for (double& c : a.c) c = u(rng);
    check(a);
  }
  check(math::Sym{{0.3, -0.2, 0.1, 0, 0, 0}});
  check(math::Sym{{2, 2, 5, 0, 0, 0}});  // repeated root
  check(math::Sym{{1, 1, 1, 0, 0, 0}});  // isotropic
  check(math::Sym{{1e-3, 0, 0, 2e-3, 0, 0}});
}

}  // namespace
}  // namespace ejecta::fem
