/// \file
/// Energy balance: a free elastic block, spinning and with a kicked corner (which excites
/// hourglass modes), keeps |energy ratio - 1| < 0.5 % over 20,000 cycles with either form of
/// hourglass control.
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

}  // namespace
}  // namespace ejecta
