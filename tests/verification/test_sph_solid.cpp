/// \file
/// Solid SPH: the P wave in a laterally periodic bar (uniaxial strain) travels at
/// sqrt((lambda + 2G)/rho); an isolated impact of two blocks keeps linear momentum to round-off
/// and total energy within 1 %, with one kernel, with two (per-pair select) and with artificial
/// stress.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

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

/// The impact deck with the parts' SPH settings replaced: `left` and `right` get the given
/// inline tables (empty: the defaults).
std::string impactDeck(const std::string& left, const std::string& right) {
  std::ifstream in(test::sourceDir() + "/inputs/verification/sph_impact.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string d = text.str();
  for (const auto& [name, sph] : {std::pair{std::string("left"), left}, {"right", right}}) {
    const std::string key = "name = \"" + name + "\"\nmaterial = \"aluminium\"\n";
    const std::size_t at = d.find(key);
    EXPECT_NE(at, std::string::npos) << name;
    if (at != std::string::npos && !sph.empty())
      d.insert(at + key.size(), "sph = { " + sph + " }\n");
  }
  return d;
}

TEST(SphSolid, IsolatedImpactConservesMomentumAndEnergy) {
  // The default pair loop; parts with different kernels (a per-pair kernel select, which must
  // be symmetric for the pair forces to cancel); and artificial stress on both (its own kernel
  // ratio and heating term).
  const std::pair<const char*, std::string> cases[] = {
      {"cubic spline", impactDeck("", "")},
      {"cubic | Wendland", impactDeck("", "kernel = \"wendland_c2\"")},
      {"artificial stress, cubic | Wendland",
       impactDeck("artificial_stress = 0.3", "artificial_stress = 0.3, kernel = \"wendland_c2\"")},
  };
  for (const auto& [label, text] : cases) {
    io::Deck deck = io::Deck::fromString(text, "sph_impact.toml");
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
    std::printf("SPH impact (%s): momentum (%.3g, %.3g, %.3g) of %.3g kg m/s; energy ratio %.6f\n",
                label, p[0], p[1], p[2], p_abs, e.ratio);
    // Round-off: pair forces are antisymmetric bit for bit; only the summation order differs.
    for (int a = 0; a < 3; ++a) EXPECT_LT(std::fabs(p[a]), 1e-12 * p_abs) << label << " " << a;
    // 1 %: the bound.
    EXPECT_NEAR(e.ratio, 1.0, 0.01) << label;
    EXPECT_EQ(solver->neighbors().stats().overflow, 0) << label;
  }
}

}  // namespace
}  // namespace ejecta
