/// \file
/// Steady shocks driven by a piston into a laterally confined column (uniaxial strain): water on
/// its Us-up Hugoniot, and Sjoebo sand against the shock states of Laine & Sandvik (2001).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tests/support/decks.hpp"
#include "tests/support/front.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct PistonResult {
  Real shock_speed;  ///< from the arrival of v = up/2 at two stations (m/s, material frame)
  Real stress;       ///< -sigma_zz behind the shock at the end (Pa)
};

/// Piston at `up` into a column of n cubic cells of `length`; stations at z0 < z1 (initial
/// coordinates: the shock speed is relative to the material at rest ahead of it); the stress is
/// read in the element just past z0 at t_end.
PistonResult runPiston(const std::string& material, Real up, Real length, int n, Real z0, Real z1,
                       Real t_end) {
  std::ostringstream bc, w, L, t;
  bc << "[[boundary]]\nnode_set = \"base\"\nvelocity = { z = " << up << " }\n";
  w.precision(17);
  L.precision(17);
  t.precision(17);
  w << length / n << " m";
  L << length << " m";
  t << t_end << " s";
  const scene::Scene s =
      test::sceneFromString(test::columnDeck(material, w.str(), L.str(), n, t.str(), bc.str()));
  auto solver = test::makeTestSolver(s);
  Index node[2] = {-1, -1};
  const Real z[2] = {z0, z1};
  for (int k = 0; k < 2; ++k)
    for (Index i = 0; i < s.mesh.nodeCount(); ++i)
      if (std::fabs(s.mesh.x[3 * i + 2] - z[k]) < 1e-9 && s.mesh.x[3 * i] == 0.0 &&
          s.mesh.x[3 * i + 1] == 0.0)
        node[k] = i;
  EXPECT_GE(node[0], 0);
  EXPECT_GE(node[1], 0);
  Index elem = -1;
  for (Index e = 0; e < s.mesh.elementCount(); ++e) {
    Real zc = 0;
    for (int I = 0; I < 8; ++I) zc += 0.125 * s.mesh.x[3 * s.mesh.conn[8 * e + I] + 2];
    if (zc > z0 && zc < z0 + length / n) elem = e;
  }
  EXPECT_GE(elem, 0);
  test::Crossing arrive[2];
  for (auto& a : arrive) a.threshold = 0.5 * up;
  while (!solver->done()) {
    solver->step();
    for (int k = 0; k < 2; ++k)
      arrive[k].observe(solver->nodes().velocity()[3 * node[k] + 2], solver->time());
  }
  EXPECT_TRUE(arrive[0].crossed() && arrive[1].crossed());
  return {(z1 - z0) / (arrive[1].time - arrive[0].time), -solver->hexes().stress()[6 * elem + 2]};
}

// Water, LS-DYNA Grueneisen card (VALIDATION.md section 4) [seen]: Us = C + S1 up.
TEST(ShockColumns, WaterShockSpeedIsOnTheUsUpLine) {
  const std::string water =
      "model = \"null\"\ndensity = \"1000 kg/m^3\"\n"
      "eos = { model = \"gruneisen\", sound_speed = \"1500 m/s\", S1 = 1.75, gamma0 = 0.28 }";
  for (Real up : {100.0, 500.0, 1000.0}) {
    const Real us = 1500.0 + 1.75 * up;
    const PistonResult r = runPiston(water, up, 0.2, 200, 0.06, 0.14, 0.16 / us);
    const Real p_rh = 1000.0 * us * up;  // Rankine-Hugoniot momentum jump
    std::printf("water up %7.2f m/s: Us %8.2f (theory %8.2f), p %.4g Pa (theory %.4g)\n", up,
                r.shock_speed, us, r.stress, p_rh);
    // 2 %: the bound; the front is smeared over ~3 cells by the bulk viscosity, and the
    // speed comes from arrival times 80 cells apart.
    EXPECT_NEAR(r.shock_speed / us, 1.0, 0.02) << "up " << up << ": Us " << r.shock_speed;
    EXPECT_NEAR(r.stress / p_rh, 1.0, 0.02) << "up " << up << ": p " << r.stress;
  }
}

// Sjoebo sand (VALIDATION.md section 2) [seen]: the three-spring builder's dry limit at the
// reference's own density and grain density is the Laine & Sandvik compaction curve. The shock
// states are jump conditions on the pressure, so the soil is run without strength (the deviator
// would add 2/3 sigma_y to sigma_zz).
TEST(ShockColumns, SjoboSandShockStatesMatchLaineSandvik) {
  const std::string sand =
      "model = \"three_spring_soil\"\ndry_density = \"1674 kg/m^3\"\n"
      "grain_density = \"2641 kg/m^3\"\nmoisture = 0\nstrength_plateau_dry = 0\n"
      "strength_plateau_saturated = 0";
  struct State {
    Real up, us, p;
  };
  for (const State& st :
       {State{10.15, 269.5, 4.58e6}, State{88.01, 401.6, 59.2e6}, State{380.94, 1020.0, 650.7e6}}) {
    const PistonResult r = runPiston(sand, st.up, 0.1, 200, 0.03, 0.07, 0.085 / st.us);
    std::printf("sand up %7.2f m/s: Us %8.2f (ref %8.2f), p %.4g Pa (ref %.4g)\n", st.up,
                r.shock_speed, st.us, r.stress, st.p);
    // 3 %: the bound on both.
    EXPECT_NEAR(r.shock_speed / st.us, 1.0, 0.03) << "up " << st.up << ": Us " << r.shock_speed;
    EXPECT_NEAR(r.stress / st.p, 1.0, 0.03) << "up " << st.up << ": p " << r.stress;
  }
}

}  // namespace
}  // namespace ejecta
