/// \file
/// Bonded (ghost) particles of the hybrid method (issue 15): free particles driven at a
/// transition zone are stopped by its bonded particles without passing into the mesh, and the
/// reaction reaches the parent nodes (linear momentum of nodes and free particles conserved to
/// round-off in an isolated system); without the zone the same particles pass into the mesh.
/// Bonded particles sit exactly on their parent's shape-function interpolation. An adaptable
/// element converts by releasing its bonded particles with mass and momentum conserved to
/// round-off. On every backend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "core/io/deck.hpp"
#include "core/scene/element_roles.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr const char* kSteel =
    "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n";

/// A 4 x 4 x 2 mm steel wall of 1 mm elements (top face at z = 0) and a 2 x 2 x 1 mm block of
/// steel particles (0.5 mm spacing) on it, moving down at 100 m/s. `wall_conversion` is the
/// wall's conversion table (empty: plain FEM). Nothing else acts: an isolated system.
std::string wallDeck(const std::string& wall_conversion) {
  std::ostringstream d;
  // CFL 0.05: the SPH energy error through the impact is a time-integration error (issue 13;
  // it falls with the step for all-SPH and hybrid alike), small enough here to test the balance.
  d << "[run]\nend_time = \"6 us\"\n[sph]\ncfl = 0.05\n"
    << kSteel << "[[part]]\nname = \"wall\"\nmaterial = \"steel\"\n";
  if (!wall_conversion.empty()) d << "conversion = " << wall_conversion << "\n";
  d << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"wall\"\nmin = [\"-2 mm\", \"-2 mm\", \"-2 mm\"]\n"
    << "max = [\"2 mm\", \"2 mm\", \"0 mm\"]\ncells = [4, 4, 2]\n"
    << "[[particles]]\npart = \"block\"\ngenerator = \"box\"\n"
    << "min = [\"-1 mm\", \"-1 mm\", \"0 mm\"]\nmax = [\"1 mm\", \"1 mm\", \"1 mm\"]\n"
    << "spacing = \"0.5 mm\"\nvelocity = [0, 0, \"-100 m/s\"]\n";
  return d.str();
}

/// Linear momentum of the nodes and the free particles (bonded ones are their parents').
void momentum(const driver::Solver& s, Real p[3]) {
  p[0] = p[1] = p[2] = 0.0;
  const NodeState& N = s.nodes();
  for (Index n = 0; n < N.size(); ++n)
    for (int a = 0; a < 3; ++a) p[a] += N.mass()[n] * N.velocity()[3 * n + a];
  const ParticleState& P = s.particles();
  for (Index i = 0; i < P.size(); ++i)
    if (P.status()[i] != kParticleBonded)
      for (int a = 0; a < 3; ++a) p[a] += P.mass()[i] * P.velocity()[3 * i + a];
}

/// Lowest z of the block's free particles and of the wall's top nodes.
struct Heights {
  Real particle = 1e300, top = 1e300;
};
Heights heights(const driver::Solver& s) {
  Heights h;
  const ParticleState& P = s.particles();
  for (Index i = 0; i < P.size(); ++i)
    if (P.status()[i] != kParticleBonded)
      h.particle = std::min(h.particle, P.position()[3 * i + 2]);
  const NodeState& N = s.nodes();
  for (Index n = 0; n < N.size(); ++n)
    if (std::fabs(s.scene().mesh.x[3 * n + 2]) < 1e-9)
      h.top = std::min(h.top, N.position()[3 * n + 2]);
  return h;
}

TEST(Bonded, TransitionZoneStopsFreeParticlesAndTheReactionReachesTheNodes) {
  const scene::Scene s = test::sceneFromString(wallDeck("{ nq = 2, zone = \"transition\" }"));
  auto solver = test::makeTestSolver(s);
  const ParticleState& P = solver->particles();
  Index bonded = 0;
  for (Index i = 0; i < P.size(); ++i) bonded += P.status()[i] == kParticleBonded;
  ASSERT_EQ(bonded, 32 * 8);  // 32 elements x nq^3
  ASSERT_EQ(P.size() - bonded, 4 * 4 * 2);
  Real p0[3];
  momentum(*solver, p0);
  const Real scale = std::fabs(p0[2]);
  Real worst = 0.0, lowest_gap = 1e300;
  while (solver->time() < s.run.end_time) {
    solver->step();
    Real p[3];
    momentum(*solver, p);
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::fabs(p[a] - p0[a]));
    const Heights h = heights(*solver);
    lowest_gap = std::min(lowest_gap, h.particle - h.top);
  }
  // Action and reaction: every SPH force on a bonded particle reaches its parent's nodes, so the
  // total momentum changes by round-off only (a lost reaction would change it by the block's
  // whole momentum change, which is about half of p0 here).
  EXPECT_LT(worst, 1e-12 * scale) << "momentum drift " << worst << " of " << scale;
  // The block was stopped above the wall: no free particle went below the wall's top face (0.6
  // mm of free travel in 6 us; a quarter spacing is the most the kernel's soft repulsion may
  // let a particle centre dip; measured: it stays 0.24 mm above at CFL 0.3).
  EXPECT_GT(lowest_gap, -0.125e-3) << "a free particle passed into the mesh";
  // The reaction moved the wall: most of the block's momentum went into the nodes.
  Real wall_p = 0.0;
  for (Index n = 0; n < solver->nodes().size(); ++n)
    wall_p += solver->nodes().mass()[n] * solver->nodes().velocity()[3 * n + 2];
  EXPECT_LT(wall_p, 0.3 * p0[2]) << "wall momentum " << wall_p << " of " << p0[2];
  // The pair work is booked on both sides (the bonded share in the parents' internal energy),
  // so what is left is the SPH impact's time-integration error, first order in the step
  // (issue 13). Measured on this impact, energy ratio - 1 at SPH CFL 0.3 / 0.1 / 0.05 / 0.03:
  // hybrid +5.5 / +1.8 / +0.88 / +0.53 %, the same impact all-SPH (the wall as particles)
  // +3.9 / +1.2 / +0.56 / +0.33 %. A lost bonded share would leave ~20 % of the block's energy
  // unbooked whatever the step.
  const Real ratio = solver->energies().ratio;
  EXPECT_NEAR(ratio, 1.0, 0.015);
  std::printf(
      "momentum drift %.3e of %.3e; lowest gap %.4e m; wall momentum %.4e of %.4e; "
      "energy ratio %.6f\n",
      worst, scale, lowest_gap, wall_p, p0[2], ratio);
}

// The control that makes the test above meaningful: with no bonded particles the free particles
// do not see the mesh and fly into it.
TEST(Bonded, WithoutTheZoneTheParticlesPassIntoTheMesh) {
  const scene::Scene s = test::sceneFromString(wallDeck(""));
  auto solver = test::makeTestSolver(s);
  while (solver->time() < s.run.end_time) solver->step();
  const Heights h = heights(*solver);
  // 0.6 mm of free travel from 0.25 mm above (measured: 0.35 mm below the top face).
  EXPECT_LT(h.particle - h.top, -0.25e-3);
}

// Bonded particles that have a free neighbour are where their parent's shape functions put
// them, with its density; the others (their parents asleep, D-38) are not moved each cycle, but
// the list upkeep keeps them within reach of where they are: less than the skin from their
// place, so no pair can be missed.
TEST(Bonded, BondedParticlesRideTheirParent) {
  const scene::Scene s = test::sceneFromString(wallDeck("{ nq = 3, zone = \"transition\" }"));
  auto solver = test::makeTestSolver(s);
  for (int k = 0; k < 60; ++k) solver->step();
  const ParticleState& P = solver->particles();
  const HexState& H = solver->hexes();
  const auto& x = solver->nodes().position();
  const auto count = solver->neighbors().counts();
  const Real skin = solver->neighbors().skin();
  Real worst = 0.0, worst_asleep = 0.0;
  Index near = 0, asleep = 0;
  for (Index i = 0; i < P.size(); ++i) {
    if (P.status()[i] != kParticleBonded) continue;
    const Index e = P.parent()[i];
    Real N[8];
    const Real* xi = &P.naturalCoordinates()[3 * i];
    fem::hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
    Real d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      Real xa = 0.0;
      for (int I = 0; I < 8; ++I) xa += N[I] * x[3 * H.connectivity()[8 * e + I] + a];
      d2 += (xa - P.position()[3 * i + a]) * (xa - P.position()[3 * i + a]);
    }
    if (count[i] > 0) {
      worst = std::max(worst, std::sqrt(d2));
      EXPECT_EQ(P.density()[i], H.density()[e]);
      ++near;
    } else {
      worst_asleep = std::max(worst_asleep, std::sqrt(d2));
      ++asleep;
    }
  }
  EXPECT_GT(near, 0);
  EXPECT_EQ(near + asleep, 32 * 27);
  EXPECT_LT(worst, 1e-15);  // the same sums in the same order, at the same nodal positions
  EXPECT_LT(worst_asleep, skin);
  std::printf(
      "%d bonded particles with free neighbours (exact to %.1e m), %d asleep (within "
      "%.3e m of their parent point, skin %.3e m)\n",
      static_cast<int>(near), worst, static_cast<int>(asleep), worst_asleep, skin);
}

/// A 2 x 2 x 2 steel block of 1 mm cells moving and spinning, adaptable with nq.
std::string blockDeck(int nq) {
  std::ostringstream d;
  d << "[run]\nend_time = \"3 us\"\n"
    << kSteel << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\n"
    << "conversion = { nq = " << nq << ", failure_time = \"1 us\", zone = \"adaptable\" }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\n"
    << "max = [\"2 mm\", \"2 mm\", \"2 mm\"]\ncells = [2, 2, 2]\n"
    << "[[initial_velocity]]\npart = \"block\"\nvelocity = [\"30 m/s\", \"-10 m/s\", \"5 m/s\"]\n"
    << "angular_velocity = [0, 0, 20000]\ncenter = [\"1 mm\", \"1 mm\", \"1 mm\"]\n";
  return d.str();
}

TEST(Bonded, AdaptableElementsConvertByReleasingTheirParticles) {
  for (int nq : {1, 2, 3}) {
    const scene::Scene s = test::sceneFromString(blockDeck(nq));
    auto solver = test::makeTestSolver(s);
    const ParticleState& P = solver->particles();
    const Index n = 8 * nq * nq * nq;
    ASSERT_EQ(P.size(), n);
    auto bondedCount = [&] {
      Index b = 0;
      for (Index i = 0; i < P.size(); ++i) b += P.status()[i] == kParticleBonded;
      return b;
    };
    EXPECT_EQ(bondedCount(), n);
    Real p_before[3] = {0, 0, 0}, mass_before = 0, ratio_before = 0;
    while (bondedCount() == n) {
      ASSERT_LT(solver->time(), 1.1e-6) << "nothing released at the failure time";
      momentum(*solver, p_before);
      mass_before = 0.0;
      for (Index k = 0; k < solver->nodes().size(); ++k) mass_before += solver->nodes().mass()[k];
      ratio_before = solver->energies().ratio;
      solver->step();
    }
    EXPECT_GE(solver->time(), 1e-6);
    EXPECT_EQ(bondedCount(), 0) << "every element converts at once";
    EXPECT_EQ(P.size(), n) << "released in place: no births";
    Real p[3], mass = 0.0;
    momentum(*solver, p);
    for (Index i = 0; i < P.size(); ++i) mass += P.mass()[i];
    for (Index k = 0; k < solver->nodes().size(); ++k) mass += solver->nodes().mass()[k];
    const Real scale = std::fabs(p_before[0]) + std::fabs(p_before[1]) + std::fabs(p_before[2]);
    EXPECT_NEAR(mass, mass_before, 1e-12 * mass_before) << "nq " << nq;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(p[a], p_before[a], 1e-12 * scale) << a;
    const auto e = solver->energies();
    EXPECT_GT(e.conversion, 0.0);
    // As for births (test_conversion.cpp): the booked conversion energy keeps the balance.
    EXPECT_NEAR(e.ratio, ratio_before, 1e-5) << "nq " << nq;
    std::printf("nq %d: released %d particles, conversion energy %.4e J, ratio %.8f -> %.8f\n", nq,
                static_cast<int>(n), e.conversion, ratio_before, e.ratio);
  }
}

// One deck, three methods ([run] method): the plate of bonded_impact.toml stays elements (fem),
// is bonded particles converting by strain (hybrid), or is particles from t = 0 (sph). Each is
// an isolated system: momentum conserved to round-off through 60 cycles.
TEST(Bonded, MethodSwitchRunsOneDeckAsAllFemHybridOrAllSph) {
  struct Expect {
    const char* method;
    Index particles, bonded, converted;
  };
  for (const Expect& x : {Expect{"fem", 256, 0, 0}, Expect{"hybrid", 256 + 1024, 1024, 0},
                          Expect{"sph", 256 + 1024, 0, 128}}) {
    io::Deck deck =
        io::Deck::fromFile(test::sourceDir() + "/inputs/verification/bonded_impact.toml");
    deck.applyOverride(std::string("run.method=\"") + x.method + "\"");
    const scene::Scene s = scene::buildScene(deck);
    auto solver = test::makeTestSolver(s);
    const ParticleState& P = solver->particles();
    Index bonded = 0, converted = 0;
    for (Index i = 0; i < P.size(); ++i) bonded += P.status()[i] == kParticleBonded;
    for (Index e = 0; e < solver->hexes().size(); ++e)
      converted += solver->hexes().status()[e] == fem::kConverted;
    EXPECT_EQ(P.size(), x.particles) << x.method;
    EXPECT_EQ(bonded, x.bonded) << x.method;
    EXPECT_EQ(converted, x.converted) << x.method;
    Real p0[3], p1[3];
    momentum(*solver, p0);
    for (int k = 0; k < 60; ++k) solver->step();
    momentum(*solver, p1);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(p1[a], p0[a], 1e-12 * std::fabs(p0[2])) << x.method << " axis " << a;
    std::printf(
        "%s: %d particles (%d bonded), %d converted at t = 0; energy ratio after 60 "
        "cycles %.6f\n",
        x.method, static_cast<int>(P.size()), static_cast<int>(bonded), static_cast<int>(converted),
        solver->energies().ratio);
  }
}

// Roles from a tagged buried-charge mesh (zone rule "mesh"): the soil takes the generator's
// tags (adaptable near the charge, one transition layer, plain FEM beyond); the charge, which
// the generator does not tag, converts uncoupled. Regression: the charge was taken as plain
// FEM (never converting) because its elements carry no tag.
TEST(Bonded, RolesFromATaggedBuriedChargeMesh) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/small_flat_plate.toml");
  const scene::Scene s = scene::buildScene(deck);
  const std::vector<scene::ElementRole> roles = scene::elementRoles(s);
  std::map<std::pair<Index, scene::ElementRole>, Index> count;
  for (Index e = 0; e < s.mesh.elementCount(); ++e) ++count[{s.mesh.part[e], roles[e]}];
  const Index soil = 0, charge = 1, plate = 2;
  ASSERT_EQ(s.parts[soil].name, "soil");
  ASSERT_EQ(s.parts[charge].name, "charge");
  EXPECT_GT((count[{soil, scene::ElementRole::Adaptable}]), 0);
  EXPECT_GT((count[{soil, scene::ElementRole::Transition}]), 0);
  EXPECT_GT((count[{soil, scene::ElementRole::Fem}]), 0);
  EXPECT_EQ((count[{soil, scene::ElementRole::Uncoupled}]), 0);
  // (a quarter model: a quarter of the charge's 216 elements and of the plate's)
  EXPECT_EQ((count[{charge, scene::ElementRole::Uncoupled}]), 216 / 4);
  EXPECT_EQ((count[{plate, scene::ElementRole::Fem}]), 8 * 8 * 2);
}

// The first hybrid land mine deck runs past where it used to stop (21 us: SPH soil next to the
// expanded charge collapsed; 94 us with the charge at CSLH 8) and loads the plate. A robustness
// guard, not a validation: there is no reference impulse for this bed (measured to 100 us: 4.009
// N s, energy ratio 0.99782; 2.795 N s at 45 us).
TEST(Bonded, LandMineDeckRunsPastTheSoilCollapse) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/small_flat_plate.toml");
  deck.applyOverride("run.end_time=\"45 us\"");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  ASSERT_NO_THROW(test::runToEnd(*solver));
  EXPECT_GE(solver->time(), 45e-6 * (1 - 1e-12));
  // The free plate's momentum (the impulse it has taken), for the full plate (a quarter model).
  const Real pz = 4.0 * test::partMomentum(*solver, s, "plate", 2);
  std::printf("land mine at 45 us: plate momentum %.4f N s, energy ratio %.4f\n", pz,
              solver->energies().ratio);
  EXPECT_GT(pz, 0.5);  // 2.795 N s measured at 45 us
  // 1 %: the time-integration error; 0.9978 here (the charge's burn, all FEM, leaves -0.23 %).
  EXPECT_NEAR(solver->energies().ratio, 1.0, 0.01);
}

TEST(Bonded, DeckErrors) {
  try {
    test::sceneFromString(wallDeck("{ nq = 2, zone = \"ghost\" }"));
    ADD_FAILURE() << "an unknown zone was accepted";
  } catch (const io::DeckError& e) {
    EXPECT_NE(std::string(e.what()).find("zone"), std::string::npos) << e.what();
  }
  // A transition zone needs no trigger (it never converts); an adaptable one does.
  EXPECT_NO_THROW(test::sceneFromString(wallDeck("{ zone = \"transition\" }")));
  EXPECT_THROW(test::sceneFromString(wallDeck("{ zone = \"adaptable\" }")), io::DeckError);
}

}  // namespace
}  // namespace ejecta
