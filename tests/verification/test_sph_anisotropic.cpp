/// \file
/// The ellipsoidal smoothing length (h = "auto", issue 15): particles made from a block of
/// 1 x 1 x 4 mm elements (run.method = "sph") sit on a lattice four times as coarse along z as
/// across it. An isotropic h of the particles' volume (h = "current", CSLH 1.2: 2 h = 3.8 mm)
/// does not reach the next particle along z; the ellipsoid of the same volume stretched along
/// the lattice does. Checked: the velocity gradient of a rigid spin (exact: its skew tensor),
/// linear momentum to round-off over a hundred steps of a spinning, translating block (the
/// pair terms stay antisymmetric with per-particle tensors), the ellipsoids turning with the
/// block, and the energy balance. On every backend.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "kernels/math/sym_tensor.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kSpin = 1.0e4;  // rad/s about x: 0.1 rad in the 10 us of the long run

/// A 10 x 10 x 40 mm steel block of 1 x 1 x 4 mm cells as particles (nq = 1), spinning about
/// x through its centre at kSpin and moving at `drift`, h by `rule`.
std::string latticeDeck(const std::string& rule, const std::string& drift,
                        const std::string& end_time) {
  std::ostringstream d;
  d << "[run]\nend_time = \"" << end_time << "\"\nmethod = \"sph\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
    << "conversion = { nq = 1, failure_time = \"1 s\", h = \"" << rule << "\" }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\n"
    << "max = [\"10 mm\", \"10 mm\", \"40 mm\"]\ncells = [10, 10, 10]\n"
    << "[[initial_velocity]]\npart = \"block\"\nvelocity = " << drift << "\n"
    << "angular_velocity = [" << kSpin << ", 0, 0]\n"
    << "center = [\"5 mm\", \"5 mm\", \"20 mm\"]\n";
  return d.str();
}

bool interior(const Real* x) {  // beyond the support of every face
  return x[0] > 3e-3 && x[0] < 7e-3 && x[1] > 3e-3 && x[1] < 7e-3 && x[2] > 12e-3 && x[2] < 28e-3;
}

/// The largest |L - W|_F / |W|_F over the interior particles after one step, W the spin's
/// exact velocity gradient (dv_y/dz = -kSpin, dv_z/dy = kSpin); `cubic`: the block of 1 mm
/// cubes (10 mm tall) in place of the 1:1:4 one, its interior the same lattice sites.
Real spinGradientError(const std::string& rule, bool cubic = false) {
  std::string deck = latticeDeck(rule, "[0, 0, 0]", "1 us");
  if (cubic) {
    deck.replace(deck.find("\"40 mm\""), 7, "\"10 mm\"");
    deck.replace(deck.find("\"20 mm\""), 7, "\"5 mm\"");
  }
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  solver->step();
  const ParticleState& P = solver->particles();
  Real W[9] = {0, 0, 0, 0, 0, -kSpin, 0, kSpin, 0};
  Real worst = 0.0;
  Index n = 0;
  for (Index i = 0; i < P.size(); ++i) {
    Real x[3] = {P.position()[3 * i], P.position()[3 * i + 1], P.position()[3 * i + 2]};
    if (cubic) x[2] *= 4.0;
    if (!interior(x)) continue;
    Real e2 = 0.0, w2 = 0.0;
    for (int c = 0; c < 9; ++c) {
      const Real d = P.velocityGradient()[9 * i + c] - W[c];
      e2 += d * d, w2 += W[c] * W[c];
    }
    worst = std::max(worst, std::sqrt(e2 / w2));
    ++n;
  }
  EXPECT_EQ(n, 4 * 4 * 4) << rule;  // the interior particles
  return worst;
}

// The spin's gradient on the 1:1:4 lattice. The ellipsoid of the lattice is the isotropic
// kernel of the cubic lattice mapped affinely, so its error is the cubic lattice's own (the
// lattice sum's, 1.8 % at CSLH 1.2 with the cubic spline): equal to 1 % of itself (the one
// step's rotation and step size differ between the two blocks). The isotropic h of the same
// volume sees no neighbour along z and misses d/dz (measured 78 %).
TEST(AnisotropicSmoothing, SpinGradientOnAStretchedLatticeIsTheCubicLatticesOwn) {
  const Real aniso = spinGradientError("auto"), iso = spinGradientError("current");
  const Real cubic = spinGradientError("current", true);
  std::printf(
      "velocity gradient of a spin, error: 1:1:4 lattice h = auto %.4g, h = current %.4g; "
      "cubic lattice %.4g\n",
      aniso, iso, cubic);
  EXPECT_NEAR(aniso, cubic, 0.01 * cubic);
  EXPECT_GT(iso, 0.5);
}

struct Totals {
  Real p[3] = {0, 0, 0}, mass = 0;
};
Totals totals(const ParticleState& P) {
  Totals t;
  for (Index i = 0; i < P.size(); ++i) {
    t.mass += P.mass()[i];
    for (int a = 0; a < 3; ++a) t.p[a] += P.mass()[i] * P.velocity()[3 * i + a];
  }
  return t;
}

// The spinning, translating block for 10 us (0.1 rad): linear momentum to round-off (pairwise
// antisymmetric forces: 1e-12 of the momentum scale m |v|max), the ellipsoids of the interior
// turned with the block, and the energy balance (ratio within 1e-3). The ellipsoids turn at
// the spin the SPH sum reads, which the lattice sum under-reads by its 1.8 % (previous test;
// the first-order stretch update itself is exact for a turn to O(dt w)): their long axis
// within 2 % of the angle turned of the turned z axis.
TEST(AnisotropicSmoothing, SpinningBlockConservesMomentumAndTurnsItsEllipsoids) {
  const scene::Scene s =
      test::sceneFromString(latticeDeck("auto", "[\"20 m/s\", \"-10 m/s\", \"5 m/s\"]", "10 us"));
  auto solver = test::makeTestSolver(s);
  const Totals t0 = totals(solver->particles());
  const Real scale = t0.mass * (20.0 + kSpin * 0.021);  // m (|drift| + |w| r_max)
  test::runToEnd(*solver);
  const ParticleState& P = solver->particles();
  const Totals t1 = totals(P);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(t1.p[a], t0.p[a], 1e-12 * scale) << a;
  const Real theta = kSpin * solver->time();
  const Real axis[3] = {0, -std::sin(theta), std::cos(theta)};
  Index n = 0;
  for (Index i = 0; i < P.size(); ++i) {
    // (the block's centre moved with the drift; interior relative to it)
    Real r[3];
    for (int a = 0; a < 3; ++a) r[a] = P.position()[3 * i + a];
    const Real c[3] = {5e-3 + 20.0 * solver->time(), 5e-3 - 10.0 * solver->time(),
                       20e-3 + 5.0 * solver->time()};
    const Real y = r[1] - c[1], z = r[2] - c[2];
    // back through the turn: the particle's place in the initial block
    const Real x0[3] = {r[0] - c[0] + 5e-3, std::cos(theta) * y + std::sin(theta) * z + 5e-3,
                        -std::sin(theta) * y + std::cos(theta) * z + 20e-3};
    if (!interior(x0)) continue;
    const Real* S = &P.smoothingShape()[6 * i];
    // S applied to the turned axis gives it back (its eigenvalue 1, the long axis)
    const Real Sa[3] = {S[0] * axis[0] + S[3] * axis[1] + S[5] * axis[2],
                        S[3] * axis[0] + S[1] * axis[1] + S[4] * axis[2],
                        S[5] * axis[0] + S[4] * axis[1] + S[2] * axis[2]};
    Real err = 0.0;
    for (int a = 0; a < 3; ++a) err += (Sa[a] - axis[a]) * (Sa[a] - axis[a]);
    EXPECT_LT(std::sqrt(err), 0.02 * theta) << "particle " << i;
    ++n;
  }
  EXPECT_EQ(n, 4 * 4 * 4);
  EXPECT_NEAR(solver->energies().ratio, 1.0, 1e-3);
}

}  // namespace
}  // namespace ejecta
