/// \file
/// Phase 3 ("dead": no SPH sums, contact only) on the land mine deck: how much of the plate's
/// impulse a ballistic phase from a time keeps. One backend (four land mine runs).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

// Phase 3 from a time, on the land mine deck (a quarter model): the plate's impulse at 100 us
// against the run whose particles stay SPH to the end. The bound is derived, not tuned: a
// ballistic phase from t3 keeps the impulse taken before t3 and can lose at most what the SPH
// run takes after it (the soil still arriving: 24 / 8.3 / 4.5 % of the final impulse after 50 /
// 70 / 90 us). Measured: -8.0 / -7.6 / -3.1 %; the later phase 3 starts, the less it changes.
// It loses most of that late loading: the soil layer piled on the plate pushes it by its SPH
// pressure, which a ballistic phase removes. (Per particle, `dead = { above = "25 mm" }`, 5 mm
// under the plate, adds impulse instead: docs/user/landmine.md.)
TEST(Phases, LandMineImpulseWithPhaseThreeLateIsBounded) {
  std::ifstream in(test::sourceDir() + "/inputs/landmine/small_flat_plate.toml");
  std::stringstream text;
  text << in.rdbuf();
  const Real starts[3] = {50e-6, 70e-6, 90e-6};
  // impulse(extra, at): the full plate's momentum at 100 us, and at the times `at`.
  auto impulse = [&](const std::string& extra, std::vector<Real>* at) {
    io::Deck deck = io::Deck::fromString(text.str() + "\n" + extra, "small_flat_plate.toml");
    const scene::Scene s = scene::buildScene(deck);
    auto solver = test::makeTestSolver(s);
    std::size_t next = 0;
    while (!solver->done()) {
      solver->step();
      if (at && next < 3 && solver->time() >= starts[next]) {
        at->push_back(4.0 * test::partMomentum(*solver, s, "plate", 2));
        ++next;
      }
    }
    EXPECT_NEAR(solver->energies().ratio, 1.0, 0.01);
    return 4.0 * test::partMomentum(*solver, s, "plate", 2);
  };
  std::vector<Real> before;
  const Real all_sph = impulse("", &before);
  ASSERT_EQ(before.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const std::string start = std::to_string(static_cast<int>(starts[k] * 1e6 + 0.5)) + " us";
    const Real late = impulse(
        "[[phase]]\nname = \"hybrid\"\nsystems = [\"hex\", \"sph\", \"contact\"]\n"
        "[[phase]]\nname = \"dead\"\nsystems = [\"hex\", \"contact\"]\nstart = \"" +
            start + "\"\n",
        nullptr);
    const Real after = all_sph - before[k];  // what the SPH run takes after t3
    std::printf("phase 3 from %s: %.4f N s against %.4f N s (%+.2f %%; %.1f %% arrives later)\n",
                start.c_str(), late, all_sph, 100.0 * (late / all_sph - 1.0),
                100.0 * after / all_sph);
    EXPECT_LT(std::fabs(late - all_sph), after) << start;
  }
}

}  // namespace
}  // namespace ejecta
