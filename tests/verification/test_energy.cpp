/// \file
/// Energy balance: a free elastic block, spinning and with a kicked corner (which excites
/// hourglass modes), keeps |energy ratio - 1| < 0.5 % over 20,000 cycles with either form of
/// hourglass control. The per-part sums (matsum.csv) add up to the global energies (glstat).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

const char* kExtra = R"(
[[node_set]]
name = "corner"
box = { min = [0, 0, 0], max = ["21 mm", "21 mm", "21 mm"] }
[[initial_velocity]]
part = "block"
velocity = ["1 m/s", "0 m/s", "0 m/s"]
angular_velocity = ["0 1/s", "30 1/s", "100 1/s"]
center = ["50 mm", "50 mm", "50 mm"]
[[initial_velocity]]
node_set = "corner"
velocity = ["3 m/s", "-2 m/s", "4 m/s"]
)";

void checkEnergyBalance(const std::string& hourglass) {
  std::string deck = test::elasticBoxDeck(5, "100 mm", "1 s", hourglass, kExtra);
  deck.insert(deck.find("[[material]]"), "max_cycles = 20000\n");
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const driver::Energies e0 = solver->energies();
  ASSERT_GT(e0.kinetic, 0.0);
  Real worst = 0, hg_max = 0, ie_max = 0;
  while (solver->cycle() < 20000) {
    solver->step();
    if (solver->cycle() % 500 == 0) {
      const driver::Energies e = solver->energies();
      worst = std::max(worst, std::fabs(e.ratio - 1));
      hg_max = std::max(hg_max, e.hourglass);
      ie_max = std::max(ie_max, e.internal + e.hourglass + e.viscous);
    }
  }
  ::testing::Test::RecordProperty("worst_energy_error", std::to_string(worst));
  EXPECT_LT(worst, 0.005) << "worst |ratio - 1| = " << worst;
  std::printf("worst |ratio-1| %.3e, max IE+HG+BV %.4e J, max HG %.4e J, KE0 %.4e J\n", worst,
              ie_max, hg_max, e0.kinetic);
  // The kick carries about 2 % of the initial kinetic energy into deformation.
  EXPECT_GT(ie_max, 1e-2 * e0.kinetic) << "the block must actually deform";
  EXPECT_GT(hg_max, 0.0) << "hourglass control must be exercised";
  EXPECT_LT(hg_max, 0.1 * e0.kinetic) << "hourglass energy should stay a small share";
}

TEST(Energy, VibratingBlockWithStiffnessHourglass) {
  checkEnergyBalance("{ form = \"stiffness\", coefficient = 0.05 }");
}

TEST(Energy, VibratingBlockWithViscousHourglass) {
  checkEnergyBalance("{ form = \"viscous\", coefficient = 0.1 }");
}

/// matsum's parts against glstat's totals: the hourglass and bulk-viscosity work per part are
/// the same numbers regrouped (equal to round-off of the regrouped sum); kinetic energy per part
/// uses each element's m/8 share of its nodes, which sums to the lumped nodal mass (round-off);
/// internal energy is the same element sum. Regression: the per-part work terms were 0 (the
/// reduction overwrote them).
void expectPartsSumToTotals(const std::string& deck_name, const std::string& end_time) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/" + deck_name);
  deck.applyOverride("run.end_time=\"" + end_time + "\"");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const driver::Energies e = solver->energies();
  driver::PartSums sum;
  for (const auto& ps : solver->partSums()) sum += ps;
  const Real scale = e.total;
  EXPECT_GT(e.hourglass, 1e-9 * scale) << deck_name << ": the case must exercise hourglass work";
  EXPECT_NEAR(sum.hourglass, e.hourglass, 1e-12 * scale) << deck_name;
  EXPECT_NEAR(sum.viscous, e.viscous, 1e-12 * scale) << deck_name;
  EXPECT_NEAR(sum.internal, e.internal, 1e-12 * scale) << deck_name;
  EXPECT_NEAR(sum.kinetic, e.kinetic, 1e-10 * scale) << deck_name;
}

TEST(EnergyBalance, PartSumsAddUpToTheGlobalEnergies) {
  expectPartsSumToTotals("taylor_bar.toml", "12 us");      // one part, stiffness hourglass
  expectPartsSumToTotals("blast_materials.toml", "3 us");  // soil and a detonating C-4 cube
}

}  // namespace
}  // namespace ejecta
