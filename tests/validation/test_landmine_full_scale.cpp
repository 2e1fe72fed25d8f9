/// \file
/// The full-scale scene of the VIMF type (inputs/landmine/full_scale_saturated.toml: 10 kg of
/// C-4 in saturated sand, a 10 m hemispherical bed, a guided 4.5 t rigid plate; representative
/// dimensions, no published shot). Fast tier: its first 100 us, before the charge converts and
/// before any wave reaches the bed's non-reflecting faces. Slow tier (EJECTA_FULL_SCALE_SLOW,
/// about 2.5 min on 2 cores): the 5 ms run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

scene::Scene fullScale(const std::string& end_time) {
  io::Deck deck =
      io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/full_scale_saturated.toml");
  deck.applyOverride("run.end_time=\"" + end_time + "\"");
  return scene::buildScene(deck);
}

#ifndef EJECTA_FULL_SCALE_SLOW
// Until the P wave (about 1.8 km/s in the saturated bed) reaches the hemisphere at 10 m the
// non-reflecting faces carry no motion, so the external work is gravity's alone (the gas and
// the soil cap rise by millimetres: ~1 J of 14 MJ). Regression: the deck's non-reflecting set
// (every soil node below the surface) put dashpots on the charge's cavity, which took 3.4 MJ
// by 41 us. The energy ratio band is 0.5 %: the burn phase, all FEM, measured +0.07 %.
TEST(LandMineFullScale, First100usKeepTheChargeEnergyInTheBed) {
  const scene::Scene s = fullScale("100 us");
  auto solver = test::makeTestSolver(s);
  const Real e0 = solver->energies().total;
  test::runToEnd(*solver);
  const auto e = solver->energies();
  std::printf("100 us: total %.6e J of %.6e J, external work %.3e J, energy ratio %.6f\n", e.total,
              e0, e.external_work, e.ratio);
  EXPECT_LT(std::fabs(e.external_work), 1e-5 * e0);
  EXPECT_NEAR(e.ratio, 1.0, 5e-3);
  EXPECT_GT(e.kinetic, 0.1 * e0);  // the charge has done work on the bed
}
#else
Real modelMass(const driver::Solver& solver) {
  Real m = 0.0;
  for (const auto& p : solver.partSums()) m += p.mass;
  return m;
}

// The 5 ms run completes with the energy ratio within 1 % (measured 1.0030); the guided
// plate's momentum is the contact impulse less gravity's m g t, to the half-step offset of the
// central difference (1e-3 of the impulse: the last step's force times half a step is 1e-4);
// the mass of the model is conserved through every conversion to round-off (1e-12); no
// contact gives more energy than the health monitor allows (-1 % of the total).
TEST(LandMineFullScale, FiveMillisecondsWithTheGuidedPlate) {
  const scene::Scene s = fullScale("5 ms");
  auto solver = test::makeTestSolver(s);
  const auto mass0 = modelMass(*solver);
  test::runToEnd(*solver);
  EXPECT_NEAR(solver->time(), 5e-3, 1e-12);
  const auto e = solver->energies();
  EXPECT_NEAR(e.ratio, 1.0, 0.01);
  EXPECT_NEAR(modelMass(*solver) / mass0, 1.0, 1e-12);
  const auto& target = solver->contact().targets().at(0);
  Real impulse = 0.0;
  for (const auto& c : solver->contact().reports()) {
    std::printf("contact '%s': impulse z %.5g N s, energy %.4g J (total %.4g J)\n", c.name.c_str(),
                c.impulse[2], c.energy, e.total);
    EXPECT_GT(c.energy, -0.01 * std::fabs(e.total)) << c.name;
    if (c.name == "ejecta_on_plate") impulse = c.impulse[2];
  }
  const Real momentum = target.mass * target.V[2];
  const Real expected = impulse - target.mass * 9.81 * solver->time();
  std::printf(
      "5 ms: plate impulse %.5g N s (full model %.5g), plate momentum %.5g N s against "
      "%.5g, energy ratio %.5f\n",
      impulse, 4.0 * impulse, momentum, expected, e.ratio);
  EXPECT_GT(impulse, 0.0);
  EXPECT_NEAR(momentum, expected, 1e-3 * impulse);
}
#endif

}  // namespace
}  // namespace ejecta
