/// \file
/// Solid SPH: the P wave in a laterally periodic bar (uniaxial strain) travels at
/// sqrt((lambda + 2G)/rho); an isolated impact of two blocks keeps linear momentum to round-off
/// and total energy within 1 %, with one kernel, with two (per-pair select) and with artificial
/// stress.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/fields/field_registry.hpp"
#include "kernels/math/sym_tensor.hpp"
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
  // be symmetric for the pair forces to cancel); artificial stress on both (its own kernel
  // ratio and heating term); the corrected gradient.
  const std::pair<const char*, std::string> cases[] = {
      {"cubic spline", impactDeck("", "")},
      {"cubic | Wendland", impactDeck("", "kernel = \"wendland_c2\"")},
      {"artificial stress, cubic | Wendland",
       impactDeck("artificial_stress = 0.3", "artificial_stress = 0.3, kernel = \"wendland_c2\"")},
      // The corrected gradient with its energy-consistent pairing (sigma M^-1 in the force
      // pass). Regression: with the plain pairing it gained 9.1 % here (the pair work did not
      // match sigma : L M^-1); now 0.36 %, as the plain scheme's 0.39 %.
      {"gradient correction",
       impactDeck("gradient_correction = true", "gradient_correction = true")},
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

/// Velocity gradient of a 6^3 lattice (1 mm) given v = G x, one step after its birth, at the
/// centre of a free face and at an interior particle: the error against the exact mid-step gradient
/// G (I + dt/2 G)^-1, over |G|. `correct` sets the part's gradient_correction.
std::pair<Real, Real> linearFieldGradientError(bool correct) {
  std::ostringstream d;
  d << "[run]\nend_time = \"1 ms\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"lattice\"\nmaterial = \"steel\"\nsph = { gradient_correction = "
    << (correct ? "true" : "false")
    << " }\n"
    // One seed particle far away, copied into the lattice by births.
    << "[[particles]]\npart = \"lattice\"\ngenerator = \"box\"\nmin = [1, 1, 1]\n"
    << "max = [1.001, 1.001, 1.001]\nspacing = \"1 mm\"\n";
  scene::Scene s = test::sceneFromString(d.str());
  s.sph.keep_velocity_gradient = true;  // (read below; else only tr L is kept)
  auto solver = test::makeTestSolver(s);
  const Real G[3][3] = {{1000, 200, 0}, {0, -500, 300}, {100, 0, 800}};  // 1/s
  const int n = 6;
  solver->birthParticles(n * n * n, [&](ParticleState& Q, Range born) {
    for (Index k = 0; k < born.size(); ++k) {
      const Index i = born.begin + k;
      fields::copyEntity(Q, i, 0);
      const Real x[3] = {1e-3 * (k % n), 1e-3 * ((k / n) % n), 1e-3 * (k / (n * n))};
      for (int a = 0; a < 3; ++a) {
        Q.position()[3 * i + a] = x[a];
        Q.velocity()[3 * i + a] = G[a][0] * x[0] + G[a][1] * x[1] + G[a][2] * x[2];
      }
    }
  });
  solver->step();
  const Real h = 0.5 * solver->state().clock.dt_prev;
  // L = G (I + h G)^-1, by Cramer's rule on B = I + h G.
  Real B[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) B[a][b] = (a == b ? 1.0 : 0.0) + h * G[a][b];
  const Real det = B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) -
                   B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0]) +
                   B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]);
  Real Bi[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const int r0 = (b + 1) % 3, r1 = (b + 2) % 3, c0 = (a + 1) % 3, c1 = (a + 2) % 3;
      Bi[a][b] = (B[r0][c0] * B[r1][c1] - B[r0][c1] * B[r1][c0]) / det;
    }
  Real L[3][3], norm = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      L[a][b] = G[a][0] * Bi[0][b] + G[a][1] * Bi[1][b] + G[a][2] * Bi[2][b];
      norm = std::max(norm, std::fabs(G[a][b]));
    }
  const ParticleState& P = solver->particles();
  auto errorAt = [&](const Real x[3]) {
    for (Index i = 0; i < P.size(); ++i) {
      const Real* p = &P.position()[3 * i];
      if (std::fabs(p[0] - x[0]) + std::fabs(p[1] - x[1]) + std::fabs(p[2] - x[2]) > 1e-4) continue;
      Real e = 0.0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          e = std::max(e, std::fabs(P.velocityGradient()[9 * i + 3 * a + b] - L[a][b]));
      return e / norm;
    }
    return Real(-1);
  };
  const Real face[3] = {0, 2e-3, 3e-3}, interior[3] = {2e-3, 3e-3, 2e-3};
  return {errorAt(face), errorAt(interior)};
}

// The kernel-gradient correction ([[part]] sph.gradient_correction) makes the velocity
// gradient of a linear field exact at a free face, where the plain SPH sum is far off (half
// the support is missing); inside the lattice the plain sum is 2 % off (the 1.2-spacing kernel's
// own error), the corrected one exact. (At a corner, an octant of the support, M is kept
// uncorrected: see the kernel.) The correction feeds
// the continuity and stress updates; the momentum equation keeps its pair-symmetric form, so
// the scheme's energy balance is no longer exact (D-42).
TEST(SphSolid, GradientCorrectionIsExactForALinearFieldAtAFreeFace) {
  const auto [plain_corner, plain_inside] = linearFieldGradientError(false);
  const auto [corr_corner, corr_inside] = linearFieldGradientError(true);
  std::printf(
      "velocity gradient error / |G|: plain %.3e (face) %.3e (inside); corrected "
      "%.3e (face) %.3e (inside)\n",
      plain_corner, plain_inside, corr_corner, corr_inside);
  ASSERT_GE(plain_corner, 0.0);
  ASSERT_GE(corr_corner, 0.0);
  EXPECT_GT(plain_corner, 0.1);
  EXPECT_GT(plain_inside, 1e-3);
  EXPECT_LT(corr_corner, 1e-9);  // a linear field: exact but for round-off
  EXPECT_LT(corr_inside, 1e-9);
}

// Where no pass reads another particle's velocity gradient, the gradient and material passes
// run as one and keep only tr L (ParticleLayout::velocity_gradient): the same arithmetic, so
// the same bits as the two passes with L kept, on one thread and on two (the fused pass is cut
// per part). Cases: the plain impact; one part corrected, the other summing its density; and
// dead particles (the passes then run over a list of particles, not every one).
TEST(SphSolid, FusedGradientAndMaterialPassKeepsTheBits) {
  const std::pair<const char*, std::string> cases[] = {
      {"plain", impactDeck("", "")},
      {"corrected | summed", impactDeck("gradient_correction = true", "density = \"summation\"")},
      {"dead above 8 mm", impactDeck("", "") + "[sph]\ndead = { above = \"8 mm\" }\n"},
  };
  for (const auto& [label, text] : cases) {
    io::Deck deck = io::Deck::fromString(text, "sph_impact.toml");
    deck.applyOverride("run.end_time=\"6 us\"");
    scene::Scene s = scene::buildScene(deck);
    auto run = [&](bool keep, int threads) {
      s.sph.keep_velocity_gradient = keep;
      auto solver = driver::makeSolver(s, test::testBackend(), threads);
      test::runToEnd(*solver);
      const ParticleState& P = solver->particles();
      // The fused run keeps no L; the split one no divergence.
      EXPECT_EQ(P.velocityGradient().size(), keep ? 9 * P.size() : 0) << label;
      EXPECT_EQ(P.velocityDivergence().size(), keep ? 0 : P.size()) << label;
      std::vector<Real> div(static_cast<std::size_t>(P.size()));
      for (Index i = 0; i < P.size(); ++i) {
        Real& d = div[static_cast<std::size_t>(i)];
        if (!keep) {
          d = P.velocityDivergence()[i];
          continue;
        }
        d = math::trace3x3(&P.velocityGradient()[9 * i]);
      }
      Index dead = 0;
      for (Index i = 0; i < P.size(); ++i) dead += P.status()[i] == kParticleDead;
      return std::tuple{solver->stateHash(), solver->energies().ratio, div,
                        solver->neighbors().stats().builds, dead};
    };
    const auto split = run(true, 1);
    EXPECT_GT(std::get<3>(split), 1) << label;  // the lists were rebuilt on the way
    EXPECT_EQ(std::get<4>(split) > 0, label == std::string("dead above 8 mm")) << label;
    for (int threads : {1, 2}) {
      const auto fused = run(false, threads);
      EXPECT_EQ(std::get<0>(fused), std::get<0>(split)) << label << " x" << threads;
      EXPECT_EQ(std::get<1>(fused), std::get<1>(split)) << label << " x" << threads;
      EXPECT_TRUE(std::get<2>(fused) == std::get<2>(split)) << label << " x" << threads;
    }
  }
}

}  // namespace
}  // namespace ejecta
