/// \file
/// Solid SPH: the P wave in a laterally periodic bar (uniaxial strain) travels at
/// sqrt((lambda + 2G)/rho); an isolated impact of two blocks keeps linear momentum to round-off
/// and total energy within 1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tests/support/front.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

TEST(SphSolid, PWaveInAPeriodicBarRunsAtTheUniaxialStrainSpeed) {
  const Real dx = 2e-3, width = 6 * dx;
  std::ostringstream d;
  d.precision(17);
  d << "[run]\nend_time = \"50 us\"\n"
    << "[sph]\nperiodic = { y = [0, " << width << "], z = [0, " << width << "] }\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"bar\"\nmaterial = \"steel\"\n";
  // A flyer slab at 1 m/s strikes the bar at x = 0.04 m: the wave carries v = 0.5 m/s.
  auto block = [&](Real x0, Real x1, Real v) {
    d << "[[particles]]\npart = \"bar\"\ngenerator = \"box\"\nmin = [" << x0 << ", 0, 0]\nmax = ["
      << x1 << ", " << width << ", " << width << "]\nspacing = " << dx
      << "\nfix = [\"y\", \"z\"]\nvelocity = [" << v << ", 0, 0]\n";
  };
  block(0.0, 0.04, 1.0);
  block(0.04, 0.4, 0.0);
  const scene::Scene s = test::sceneFromString(d.str());
  auto solver = test::makeTestSolver(s);
  const ParticleState& P = solver->particles();
  const Real x_st[2] = {0.12 + 0.5 * dx, 0.28 + 0.5 * dx};
  Index st[2] = {-1, -1};
  for (Index i = 0; i < P.size(); ++i)
    for (int k = 0; k < 2; ++k)
      if (std::fabs(P.position()[3 * i] - x_st[k]) < 1e-9 && P.position()[3 * i + 1] < dx &&
          P.position()[3 * i + 2] < dx)
        st[k] = i;
  ASSERT_GE(st[0], 0);
  ASSERT_GE(st[1], 0);
  const GlobalId id[2] = {P.globalId()[st[0]], P.globalId()[st[1]]};
  test::Crossing arrive[2];
  for (auto& a : arrive) a.threshold = 0.25;
  while (!solver->done()) {
    solver->step();
    for (int k = 0; k < 2; ++k) {
      Index i = st[k];
      if (P.globalId()[i] != id[k])  // particles were reordered: find the station again
        for (Index j = 0; j < P.size(); ++j)
          if (P.globalId()[j] == id[k]) st[k] = i = j;
      arrive[k].observe(P.velocity()[3 * i], solver->time());
    }
  }
  ASSERT_TRUE(arrive[0].crossed() && arrive[1].crossed());
  const Real speed = (x_st[1] - x_st[0]) / (arrive[1].time - arrive[0].time);
  const Real E = 200e9, nu = 0.3, rho = 7850;
  const Real c = std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho);
  std::printf("SPH P wave: %.1f m/s, theory %.1f m/s\n", speed, c);
  // 3 %: the bound.
  EXPECT_NEAR(speed / c, 1.0, 0.03);
}

TEST(SphSolid, IsolatedImpactConservesMomentumAndEnergy) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/sph_impact.toml");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  Real p[3] = {0, 0, 0}, p_abs = 0;
  for (const auto& ps : solver->partSums())
    for (int a = 0; a < 3; ++a) {
      p[a] += ps.momentum[a];
      p_abs += std::fabs(ps.momentum[a]);
    }
  const driver::Energies e = solver->energies();
  std::printf("SPH impact: momentum (%.3g, %.3g, %.3g) of %.3g kg m/s; energy ratio %.6f\n", p[0],
              p[1], p[2], p_abs, e.ratio);
  // Round-off: pair forces are antisymmetric bit for bit; only the summation order differs.
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::fabs(p[a]), 1e-12 * p_abs) << a;
  // 1 %: the bound.
  EXPECT_NEAR(e.ratio, 1.0, 0.01);
  EXPECT_EQ(solver->neighbors().stats().overflow, 0);
}

}  // namespace
}  // namespace ejecta
