/// \file
/// A changing population: particles born at run time (the solver's births hook, the entry
/// point of the FEM -> SPH conversion) join their part's group, get new global ids, become
/// contact slaves at the next pass, and a checkpoint written after births restarts to the
/// continued run's state bit for bit (the restart is sized from the file, not the deck).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/fields/field_registry.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

scene::Scene loadDeck(const std::string& name) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/" + name);
  return scene::buildScene(deck);
}

Index partIndex(const scene::Scene& s, const std::string& name) {
  for (std::size_t p = 0; p < s.parts.size(); ++p)
    if (s.parts[p].name == name) return static_cast<Index>(p);
  return -1;
}

/// Copies of the lowest layer of part `part`, moved along z so that their centres lie at
/// z_target. Returns how many were born.
Index birthBottomLayer(driver::Solver& solver, Index part, Real z_target) {
  const ParticleState& P = solver.particles();
  Real z_min = 1e300;
  for (Index i = 0; i < P.size(); ++i)
    if (P.part()[i] == part) z_min = std::min(z_min, P.position()[3 * i + 2]);
  std::vector<Index> src;
  for (Index i = 0; i < P.size(); ++i)
    if (P.part()[i] == part && P.position()[3 * i + 2] < z_min + 1e-9) src.push_back(i);
  solver.birthParticles(static_cast<Index>(src.size()), [&](ParticleState& Q, Range born) {
    for (Index k = 0; k < born.size(); ++k) {
      fields::copyEntity(Q, born.begin + k, src[static_cast<std::size_t>(k)]);
      Q.position()[3 * (born.begin + k) + 2] += z_target - z_min;
    }
  });
  return static_cast<Index>(src.size());
}

TEST(Births, NewParticlesJoinTheirGroupWithNewIdsAndBecomeContactSlaves) {
  const scene::Scene s = loadDeck("contact_plate.toml");
  auto solver = test::makeTestSolver(s);
  solver->step();
  const Index before = solver->particles().size();
  ASSERT_EQ(solver->contact().reports()[0].active, 0) << "the block starts 1 mm above the plate";
  // Centres 0.1 mm above the plate's top face (z = 0): within the contact thickness.
  const Index born = birthBottomLayer(*solver, partIndex(s, "sand"), 0.1e-3);
  const ParticleState& P = solver->particles();
  ASSERT_EQ(P.size(), before + born);
  EXPECT_EQ(born, 16 * 16);
  // One group per particle part, contiguous and covering every particle.
  ASSERT_EQ(P.groups().size(), 1u);
  EXPECT_EQ(P.groups()[0].range.begin, 0);
  EXPECT_EQ(P.groups()[0].range.end, P.size());
  // Global ids: unique, and the newborns' follow the scene's.
  std::set<GlobalId> ids(P.globalId().begin(), P.globalId().end());
  EXPECT_EQ(static_cast<Index>(ids.size()), P.size());
  EXPECT_EQ(*ids.rbegin(), GlobalId(P.size() - 1));
  // The next contact pass holds every newborn (and no original particle: they are 1 mm off).
  solver->step();
  EXPECT_EQ(solver->contact().reports()[0].active, born);
  EXPECT_LT(solver->contact().reports()[0].force[2], 0.0) << "the force on the plate points down";
}

void expectRestartAfterBirthsIsExact(const std::string& deck, const std::string& part,
                                     Real z_target, int n) {
  const scene::Scene s = loadDeck(deck);
  const Index p = partIndex(s, part);
  auto full = test::makeTestSolver(s);
  for (int k = 0; k < n; ++k) full->step();
  birthBottomLayer(*full, p, z_target);
  for (int k = 0; k < 2 * n; ++k) full->step();
  const fs::path file = test::scratchPath("ejecta_births_" + deck + ".h5");
  {
    auto half = test::makeTestSolver(s);
    for (int k = 0; k < n; ++k) half->step();
    birthBottomLayer(*half, p, z_target);
    for (int k = 0; k < n; ++k) half->step();
    half->writeCheckpoint(file.string());
  }
  auto cont = test::makeTestSolver(s);
  const Index deck_count = cont->particles().size();
  cont->readCheckpoint(file.string());
  EXPECT_GT(cont->particles().size(), deck_count) << "sized from the file, not the deck";
  EXPECT_EQ(cont->particles().size(), full->particles().size());
  for (int k = 0; k < n; ++k) cont->step();
  EXPECT_EQ(cont->stateHash(), full->stateHash()) << deck;
  EXPECT_EQ(cont->time(), full->time()) << deck;
  EXPECT_EQ(cont->energies().total, full->energies().total) << deck;
  fs::remove(file);
}

TEST(Births, RestartAfterBirthsContinuesBitForBitWithContact) {
  expectRestartAfterBirthsIsExact("contact_plate.toml", "sand", 0.1e-3, 40);
}

TEST(Births, RestartAfterBirthsContinuesBitForBitSphOnly) {
  // Copies of the left block's bottom layer 5 mm below it: a second, smaller block.
  expectRestartAfterBirthsIsExact("sph_impact.toml", "left", -5e-3, 30);
}

}  // namespace
}  // namespace ejecta
