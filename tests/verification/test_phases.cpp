/// \file
/// The phase driver: without [[phase]] a run is one phase with every system the scene has; a
/// system no phase lists is never set up (no neighbour grid, no contact search); a phase that
/// stops a system leaves no force of it behind (particles fly ballistically once SPH stops).
#include <gtest/gtest.h>

#include <array>
#include <map>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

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

// Phase 3 per particle ([sph] dead): particles of a block rising at 100 m/s under g = -1000 m/s^2
// die once above 8 mm (at the first list build past it), then move as point masses: their
// velocity changes by g t alone, their internal energy is frozen, and the SPH sums leave them
// (no list, no step limit). Before, they were a cohering block.
TEST(Phases, DeadParticlesAboveTheHeightFlyAsPointMasses) {
  const std::string deck =
      "[run]\nend_time = \"200 us\"\ngravity = [0, 0, \"-1000 m/s^2\"]\n"
      "[[material]]\nname = \"al\"\nmodel = \"elastic_plastic\"\ndensity = \"2700 kg/m^3\"\n"
      "youngs_modulus = \"70 GPa\"\npoisson_ratio = 0.33\nyield_stress = \"200 MPa\"\n"
      "[[part]]\nname = \"block\"\nmaterial = \"al\"\n"
      "[[particles]]\npart = \"block\"\ngenerator = \"box\"\nmin = [0, 0, 0]\n"
      "max = [\"4 mm\", \"4 mm\", \"4 mm\"]\nspacing = \"1 mm\"\n"
      "velocity = [0, 0, \"100 m/s\"]\n"
      "[sph]\ndead = { above = \"8 mm\" }\n";
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const ParticleState& P = solver->particles();
  auto deadCount = [&] {
    Index n = 0;
    for (Index i = 0; i < P.size(); ++i) n += P.status()[i] == kParticleDead;
    return n;
  };
  EXPECT_EQ(deadCount(), 0);
  while (deadCount() < P.size()) {
    ASSERT_LT(solver->time(), 150e-6) << "not all dead";
    solver->step();
    for (Index i = 0; i < P.size(); ++i) {
      if (P.status()[i] == kParticleDead) {
        EXPECT_GT(P.position()[3 * i + 2], 8e-3 - 1e-3);
      }
    }
  }
  // From here: ballistic. Each particle's v_z changes by g times the time between the two
  // velocity samples (the leapfrog velocity lives at half steps: the sum of the dt_avg).
  std::vector<Real> vz0(static_cast<std::size_t>(P.size())), e0(vz0.size());
  std::vector<GlobalId> id0(vz0.size());
  for (Index i = 0; i < P.size(); ++i)
    vz0[i] = P.velocity()[3 * i + 2], e0[i] = P.energy()[i], id0[i] = P.globalId()[i];
  Real t_half = 0.0;  // elapsed time between the velocity samples
  Real dt_prev = solver->state().clock.dt_prev;
  for (int k = 0; k < 50; ++k) {
    const Real dt = solver->nextDt();
    t_half += 0.5 * (dt_prev + dt);
    dt_prev = dt;
    solver->step();
  }
  Real worst = 0.0;
  for (Index i = 0; i < P.size(); ++i) {
    ASSERT_EQ(P.globalId()[i], id0[i]) << "dead particles are never re-sorted by lists";
    worst = std::max(worst, std::fabs(P.velocity()[3 * i + 2] - (vz0[i] - 1000.0 * t_half)));
    EXPECT_EQ(P.energy()[i], e0[i]);
  }
  EXPECT_LT(worst, 1e-9);  // m/s, on ~100 m/s
  EXPECT_EQ(solver->neighbors().stats().pairs, 0);
  // With every particle dead nothing limits the step: it stays the last one (not infinite).
  EXPECT_GT(solver->nextDt(), 0.0);
  EXPECT_LT(solver->nextDt(), 1e-6);
}

}  // namespace
// Phase 3 per particle by expansion ([sph] dead = { expansion = N }): a hot gas cube
// (gamma = 5/3, 1 kg/m^3, e = 1e5 J/kg) expanding into vacuum. Its outer particles fall below
// rho0 / 20 and die there (on the 2 mm land mine bed such gas, vented beyond the bed, ran
// away in density with its few neighbours and stopped the run at 42.9 us). Each dies at the
// first list build after it crosses: then below the bound, and no active particle is found
// below rho0 / 20 right after a build that marked some. The block's momentum stays zero and the
// energy balance holds (the dead keep their kinetic energy and freeze their internal energy).
TEST(Phases, ExpandedParticlesDieAsPointMasses) {
  const std::string deck =
      "[run]\nend_time = \"200 us\"\n"
      "[[material]]\nname = \"gas\"\nmodel = \"null\"\ndensity = 1.0\n"
      "initial_energy = \"100 kPa\"\n"
      "eos = { model = \"linear_polynomial\", C4 = 0.6666666666666666, C5 = 0.6666666666666666 }\n"
      "[[part]]\nname = \"gas\"\nmaterial = \"gas\"\n"
      "[[particles]]\npart = \"gas\"\ngenerator = \"box\"\nmin = [0, 0, 0]\n"
      "max = [\"10 mm\", \"10 mm\", \"10 mm\"]\nspacing = \"1 mm\"\n"
      "[sph]\ndead = { expansion = 20 }\n";
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const ParticleState& P = solver->particles();
  std::vector<std::uint8_t> was(static_cast<std::size_t>(P.size()), kParticleActive);
  Index dead = 0;
  const Real bound = 1.0 / 20.0;
  while (!solver->done() && dead < P.size() / 2) {
    solver->step();
    for (Index i = 0; i < P.size(); ++i) {
      const auto g = static_cast<std::size_t>(P.globalId()[i]);
      if (P.status()[i] == kParticleDead && was[g] != kParticleDead) {
        EXPECT_LT(P.density()[i], bound) << "particle " << g;
        was[g] = kParticleDead;
        ++dead;
      }
    }
  }
  ASSERT_GT(dead, 0) << "no particle expanded past rho0 / 20";
  Real p[3] = {0, 0, 0};
  for (Index i = 0; i < P.size(); ++i)
    for (int a = 0; a < 3; ++a) p[a] += P.mass()[i] * P.velocity()[3 * i + a];
  const Real scale = 1e-3 * 1e3;  // block mass (1 g) x the expansion speed order (~1 km/s)
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::fabs(p[a]), 1e-9 * scale);
  EXPECT_NEAR(solver->energies().ratio, 1.0, 0.01);
}

namespace {

// Dead particles and a symmetry plane: the list rebuild that takes newly dead particles out of
// the grids kept the mirror images out too, and the pair loops read its plain entries as
// 8 j + m (a fault found writing the distributed lists, D-64). The half cube on the plane x = 0
// must move as the x > 0 half of the full cube through the deaths.
TEST(Phases, DeadParticlesKeepTheMirrorImagesOfTheLiving) {
  const std::string deck =
      "[run]\nend_time = \"40 us\"\n"
      "[[material]]\nname = \"gas\"\nmodel = \"null\"\ndensity = 1.0\n"
      "initial_energy = \"100 kPa\"\n"
      "eos = { model = \"linear_polynomial\", C4 = 0.6666666666666666, C5 = 0.6666666666666666 }\n"
      "[[part]]\nname = \"gas\"\nmaterial = \"gas\"\n"
      "[[particles]]\npart = \"gas\"\ngenerator = \"box\"\nmin = [\"-6 mm\", 0, 0]\n"
      "max = [\"6 mm\", \"6 mm\", \"6 mm\"]\nspacing = \"1 mm\"\n"
      "[sph]\ndead = { expansion = 20 }\n";
  const scene::Scene full = test::sceneFromString(deck);
  const scene::Scene half = test::sceneFromString(deck + "[[symmetry]]\naxis = \"x\"\n");
  auto a = test::makeTestSolver(full), b = test::makeTestSolver(half);
  test::runToEnd(*a);
  test::runToEnd(*b);
  ASSERT_EQ(a->cycle(), b->cycle());
  const ParticleState &P = a->particles(), &Q = b->particles();
  ASSERT_EQ(2 * Q.size(), P.size());
  // Particles matched by their initial place: the half cube's are the full one's with x > 0.
  const scene::Particles &pf = full.particles, &ph = half.particles;
  auto place = [](const scene::Particles& p, GlobalId g) {
    const auto k = static_cast<std::size_t>(3 * g);
    return std::array<long, 3>{std::lround(p.x[k] * 1e4), std::lround(p.x[k + 1] * 1e4),
                               std::lround(p.x[k + 2] * 1e4)};
  };
  std::map<std::array<long, 3>, Index> full_at;  // initial place -> index now in P
  for (Index i = 0; i < P.size(); ++i) full_at[place(pf, P.globalId()[i])] = i;
  Index dead = 0;
  Real worst = 0.0;
  for (Index k = 0; k < Q.size(); ++k) {
    const Index i = full_at.at(place(ph, Q.globalId()[k]));
    EXPECT_EQ(P.status()[i], Q.status()[k]) << "particle " << Q.globalId()[k];
    dead += Q.status()[k] == kParticleDead;
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::fabs(P.position()[3 * i + c] - Q.position()[3 * k + c]));
  }
  std::printf("%d of %d dead in the half cube; largest position difference %.3e m\n",
              static_cast<int>(dead), static_cast<int>(Q.size()), worst);
  EXPECT_GT(dead, 0) << "no death: the case does not test the rebuild";
  // The same pairs added in another order (images against real particles): round-off, on a
  // cube that spreads over ~10 mm.
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace ejecta
