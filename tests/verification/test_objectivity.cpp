/// \file
/// Objectivity: a block driven as a rigid body through finite rotations stays stress-free, and
/// a pre-stressed block's stress rotates with it (Jaumann rate, mid-step kinematics).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kernels/math/sym_tensor.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kE = 200e9;

/// Drives every node on x(t) = R_z(omega t) (X - c) + c, with the velocity that lands each node
/// exactly on its next position, and updates the elements after each step.
void spin(test::FemHarness& solver, Real total_angle, int cycles) {
  const Real dt = 1e-7;
  const Real c[3] = {0.05, 0.05, 0.05};
  auto& x = solver.nodes().position();
  auto& v = solver.nodes().velocity();
  const Index nn = solver.nodes().size();
  std::vector<Real> X0(x.begin(), x.end());
  for (int k = 1; k <= cycles; ++k) {
    const Real th = total_angle * k / cycles;
    const Real cs = std::cos(th), sn = std::sin(th);
    for (Index n = 0; n < nn; ++n) {
      const Real rx = X0[3 * n] - c[0], ry = X0[3 * n + 1] - c[1], rz = X0[3 * n + 2] - c[2];
      const Real target[3] = {c[0] + cs * rx - sn * ry, c[1] + sn * rx + cs * ry, c[2] + rz};
      for (int i = 0; i < 3; ++i) {
        v[3 * n + i] = (target[i] - x[3 * n + i]) / dt;
        x[3 * n + i] = target[i];
      }
    }
    solver.updateElements(dt);
  }
}

TEST(Objectivity, RigidRotationStaysStressFree) {
  const scene::Scene s = test::sceneFromString(
      test::elasticBoxDeck(3, "100 mm", "1 us", "{ form = \"stiffness\", coefficient = 0.1 }"));
  auto solver = test::makeFemHarness(s);
  spin(*solver, 2 * std::numbers::pi, 10000);  // one full turn in 10,000 cycles
  Real worst = 0;
  for (Index e = 0; e < solver->hexes().size(); ++e)
    for (int k = 0; k < 6; ++k)
      worst = std::max(worst, std::fabs(solver->hexes().stress()[6 * e + k]));
  // Stress-free to 1e-6 of the elastic scale E (the bound); round-off gives ~1e-12 E.
  EXPECT_LT(worst, 1e-6 * kE) << "max |sigma| = " << worst << " Pa";
  EXPECT_LT(std::fabs(solver->energies().hourglass), 1e-12);
}

TEST(Objectivity, PrestressRotatesWithTheBody) {
  const scene::Scene s = test::sceneFromString(
      test::elasticBoxDeck(2, "100 mm", "1 us", "{ form = \"viscous\", coefficient = 0.1 }"));
  auto solver = test::makeFemHarness(s);
  const math::Sym s0{{3e8, -1e8, 0.5e8, 1.2e8, 0.4e8, -0.7e8}};
  for (Index e = 0; e < solver->hexes().size(); ++e)
    for (int k = 0; k < 6; ++k) solver->hexes().stress()[6 * e + k] = s0.c[k];
  const Real angle = 0.5 * std::numbers::pi;
  spin(*solver, angle, 10000);
  // Expected R s0 R^T for a 90 degree turn about z: (x, y) -> (y', -x').
  const Real c = std::cos(angle), sn = std::sin(angle);
  const Real R[3][3] = {{c, -sn, 0}, {sn, c, 0}, {0, 0, 1}};
  const Real S[3][3] = {
      {s0.c[0], s0.c[3], s0.c[5]}, {s0.c[3], s0.c[1], s0.c[4]}, {s0.c[5], s0.c[4], s0.c[2]}};
  Real expect[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) expect[i][j] += R[i][k] * S[k][l] * R[j][l];
  const int idx[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {2, 0}};
  for (Index e = 0; e < solver->hexes().size(); ++e) {
    math::Sym se;
    for (int k = 0; k < 6; ++k) se.c[k] = solver->hexes().stress()[6 * e + k];
    // The explicit Jaumann update rotates with error ~ N (omega dt)^2 / 2 = 1.2e-4 here;
    // 1e-3 of the stress scale bounds it.
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(se.c[k], expect[idx[k][0]][idx[k][1]], 1e-3 * 3e8) << "component " << k;
    EXPECT_NEAR(math::vonMises(se), math::vonMises(s0), 1e-3 * math::vonMises(s0));
    EXPECT_NEAR(math::trace(se), math::trace(s0), 1e-6 * 3e8);
  }
}

}  // namespace
}  // namespace ejecta
