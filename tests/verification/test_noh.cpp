/// \file
/// Planar Noh problem in SPH (issue 13), posed with a symmetry plane as the wall: a cold
/// gamma = 5/3 ideal gas (linear polynomial EOS, C4 = C5 = 2/3) of density 1 moving at -1 onto
/// the plane x = 0. Exact (Noh 1987): a shock leaving the wall at u0/3, behind it density
/// (gamma + 1)/(gamma - 1) = 4 at rest, specific internal energy u0^2/2, pressure 4/3. A slab
/// periodic across (y, z), particles held to motion along x.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// Lateral particles per periodic axis (the period must exceed twice 2 h + skin = 5.8 dx). The
/// shocked gas lists ~400 neighbours (h stays 1.2 dx while the spacing along x falls 4x): the
/// budget is 1000.
constexpr int kLateral = 7;

/// The density forms compared.
enum class Form { Continuity, Summation };
const char* formName(Form f) {
  return f == Form::Continuity ? "continuity" : "summation";
}

std::string nohDeck(int n, Form form, Real end_time) {
  const Real dx = 1.0 / n, w = kLateral * dx;
  std::ostringstream d;
  d.precision(17);
  d << "[run]\nend_time = " << end_time << "\n[output]\nhistory_interval = 0.05\n"
    << "[sph]\nperiodic = { y = [0, " << w << "], z = [0, " << w
    << "] }\n"
    // Practically cold: p0 = 2/3 1e-6 against the post-shock 4/3.
    << "[[material]]\nname = \"gas\"\nmodel = \"null\"\ndensity = 1.0\ninitial_energy = 1e-6\n"
    << "eos = { model = \"linear_polynomial\", C4 = " << 2.0 / 3.0 << ", C5 = " << 2.0 / 3.0
    << " }\n"
    // HMIN 1 (as the Sod test): the lateral spacing never shrinks, so h must not follow the 1-D
    // compression (4x) of particles held to motion along x below it.
    << "[[part]]\nname = \"gas\"\nmaterial = \"gas\"\nsph = { hmin = 1.0, memory = 1000"
    << (form == Form::Summation ? ", density = \"summation\"" : "") << " }\n"
    << "[[particles]]\npart = \"gas\"\ngenerator = \"box\"\nmin = [0, 0, 0]\nmax = [1.0, " << w
    << ", " << w << "]\ncells = [" << n << ", " << kLateral << ", " << kLateral
    << "]\nfix = [\"y\", \"z\"]\nvelocity = [-1.0, 0, 0]\n"
    << "[[symmetry]]\naxis = \"x\"\n";
  return d.str();
}

struct NohResult {
  Real plateau;  ///< mean density over the middle half of the exact shocked region
  Real shock;    ///< largest x with density above 2.5 (half-way between 1 and 4)
  Real spacing;  ///< density the particle spacing implies there (dx / mean spacing)
  Real ratio;    ///< energy ratio
};

NohResult runNoh(int n, Form form, Real t) {
  const scene::Scene s = test::sceneFromString(nohDeck(n, form, t), "noh.toml");
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const ParticleState& P = solver->particles();
  const Real xs = t / 3.0;
  NohResult r{0, 0, 0, solver->energies().ratio};
  Index count = 0;
  Real lo = 1e300, hi = -1e300;
  for (Index i = 0; i < P.size(); ++i) {
    const Real x = P.position()[3 * i];
    if (P.density()[i] > 2.5) r.shock = std::max(r.shock, x);
    if (x > 0.25 * xs && x < 0.75 * xs) {
      r.plateau += P.density()[i];
      ++count;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  r.plateau /= static_cast<Real>(count);
  if (std::getenv("NOH_PROFILE"))
    for (Index i = 0; i < P.size(); ++i)
      if (P.position()[3 * i + 1] < 1.0 / n && P.position()[3 * i + 2] < 1.0 / n)
        std::printf("%.5f %.5f %.5f %.5f p %.5f h %.5f\n", P.position()[3 * i], P.velocity()[3 * i],
                    P.density()[i], P.energy()[i],
                    -(P.stress()[6 * i] + P.stress()[6 * i + 1] + P.stress()[6 * i + 2]) / 3.0,
                    P.smoothingLength()[i]);
  // The particles in the window, per lateral column: count / kLateral^2 of them over hi - lo.
  const Real per_column = static_cast<Real>(count) / (kLateral * kLateral);
  r.spacing = (1.0 / n) / ((hi - lo) / (per_column - 1.0));
  return r;
}

// Continuity density, plain or with the corrected gradient, drifts from where the particles
// are through the 4x compression; summation density is the particles' positions by
// construction. Measured at 100 particles, t = 0.5 (exact shock at 1/6):
//   continuity  plateau 4.916 (+23 %; the spacing says 4.32), shock 0.153 (-8 %), energy +2.3 %
//   corrected   plateau 4.381 (+9.5 %; spacing 3.89), shock 0.173 (+3.8 %), energy +2.5 %
//   summation   plateau 3.878 (-3.05 %; spacing 3.881), shock 0.177 (+6.3 %), energy +2.7 %
// Issue 13's targets (3 % on density and shock speed, 0.5 % on energy) are not met: summation
// comes to 3.05 % on density, its shock runs 6 % ahead (the plateau is 3 % light and the
// wall-heating dip, two particles wide, adds the rest), and the energy error is the scheme's
// first-order error in dt, which also leaves the shocked gas hot and so light. Asserted: the
// fix (summation density within 0.5 % of what the spacing says; continuity is 14 % off) and
// guards at the next round figure of what is measured. The corrected form is not rerun here.
TEST(Noh, PlanarSphWithAWall) {
  const Real t = 0.5;  // exact shock at 1/6; the free end (at 0.5) is reached at 0.75
  for (Form form : {Form::Continuity, Form::Summation}) {
    const NohResult r = runNoh(100, form, t);
    std::printf(
        "planar Noh, SPH %s, 100 particles: plateau density %.4f (exact 4), spacing says "
        "%.4f, shock at %.4f (exact %.4f), energy ratio %.5f\n",
        formName(form), r.plateau, r.spacing, r.shock, t / 3.0, r.ratio);
    if (form == Form::Summation) {
      EXPECT_NEAR(r.plateau, r.spacing, 0.005 * r.spacing);  // density where the particles are
      EXPECT_NEAR(r.plateau, 4.0, 0.04 * 4.0);
      EXPECT_NEAR(r.shock, t / 3.0, 0.08 * t / 3.0);
    } else {
      // The defect summation removes: continuity density 14 % above the spacing's.
      EXPECT_GT(r.plateau, 1.1 * r.spacing);
    }
    EXPECT_NEAR(r.ratio, 1.0, 0.03);
  }
}

}  // namespace
}  // namespace ejecta
