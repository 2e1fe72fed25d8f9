/// \file
/// The phase driver: without [[phase]] a run is one phase with every system the scene has; a
/// system no phase lists is never set up (no neighbour grid, no contact search); a phase that
/// stops a system leaves no force of it behind (particles fly ballistically once SPH stops).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// A landed deck with extra tables appended.
scene::Scene deckWith(const std::string& name, const std::string& extra) {
  const std::string path = test::sourceDir() + "/inputs/verification/" + name;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf() << '\n' << extra;
  io::Deck deck = io::Deck::fromString(text.str(), name);
  return scene::buildScene(deck);
}

TEST(Phases, WithoutPhaseTablesOnePhaseRunsEverySystem) {
  const scene::Scene s = deckWith("contact_plate.toml", "");
  auto solver = test::makeTestSolver(s);
  ASSERT_EQ(solver->phases().phases.size(), 1u);
  EXPECT_EQ(solver->phases().phases[0].systems,
            unsigned(scene::kSystemHex | scene::kSystemSph | scene::kSystemContact));
}

TEST(Phases, SystemsNoPhaseListsAreNeverSetUp) {
  // Only the hexahedra run: no SPH sums (no neighbour grid is ever built) and no contact (never
  // set up), so the particles keep their initial velocity exactly and pass through the plate.
  const scene::Scene s =
      deckWith("contact_plate.toml", "[[phase]]\nname = \"fem\"\nsystems = [\"hex\"]\n");
  auto solver = test::makeTestSolver(s);
  for (int k = 0; k < 200; ++k) solver->step();
  EXPECT_EQ(solver->neighbors().stats().builds, 0);
  EXPECT_EQ(solver->neighbors().stats().pairs, 0);
  EXPECT_EQ(solver->contact().reports().size(), 0u) << "contact was never set up";
  const ParticleState& P = solver->particles();
  for (Index i = 0; i < P.size(); ++i) ASSERT_EQ(P.velocity()[3 * i + 2], -300.0) << i;
}

TEST(Phases, ParticlesFlyBallisticallyOnceSphStops) {
  const scene::Scene s =
      deckWith("sph_impact.toml",
               "[[phase]]\nname = \"impact\"\nsystems = [\"sph\"]\n"
               "[[phase]]\nname = \"ballistic\"\nstart = \"8 us\"\nsystems = []\n");
  auto solver = test::makeTestSolver(s);
  while (solver->time() < 8e-6 * (1 - 1e-12)) solver->step();
  EXPECT_EQ(solver->phase(), 1u);
  ASSERT_GT(solver->neighbors().stats().builds, 0);
  const ParticleState& P = solver->particles();
  const std::vector<Real> v0(P.velocity().begin(), P.velocity().end());
  const std::vector<Real> x0(P.position().begin(), P.position().end());
  const Real t0 = solver->time();
  const auto e0 = solver->energies();
  const auto builds = solver->neighbors().stats().builds;
  test::runToEnd(*solver);
  const Real span = solver->time() - t0;
  ASSERT_GT(span, 1e-6);
  // No force acts: velocities are unchanged bit for bit, positions moved by v t (round-off of
  // the summed steps), kinetic and internal energy unchanged, no list was rebuilt.
  for (Index k = 0; k < 3 * P.size(); ++k) {
    ASSERT_EQ(P.velocity()[k], v0[k]) << k;
    ASSERT_NEAR(P.position()[k], x0[k] + span * v0[k], 1e-12) << k;
  }
  const auto e1 = solver->energies();
  EXPECT_EQ(e1.kinetic, e0.kinetic);
  EXPECT_EQ(e1.internal, e0.internal);
  EXPECT_EQ(solver->neighbors().stats().builds, builds);
}

}  // namespace
}  // namespace ejecta
