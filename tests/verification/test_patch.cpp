/// \file
/// Patch tests on an irregular mesh: a linear velocity field gives the exact uniform rate of
/// deformation in every element, and a uniform stress gives zero net force on every interior
/// node (the discrete divergence of a constant stress vanishes).
#include <gtest/gtest.h>

#include <random>

#include "kernels/fem/hex8_geometry.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr int kCells = 5;
constexpr Real kSize = 0.1;

/// The box mesh with every interior node moved by up to 30% of the cell size.
scene::Scene irregularScene() {
  scene::Scene s = test::sceneFromString(
      test::elasticBoxDeck(kCells, "100 mm", "1 us", "{ form = \"stiffness\", coefficient = 0.1 }",
                           "[output]\nelement_strain = true\n"));
  std::mt19937 rng(2024);
  const Real h = kSize / kCells;
  std::uniform_real_distribution<Real> u(-0.3 * h, 0.3 * h);
  for (Index n = 0; n < s.mesh.nodeCount(); ++n) {
    bool interior = true;
    for (int a = 0; a < 3; ++a) {
      const Real x = s.mesh.x[3 * n + a];
      interior &= x > 1e-9 && x < kSize - 1e-9;
    }
    if (interior)
      for (int a = 0; a < 3; ++a) s.mesh.x[3 * n + a] += u(rng);
  }
  return s;
}

bool isInterior(const Real* x) {
  for (int a = 0; a < 3; ++a)
    if (x[a] < 1e-9 || x[a] > kSize - 1e-9) return false;
  return true;
}

const Real kA[3][3] = {{0.3, -1.2, 0.7}, {2.0, 0.1, -0.4}, {0.5, 0.9, -0.6}};  // 1/s

TEST(PatchTest, LinearVelocityGivesExactUniformGradientInEveryElement) {
  const scene::Scene s = irregularScene();
  for (Index e = 0; e < s.mesh.elementCount(); ++e) {
    fem::Hex8Coords X;
    Real V[3][8];
    for (int I = 0; I < 8; ++I) {
      const Real* x = &s.mesh.x[3 * s.mesh.conn[8 * e + I]];
      for (int i = 0; i < 3; ++i) {
        X.x[i][I] = x[i];
        V[i][I] = 1.5 * i - 0.7 + kA[i][0] * x[0] + kA[i][1] * x[1] + kA[i][2] * x[2];
      }
    }
    fem::Hex8Geometry g;
    fem::computeHex8Geometry(X, g);
    Real L[3][3];
    fem::velocityGradient(V, g, L);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ASSERT_NEAR(L[i][j], kA[i][j], 1e-12) << "element " << e;
  }
}

TEST(PatchTest, SolverStrainIncrementIsUniformForLinearVelocity) {
  const scene::Scene s = irregularScene();
  auto solver = test::makeFemHarness(s);
  auto& x = solver->nodes().position();
  auto& v = solver->nodes().velocity();
  for (Index n = 0; n < solver->nodes().size(); ++n)
    for (int i = 0; i < 3; ++i)
      v[3 * n + i] = kA[i][0] * x[3 * n] + kA[i][1] * x[3 * n + 1] + kA[i][2] * x[3 * n + 2];
  const Real dt = 1e-9;
  for (Index n = 0; n < 3 * solver->nodes().size(); ++n) x[n] += dt * v[n];
  solver->updateElements(dt);
  // The mid-step gradient of a linear field is A (I - dt/2 A)^-1 = A + O(dt): 1e-8 relative.
  const Real D[6] = {kA[0][0],
                     kA[1][1],
                     kA[2][2],
                     0.5 * (kA[0][1] + kA[1][0]),
                     0.5 * (kA[1][2] + kA[2][1]),
                     0.5 * (kA[2][0] + kA[0][2])};
  const auto& strain = solver->hexes().strain();
  for (Index e = 0; e < solver->hexes().size(); ++e)
    for (int k = 0; k < 6; ++k) ASSERT_NEAR(strain[6 * e + k] / dt, D[k], 1e-8) << e;
  // A uniform strain increment excites no hourglass mode on the distorted mesh.
  EXPECT_NEAR(solver->energies().hourglass, 0.0, 1e-22);
}

TEST(PatchTest, UniformStressGivesZeroForceOnInteriorNodes) {
  const scene::Scene s = irregularScene();
  auto solver = test::makeFemHarness(s);
  const Real sigma[6] = {1e8, -3e7, 5e7, 2e7, -4e7, 6e7};  // Pa
  for (Index e = 0; e < solver->hexes().size(); ++e)
    for (int k = 0; k < 6; ++k) solver->hexes().stress()[6 * e + k] = sigma[k];
  solver->updateElements(0.0);       // corner forces of the current stress, no motion
  solver->integrateNodes(1.0, 0.0);  // v = f / m from rest over dt = 1, positions unchanged
  const auto& x = solver->nodes().position();
  const auto& a = solver->nodes().velocity();  // (= the acceleration, numerically)
  const auto& m = solver->nodes().mass();
  const Real h = kSize / kCells;
  const Real scale = 1e8 * h * h;  // force carried by one face of one cell
  int interior = 0;
  Real total[3] = {0, 0, 0};
  for (Index n = 0; n < solver->nodes().size(); ++n) {
    for (int i = 0; i < 3; ++i) total[i] += m[n] * a[3 * n + i];
    if (!isInterior(&x[3 * n])) continue;
    ++interior;
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(m[n] * a[3 * n + i], 0.0, 1e-12 * scale) << "node " << n << " axis " << i;
  }
  EXPECT_EQ(interior, (kCells - 1) * (kCells - 1) * (kCells - 1));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(total[i], 0.0, 1e-12 * scale);
}

}  // namespace
}  // namespace ejecta
