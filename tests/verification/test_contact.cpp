/// \file
/// Penalty contact against a rigid plate: restitution against the damped linear oscillator,
/// the penetration bound, momentum and impulse bookkeeping, free and spring-held targets, and
/// FEM-node slaves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/contact/contact_system.hpp"
#include "core/fields/initial_state.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// A rigid 20 x 20 x 4 mm plate (top face at z = 0) and sand-like grains above it falling at
/// speed v. grains = 1: one particle; n > 1: an n x n layer spaced so that no two grains
/// interact (2 h = 0.6 x spacing, and they move in parallel), each a single-particle bounce.
struct Bounce {
  Real v = 100.0, damping = 0.0;
  int grains = 1;
  std::string target;  ///< extra [[target]] keys for the plate ("" : fixed)
  Real end_time = 40e-6;
  std::string extra;  ///< appended to the deck
  Real gap = 1e-3;    ///< from the plate to the bottom of the grain layer's cells
  Real vx = 0.0;      ///< sliding velocity
  Real gravity = 0.0;
  std::string friction;  ///< the contact's friction table, if any
};

std::string bounceDeck(const Bounce& b) {
  std::ostringstream d;
  d.precision(17);
  const Real gap = b.gap;
  d << "[run]\nend_time = " << b.end_time << "\ngravity = [0, 0, " << -b.gravity << "]\n"
    << "[output]\nhistory_interval = 1e-6\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"rigid\"\ndensity = 7850\n"
    << "[[material]]\nname = \"sand\"\nmodel = \"elastic\"\ndensity = 1600\n"
    << "youngs_modulus = 1e8\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"plate\"\nmaterial = \"steel\"\n"
    << "[[part]]\nname = \"grain\"\nmaterial = \"sand\"\nsph = { cslh = 0.3 }\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"plate\"\nmin = [-0.01, -0.01, -0.004]\n"
    << "max = [0.01, 0.01, 0]\ncells = [4, 4, 1]\n";
  const int n = b.grains;
  const Real span = n == 1 ? 1e-3 : 1.2e-2;  // the cloud stays over the plate
  d << "[[particles]]\npart = \"grain\"\ngenerator = \"box\"\nmin = [" << -span / 2 << ", "
    << -span / 2 << ", " << gap << "]\nmax = [" << span / 2 << ", " << span / 2 << ", "
    << gap + span / n << "]\ncells = [" << n << ", " << n << ", 1]\nvelocity = [" << b.vx << ", 0, "
    << -b.v << "]\n";
  d << "[[contact]]\nname = \"grains_on_plate\"\nsurface = \"plate\"\nparticles = [\"grain\"]\n"
    << "damping = " << b.damping << "\n";
  if (!b.friction.empty()) d << "friction = " << b.friction << "\n";
  if (!b.target.empty()) d << "[[target]]\npart = \"plate\"\n" << b.target << "\n";
  d << "[[cor_probe]]\nname = \"grains\"\nmin = [-0.01, -0.01, 0]\nmax = [0.01, 0.01, 0.01]\n"
    << "normal = [0, 0, 1]\n"
    << b.extra;
  return d.str();
}

struct BounceResult {
  Real cor, impulse_z, momentum_change_z, max_penetration, thickness, energy_ratio;
  Real target_v_z, mass;
};

BounceResult runBounce(const Bounce& b) {
  const scene::Scene s = test::sceneFromString(bounceDeck(b));
  auto solver = test::makeTestSolver(s);
  const ParticleState& P = solver->particles();
  auto momentumZ = [&]() {
    Real p = 0.0;
    for (Index i = 0; i < P.size(); ++i) p += P.mass()[i] * P.velocity()[3 * i + 2];
    return p;
  };
  BounceResult r{};
  const Real p0 = momentumZ();
  for (Index i = 0; i < P.size(); ++i) r.mass += P.mass()[i];
  r.thickness = 0.5 * P.spacing()[0];
  test::runToEnd(*solver);
  r.cor = solver->contact().probes()[0].cor();
  const auto rep = solver->contact().reports()[0];
  r.impulse_z = rep.impulse[2];
  r.max_penetration = rep.max_penetration;
  r.target_v_z = rep.velocity[2];
  r.momentum_change_z = momentumZ() - p0;
  r.energy_ratio = solver->energies().ratio;
  return r;
}

/// Restitution of the continuous linear spring-dashpot that the contact discretises.
Real oscillatorCor(Real zeta) {
  return zeta < 1.0 ? std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta)) : 0.0;
}

TEST(Contact, ParticleRestitutionFollowsTheDampedOscillator) {
  Real previous = 2.0;
  for (Real vdc : {0.0, 10.0, 20.0, 30.0, 50.0, 70.0, 100.0}) {
    Bounce b;
    b.damping = vdc;
    const BounceResult r = runBounce(b);
    std::printf("VDC %5.1f: COR %.4f (oscillator %.4f), energy ratio %.6f\n", vdc, r.cor,
                oscillatorCor(vdc / 100.0), r.energy_ratio);
    // The issue's bounds: elastic at VDC = 0, near zero at critical damping, monotone between.
    if (vdc == 0.0) {
      EXPECT_GE(r.cor, 0.98);
      EXPECT_LE(r.cor, 1.02);
    }
    if (vdc == 100.0) {
      EXPECT_LE(r.cor, 0.05);
    }
    EXPECT_LT(r.cor, previous);
    previous = r.cor;
    // omega dt = sqrt(0.1) over the contact: the discrete oscillator departs from the continuous
    // one by an amount that depends on where in a step the grain touches down and leaves. A
    // scalar model of the same update, over entry phases 0.05..0.95 of a step, gives
    // 0.328..0.403 at zeta = 0.3 (continuous 0.372) and 0.133..0.186 at 0.5 (0.163): up to
    // 0.045, hence 0.05.
    EXPECT_NEAR(r.cor, oscillatorCor(vdc / 100.0), 0.05);
    // Contact energy closes the balance (what the damper took is booked).
    EXPECT_NEAR(r.energy_ratio, 1.0, 1e-9);
  }
}

TEST(Contact, PenetrationStaysBelowTheBoundAt1000MetresPerSecond) {
  // The step limit dt <= beta t / (|v_n| (1 + 1/sqrt(s))) bounds the penetration by beta t
  // (beta = 0.5): the slave enters at most |v_n| dt deep and the spring stops it within
  // |v_n| dt / sqrt(s) more.
  for (Real vdc : {0.0, 20.0}) {
    Bounce b;
    b.v = 1000.0;
    b.damping = vdc;
    b.end_time = 8e-6;
    const BounceResult r = runBounce(b);
    std::printf("1000 m/s, VDC %.0f: max penetration %.4e m, thickness %.4e m (%.3f t), COR %.4f\n",
                vdc, r.max_penetration, r.thickness, r.max_penetration / r.thickness, r.cor);
    EXPECT_GT(r.max_penetration, 0.0);
    EXPECT_LE(r.max_penetration, 0.5 * r.thickness);
    if (vdc == 0.0) {
      EXPECT_GE(r.cor, 0.98);
    }
  }
}

TEST(Contact, ImpulseOnTheFixedPlateEqualsTheMomentumChange) {
  Bounce b;
  b.grains = 8;  // 64 grains
  b.v = 500.0;
  b.damping = 20.0;
  b.end_time = 20e-6;
  const BounceResult cloud = runBounce(b);
  // Newton's third law in the bookkeeping: the plate's impulse is the grains' momentum change
  // (0.1 % is the issue's bound; the sums agree to round-off).
  EXPECT_NEAR(-cloud.impulse_z, cloud.momentum_change_z, 1e-3 * std::fabs(cloud.momentum_change_z));
  // Each grain bounces alone, so the plate takes m v (1 + e) with e the single grain's COR.
  Bounce one = b;
  one.grains = 1;
  const BounceResult single = runBounce(one);
  const Real expected = cloud.mass * b.v * (1.0 + single.cor);
  std::printf("cloud: impulse %.6e N s, m v (1 + e) = %.6e (e = %.4f), momentum change %.6e\n",
              -cloud.impulse_z, expected, single.cor, cloud.momentum_change_z);
  EXPECT_NEAR(-cloud.impulse_z, expected, 0.02 * expected);
}

TEST(Contact, FreeTargetTakesTheTransferredMomentum) {
  Bounce b;
  b.grains = 8;
  b.v = 500.0;
  b.damping = 100.0;  // grains stick: the plate takes m v
  b.end_time = 20e-6;
  b.target = "motion = \"free\"\nmass = 0.5\naxis = \"z\"";
  const BounceResult r = runBounce(b);
  const Real p = -r.momentum_change_z;  // momentum the grains gave the plate (along z)
  std::printf("free target: V %.6e m/s, p/M %.6e, -m v / M %.6e\n", r.target_v_z, p / 0.5,
              -r.mass * b.v / 0.5);
  EXPECT_NEAR(r.target_v_z, p / 0.5, 5e-3 * std::fabs(p / 0.5));
  // Sticking grains: nearly all of m v goes to the plate (the light plate recoils, so the
  // grains end at the plate's speed: p = m v M / (M + m)).
  EXPECT_NEAR(-p, r.mass * b.v * 0.5 / (0.5 + r.mass), 0.01 * r.mass * b.v);
  EXPECT_NEAR(r.energy_ratio, 1.0, 1e-9);
}

TEST(Contact, PistonOnASpringReachesTheImpulsivePeak) {
  // M = 0.5 kg on K = 2e6 N/m: period 3.1 ms against a 10 us load, so the peak is
  // I / (M omega) (impulsive limit; the finite load time changes it by < 0.01 %).
  Bounce b;
  b.grains = 8;
  b.v = 500.0;
  b.damping = 20.0;
  b.end_time = 1.0e-3;  // past a quarter period (0.785 ms)
  const Real M = 0.5, K = 2e6;
  b.target = "motion = \"free\"\nmass = 0.5\naxis = \"z\"\nspring = { stiffness = 2e6 }";
  const scene::Scene s = test::sceneFromString(bounceDeck(b));
  auto solver = test::makeTestSolver(s);
  Real peak = 0.0;
  while (!solver->done()) {
    solver->step();
    peak = std::min(peak, solver->contact().reports()[0].displacement[2]);
  }
  const Real I = -solver->contact().reports()[0].impulse[2];
  const Real expected = I / (M * std::sqrt(K / M));
  std::printf("piston: peak %.6e m, I / (M omega) %.6e m (I %.6e N s)\n", -peak, expected, I);
  EXPECT_NEAR(-peak, expected, 0.02 * expected);
  EXPECT_NEAR(solver->energies().ratio, 1.0, 1e-6);
}

TEST(Contact, FemNodesBounceOffThePlate) {
  // A 2 mm aluminium cube of 4^3 hexahedra falling flat at 10 m/s, all its nodes slaves. At
  // VDC = 0 the centre of mass rebounds at nearly the impact speed (the contact lasts many of
  // the cube's vibration periods, so little energy stays in vibration). Damping acts on each
  // node's contact spring, not on the cube's own elastic rebound, so even critical damping
  // leaves the body bouncing (measured 0.40): a body's COR is not the single node's. (A lone
  // hexahedron, the literal "single FEM node" case, is unstable at TSSF 0.9 even without
  // contact once it spins; see the closing note of issue 6.)
  Real cor[2];
  int k = 0;
  for (Real vdc : {0.0, 100.0}) {
    std::ostringstream d;
    d << "[run]\nend_time = 4e-5\n"
      << "[[material]]\nname = \"steel\"\nmodel = \"rigid\"\ndensity = 7850\n"
      << "[[material]]\nname = \"al\"\nmodel = \"elastic\"\ndensity = 2700\n"
      << "youngs_modulus = 7e10\npoisson_ratio = 0.3\n"
      << "[[part]]\nname = \"plate\"\nmaterial = \"steel\"\n"
      << "[[part]]\nname = \"cube\"\nmaterial = \"al\"\n"
      << "[[mesh]]\ngenerator = \"box\"\npart = \"plate\"\nmin = [-0.01, -0.01, -0.004]\n"
      << "max = [0.01, 0.01, 0]\ncells = [4, 4, 1]\n"
      << "[[mesh]]\ngenerator = \"box\"\npart = \"cube\"\nmin = [-0.001, -0.001, 0.00002]\n"
      << "max = [0.001, 0.001, 0.00202]\ncells = [4, 4, 4]\n"
      << "[[node_set]]\nname = \"cube_nodes\"\npart = \"cube\"\nall = true\n"
      << "[[initial_velocity]]\npart = \"cube\"\nvelocity = [0, 0, -10]\n"
      << "[[contact]]\nname = \"cube_on_plate\"\nsurface = \"plate\"\nnode_sets = "
         "[\"cube_nodes\"]\n"
      << "damping = " << vdc << "\n";
    const scene::Scene s = test::sceneFromString(d.str());
    auto solver = test::makeTestSolver(s);
    test::runToEnd(*solver);
    const auto sums = solver->partSums();
    cor[k] = sums[1].momentum[2] / sums[1].mass / 10.0;
    std::printf("cube, VDC %.0f: centre-of-mass COR %.4f, energy ratio %.6f\n", vdc, cor[k],
                solver->energies().ratio);
    // FEM energy bookkeeping samples kinetic energy at half steps: 1e-3 covers that offset.
    EXPECT_NEAR(solver->energies().ratio, 1.0, 1e-3);
    ++k;
  }
  EXPECT_GE(cor[0], 0.98);
  EXPECT_LE(cor[0], 1.02);
  EXPECT_LT(cor[1], cor[0] - 0.3);
}

TEST(Contact, TiedDistributorSpreadsAPointLoadAndConservesForceAndMoment) {
  // A soft 4 x 4 x 0.5 mm "distributor" block whose lower nodes sit at interior points of the
  // faces of a 20 x 20 x 2 mm steel plate (cells 2.5 mm, the block offset by 0.625 mm), tied
  // there; a 100 N point load on one tied node.
  const scene::Scene s = test::sceneFromString(test::tiedDistributorDeck(8, 1, 1));
  ASSERT_EQ(s.node_sets[1].nodes.size(), 1u);
  auto solver = test::makeTestSolver(s);
  EXPECT_EQ(solver->contact().tiedNodes(), 4);
  Real t_prev = 0.0, impulse = 0.0;
  while (!solver->done()) {
    const Real t0 = solver->time();
    solver->step();
    impulse += -100.0 * 0.5 * ((solver->time() - t0) + (t0 - t_prev));  // load over dt_avg
    t_prev = t0;
  }
  // The tie forces of the last pass: they sum to zero force and zero moment (round-off).
  const auto F = solver->contact().nodeForces();
  const auto& x = solver->nodes().position();
  Real sum[3] = {0, 0, 0}, moment[3] = {0, 0, 0}, scale = 0.0;
  int plate_nodes_loaded = 0;
  std::vector<char> in_plate(solver->nodes().size(), 0);
  for (Index e = 0; e < solver->hexes().size(); ++e)
    if (solver->hexes().part()[e] == 0)
      for (int k = 0; k < 8; ++k) in_plate[solver->hexes().connectivity()[8 * e + k]] = 1;
  for (Index n = 0; n < solver->nodes().size(); ++n) {
    const Real* f = &F[3 * n];
    const Real* p = &x[3 * n];
    for (int a = 0; a < 3; ++a) sum[a] += f[a];
    moment[0] += p[1] * f[2] - p[2] * f[1];
    moment[1] += p[2] * f[0] - p[0] * f[2];
    moment[2] += p[0] * f[1] - p[1] * f[0];
    scale = std::max(scale, std::fabs(f[0]) + std::fabs(f[1]) + std::fabs(f[2]));
    if (in_plate[n] && std::fabs(f[2]) > 1e-6 * 100.0) ++plate_nodes_loaded;
  }
  std::printf(
      "tied: %d plate nodes carry tie forces; |sum F| %.3e N, |sum x × F| %.3e N m "
      "(largest nodal force %.3e N)\n",
      plate_nodes_loaded, std::fabs(sum[0]) + std::fabs(sum[1]) + std::fabs(sum[2]),
      std::fabs(moment[0]) + std::fabs(moment[1]) + std::fabs(moment[2]), scale);
  EXPECT_GE(plate_nodes_loaded, 4);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(sum[a], 0.0, 1e-12 * scale);
    EXPECT_NEAR(moment[a], 0.0, 1e-12 * scale * 0.01);  // lever arms ~ 1 cm
  }
  // The structure and distributor together gain the load's impulse.
  Real pz = 0.0;
  for (const auto& ps : solver->partSums()) pz += ps.momentum[2];
  std::printf("tied: momentum %.6e N s, load impulse %.6e N s, plate share %.6e\n", pz, impulse,
              solver->partSums()[0].momentum[2]);
  EXPECT_NEAR(pz, impulse, 1e-9 * std::fabs(impulse));
  EXPECT_LT(solver->partSums()[0].momentum[2], 0.5 * impulse);  // most went into the plate
}

TEST(Contact, CoulombFrictionStopsASlidingGrainAtTheAnalyticDistance) {
  // A grain resting on the plate under g = 1000 m/s^2 (scaled so the run is short), sliding
  // at 1 m/s with mu = 0.3: it decelerates at mu g and stops after v^2 / (2 mu g) = 1.667 mm.
  Bounce b;
  b.v = 0.0;
  b.damping = 50.0;  // settles the grain into its static contact deflection quickly
  b.end_time = 5e-3;
  b.gap = 0.0;  // resting: centre at the contact thickness (0.5 mm) above the plate
  b.vx = 1.0;
  b.gravity = 1000.0;
  b.friction = "{ static = 0.3, dynamic = 0.3 }";
  const std::string deck = bounceDeck(b);
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const Real x0 = solver->particles().position()[0];
  test::runToEnd(*solver);
  const Real slid = solver->particles().position()[0] - x0;
  const Real expected = 1.0 / (2.0 * 0.3 * 1000.0);
  std::printf("friction: slid %.5e m (v^2 / (2 mu g) = %.5e), final v_x %.3e m/s\n", slid, expected,
              solver->particles().velocity()[0]);
  // The normal force rings briefly while the grain settles (VDC 50), which the sliding
  // integrates; 1 % covers it (measured: equal to 6 digits).
  EXPECT_NEAR(slid, expected, 0.01 * expected);
  EXPECT_NEAR(solver->particles().velocity()[0], 0.0, 1e-6);
}

// The search skin only decides how often candidates are gathered; what the contact does must
// not depend on it. Regression: the step limits bound every approaching candidate, however far,
// so a larger skin (a wider candidate set) gave smaller steps and another result (the
// full-scale land mine bed with a 2.5 m skin). Here the grain starts 20 mm above the plate:
// with a 50 mm skin it is a candidate from the start, with 0.2 mm only within half a face of it.
TEST(Contact, ResultsDoNotDependOnTheSearchSkin) {
  std::string hash[2];
  int cycles[2];
  const char* skins[2] = {"contact.grain_on_plate.skin=\"0.2 mm\"",
                          "contact.grain_on_plate.skin=\"50 mm\""};
  for (int i = 0; i < 2; ++i) {
    io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/bounce_cor.toml");
    deck.applyOverride(skins[i]);
    deck.applyOverride("particles.0.min=[\"-0.5 mm\", \"-0.5 mm\", \"20 mm\"]");
    deck.applyOverride("particles.0.max=[\"0.5 mm\", \"0.5 mm\", \"21 mm\"]");
    deck.applyOverride("run.end_time=\"250 us\"");
    deck.applyOverride("cor_probe.grain.max=[\"1 mm\", \"1 mm\", \"22 mm\"]");
    const scene::Scene s = scene::buildScene(deck);
    auto solver = test::makeTestSolver(s);
    test::runToEnd(*solver);
    hash[i] = solver->stateHash();
    cycles[i] = static_cast<int>(solver->cycle());
  }
  std::printf("skin 0.2 mm: %d cycles, %s; skin 50 mm: %d cycles, %s\n", cycles[0], hash[0].c_str(),
              cycles[1], hash[1].c_str());
  EXPECT_EQ(hash[0], hash[1]);
}

TEST(Contact, CorSweepWritesRestitutionAgainstDamping) {
  namespace fs = std::filesystem;
  const fs::path out = test::scratchPath("ejecta_cor_sweep_test");
  fs::remove_all(out);
  const auto r =
      test::runCli({"cor-sweep", test::sourceDir() + "/inputs/verification/bounce_cor.toml",
                    "--contact", "grain_on_plate", "--damping", "0,30,100", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream csv(out / "cor_vs_damping.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "damping_percent,inbound_m_s,rebound_m_s,cor,oscillator_cor");
  std::vector<double> cor;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
    ASSERT_EQ(v.size(), 5u) << line;
    cor.push_back(v[3]);
    EXPECT_NEAR(v[3], v[4], 0.05) << line;  // the entry-phase bound of the restitution test
  }
  ASSERT_EQ(cor.size(), 3u);
  EXPECT_GT(cor[0], cor[1]);
  EXPECT_GT(cor[1], cor[2]);
  fs::remove_all(out);
}

/// A steel plate of 3 x 3 x 1 cells of 1 mm that erodes, a 0.2 mm steel bit 1 mm above its
/// centre (its part's table ends with `bit_more`), the bit's nodes as node set "bit" and the
/// contact "bit_on_plate"; `more` adds tables.
std::string plateAndBit(const char* bit_more, const char* more) {
  return std::string(
             "[run]\nend_time = 1e-6\n"
             "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
             "youngs_modulus = 2e11\npoisson_ratio = 0.3\n"
             "[[part]]\nname = \"plate\"\nmaterial = \"steel\"\nerode_on_failure = true\n"
             "[[part]]\nname = \"bit\"\nmaterial = \"steel\"\n") +
         bit_more +
         "[[mesh]]\ngenerator = \"box\"\npart = \"plate\"\nmin = [-1.5e-3, -1.5e-3, -1e-3]\n"
         "max = [1.5e-3, 1.5e-3, 0]\ncells = [3, 3, 1]\n"
         "[[mesh]]\ngenerator = \"box\"\npart = \"bit\"\nmin = [-1e-4, -1e-4, 1e-3]\n"
         "max = [1e-4, 1e-4, 1.2e-3]\ncells = [1, 1, 1]\n"
         "[[node_set]]\nname = \"bit\"\npart = \"bit\"\nall = true\n"
         "[[contact]]\nname = \"bit_on_plate\"\nsurface = \"plate\"\nnode_sets = [\"bit\"]\n" +
         more;
}

/// Eroding contact (issue 14, item 1): a 3 x 3 x 1 plate of 1 mm cells whose centre element
/// erodes. Its top and bottom faces leave the master surface and the four faces it exposed
/// join it, oriented out of their alive elements (into the hole), so a slave node inside the
/// hole just behind one of them is pushed back into the hole.
TEST(Contact, ErosionRebuildsTheMasterSurface) {
  const scene::Scene s = test::sceneFromString(plateAndBit("", ""));
  State st;
  const std::vector<Real> target_mass = initializeState(s, st);
  contact::ContactSystem cs;
  cs.setup(s, st.nodes, st.particles, target_mass);
  ASSERT_EQ(cs.segments(0).size(), 4 * 30);  // 9 top + 9 bottom + 12 sides

  HexState& H = st.hexes;
  auto centroid = [&](Index e, int a) {
    Real c = 0.0;
    for (int k = 0; k < 8; ++k)
      c += 0.125 * st.nodes.position()[3 * H.connectivity()[8 * e + k] + a];
    return c;
  };
  Index centre = -1;
  for (Index e = 0; e < H.size(); ++e)
    if (H.part()[e] == 0 && std::fabs(centroid(e, 0)) < 1e-9 && std::fabs(centroid(e, 1)) < 1e-9)
      centre = e;
  ASSERT_GE(centre, 0);
  H.status()[centre] = fem::kEroded;
  cs.elementsEroded(H, st.nodes);
  const auto seg = cs.segments(0);
  ASSERT_EQ(seg.size(), 4 * 32);  // 8 + 8 + 12 + the 4 faces around the hole

  // Every segment's normal points away from the part's alive material: for the hole's faces
  // (centre on |x| or |y| = 0.5 mm, inside the hole's square) towards the hole's axis.
  const Real* x = st.nodes.position().data();
  int hole_faces = 0;
  for (Index g = 0; g < seg.size() / 4; ++g) {
    Real c[3] = {0, 0, 0}, d1[3], d2[3];
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) c[a] += 0.25 * x[3 * seg[4 * g + k] + a];
    for (int a = 0; a < 3; ++a) {
      d1[a] = x[3 * seg[4 * g + 2] + a] - x[3 * seg[4 * g] + a];
      d2[a] = x[3 * seg[4 * g + 3] + a] - x[3 * seg[4 * g + 1] + a];
    }
    const Real n[3] = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                       d1[0] * d2[1] - d1[1] * d2[0]};
    const bool on_hole = std::fabs(c[0]) <= 0.5e-3 + 1e-12 && std::fabs(c[1]) <= 0.5e-3 + 1e-12;
    if (on_hole) {
      EXPECT_NE(std::fabs(c[2]), 0.0) << "the eroded element's top face is still a segment";
      EXPECT_LT(std::fabs(c[2] + 0.5e-3), 1e-12) << "segment " << g;
      EXPECT_LT(n[0] * c[0] + n[1] * c[1], 0.0) << "hole face " << g << " points into the metal";
      ++hole_faces;
    }
  }
  EXPECT_EQ(hole_faces, 4);

  // A bit node 0.05 mm inside the metal behind the hole's face at x = -0.5 mm: pushed to +x.
  const Index node = s.node_sets[0].nodes[0];
  Real* xn = &st.nodes.position()[3 * node];
  xn[0] = -0.55e-3, xn[1] = 0.1e-3, xn[2] = -0.5e-3;
  cs.update<Serial>(st.nodes, st.particles, 1e-8, 0.0);
  const auto f = cs.nodeForces();
  EXPECT_GT(f[3 * node], 0.0);
  EXPECT_EQ(f[3 * node + 1], 0.0);
  EXPECT_EQ(f[3 * node + 2], 0.0);
}

/// A surface is taken anew only when one of its own elements leaves it, on one rank as on
/// ranks (issue 19: the plate's faces were rebuilt at every conversion of the bed under it).
/// Two contacts: the bit's bottom face (surface_normal -z) against the plate's top nodes, and
/// the eroding plate. The bit is tilted past the 45 degrees of the surface_normal filter: the
/// plate's erosion leaves the bit's face as it was; the bit's own element leaving drops it.
TEST(Contact, OnlyASurfaceWhoseElementsLeftIsTakenAnew) {
  const scene::Scene s = test::sceneFromString(
      plateAndBit("erode_on_failure = true\n",
                  "[[node_set]]\nname = \"plate_top\"\npart = \"plate\"\n"
                  "plane = { axis = \"z\", at = 0 }\n"
                  "[[contact]]\nname = \"plate_on_bit\"\nsurface = \"bit\"\n"
                  "node_sets = [\"plate_top\"]\nsurface_normal = [0, 0, -1]\n"));
  State st;
  const std::vector<Real> target_mass = initializeState(s, st);
  contact::ContactSystem cs;
  cs.setup(s, st.nodes, st.particles, target_mass);
  ASSERT_EQ(cs.segments(0).size(), 4 * 30);
  ASSERT_EQ(cs.segments(1).size(), 4);  // the bit's bottom face
  const std::vector<Index> bit_face(cs.segments(1).data(), cs.segments(1).data() + 4);

  // Tilt the bit's bottom face by 60 degrees about y: it no longer faces -z within 45.
  HexState& H = st.hexes;
  Real* x = st.nodes.position().data();
  for (const Index a : bit_face) x[3 * a + 2] += std::tan(M_PI / 3) * x[3 * a];
  Index plate_element = -1, bit_element = -1;
  for (Index e = 0; e < H.size(); ++e) (H.part()[e] == 0 ? plate_element : bit_element) = e;
  ASSERT_GE(plate_element, 0);
  ASSERT_GE(bit_element, 0);

  H.status()[plate_element] = fem::kEroded;
  cs.elementsEroded(H, st.nodes);
  EXPECT_NE(cs.segments(0).size(), 4 * 30);  // the plate's surface changed
  ASSERT_EQ(cs.segments(1).size(), 4);       // the bit's was not taken anew
  for (int k = 0; k < 4; ++k) EXPECT_EQ(cs.segments(1)[k], bit_face[k]);

  H.status()[bit_element] = fem::kEroded;
  cs.elementsEroded(H, st.nodes);
  EXPECT_EQ(cs.segments(1).size(), 0);  // its only element left
}

/// Issue 13: contact under detonation pressure. A 10 mm Comp B slab, laterally confined (1-D),
/// detonated at its far end against a 5 mm steel plate through node-to-surface contact on the
/// plate's loaded face. The reference is the same column with the slab's face [[tied]] to the
/// plate (the same penalty spring, but it never separates).
/// Before: the slab's nodes passed through the plate unseen (a node on the plane of the
/// column's side faces picked a side face, and a zero-thickness slave had no approach limit);
/// the plate reached 0-6 m/s. With stiffness_scale 1 the contact holds the ~26 GPa load.
/// With the default 0.1 it cannot (the penetration to balance 26 GPa is several cells), and the
/// run says so: contact_punch_through.
const char* kSlabDeck = R"deck([run]
end_time = "6 us"
time_step_scale = 0.67
[output]
history_interval = "0.1 us"
[[material]]
name = "compb"
model = "high_explosive"
preset = "Comp B"
[[material]]
name = "steel"
model = "elastic_plastic"
density = "7850 kg/m^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3
yield_stress = "350 MPa"
[[part]]
name = "charge"
material = "compb"
[[part]]
name = "plate"
material = "steel"
[[mesh]]
generator = "box"
part = "charge"
min = [0, 0, 0]
max = ["0.5 mm", "0.5 mm", "10 mm"]
cells = [1, 1, 20]
[[mesh]]
generator = "box"
part = "plate"
min = [0, 0, "10 mm"]
max = ["0.5 mm", "0.5 mm", "15 mm"]
cells = [1, 1, 10]
[[node_set]]
name = "all"
all = true
[[boundary]]
node_set = "all"
fix = ["x", "y"]
[[node_set]]
name = "charge_top"
part = "charge"
plane = { axis = "z", at = "10 mm" }
[[detonation]]
plane = { point = [0, 0, 0], normal = [0, 0, 1] }
[[contact]]
name = "charge_on_plate"
surface = "plate"
node_sets = ["charge_top"]
surface_normal = [0, 0, -1]
)deck";

struct SlabResult {
  Real plate_v, impulse, plate_momentum, max_penetration;
  std::int64_t punched;
};

SlabResult runSlab(const std::string& extra_set) {
  io::Deck deck = io::Deck::fromString(kSlabDeck, "slab.toml");
  if (!extra_set.empty()) deck.applyOverride(extra_set);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const auto parts = solver->partSums();
  SlabResult r{};
  r.plate_momentum = parts[1].momentum[2];
  r.plate_v = r.plate_momentum / parts[1].mass;
  if (!solver->contact().reports().empty()) {
    const auto rep = solver->contact().reports()[0];
    r.impulse = rep.impulse[2];
    r.max_penetration = rep.max_penetration;
    r.punched = rep.punched;
  }
  return r;
}

TEST(Contact, HoldsDetonationPressureAtFullStiffness) {
  std::string tied = kSlabDeck;
  tied.replace(tied.find("[[contact]]"), std::string::npos,
               "[[tied]]\nname = \"tie\"\nsurface = \"plate\"\nnode_set = \"charge_top\"\n");
  io::Deck td = io::Deck::fromString(tied, "tied.toml");
  const scene::Scene ts = scene::buildScene(td);
  auto ref = test::makeTestSolver(ts);
  test::runToEnd(*ref);
  const auto rp = ref->partSums();
  const Real v_tied = rp[1].momentum[2] / rp[1].mass;  // 770 m/s measured (momentum / mass)

  const SlabResult r = runSlab("contact.charge_on_plate.stiffness_scale=1");
  std::printf("Comp B slab on steel: contact %.1f m/s, tied %.1f m/s, max penetration %.3g m\n",
              r.plate_v, v_tied, r.max_penetration);
  // The plate takes only contact forces: its momentum is the contact impulse (round-off).
  EXPECT_NEAR(r.plate_momentum, r.impulse, 1e-9 * std::fabs(r.impulse));
  // Within 5 % of the tied column (measured 757 m/s, -1.7 %; the two differ in physics too:
  // the tie holds the products to the plate, contact lets them separate).
  EXPECT_NEAR(r.plate_v, v_tied, 0.05 * v_tied);
  // The penetration stays a fraction of the 0.5 mm cell (measured 0.075 mm).
  EXPECT_LT(r.max_penetration, 0.25 * 0.5e-3);
  EXPECT_EQ(r.punched, 0);
}

TEST(Contact, DefaultStiffnessUnderDetonationReportsPunchThrough) {
  const SlabResult r = runSlab("");
  EXPECT_GT(r.punched, 0);
  EXPECT_LT(std::fabs(r.plate_v), 100.0);  // measured 17 m/s: the load did not arrive
}

/// rcforc.csv's mean force (issue 17): the impulse change over each history interval divided by
/// it, so the rows integrate to the impulse exactly (the instantaneous penalty force jumps by
/// orders of magnitude from row to row).
TEST(Contact, RcforcMeanForceIntegratesToTheImpulse) {
  namespace fs = std::filesystem;
  const fs::path out = test::scratchPath("ejecta_rcforc_mean");
  fs::remove_all(out);
  const auto r =
      test::runCli({"run", test::sourceDir() + "/inputs/verification/contact_plate.toml", "--out",
                    out.string(), "--quiet", "--set", "run.end_time=\"15 us\""});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream csv(out / "rcforc.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_NE(line.find(",mean_force_x [N],mean_force_y [N],mean_force_z [N],"), std::string::npos)
      << line;
  double t_prev = 0, sum = 0, first_impulse = 0, last_impulse = 0;
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> v = test::csvFields(line);
    ASSERT_EQ(v.size(), 23u) << line;
    if (v[1] != "sand_on_plate") continue;
    const double t = std::stod(v[0]), iz = std::stod(v[7]), mz = std::stod(v[17]);
    if (rows == 0) {
      first_impulse = iz;
    } else {
      sum += mz * (t - t_prev);
    }
    last_impulse = iz;
    t_prev = t;
    ++rows;
  }
  ASSERT_GT(rows, 10);
  EXPECT_NEAR(sum, last_impulse - first_impulse, 1e-9 * std::fabs(last_impulse));
  EXPECT_LT(std::fabs(last_impulse), 10.0);  // a sane impulse (~1 N s)
  fs::remove_all(out);
}

}  // namespace
}  // namespace ejecta

namespace ejecta {
namespace {

// Regression (issue 12's re-sort defect): when the particles were re-sorted by cell, contact
// kept each slave's held records (held stiffness, segment) at the slave's array slot, so they
// passed to whichever particle the sort put there. They follow the particles now. The quarter
// land mine to 60 us (soil particles of many masses on the plate through many re-sorts) with
// re-sorting every 7 builds against none: the plate's impulse may differ by round-off only
// (the sums run in another order). Measured: 1.2e-13 relative after the fix (1.4e-12 since the
// several springs per slave of D-58), 2.1e-6 before
// (0.8543247 N s without re-sorting, 0.8543265 with). The bound 1e-10 lies between.
TEST(Contact, HeldRecordsFollowTheParticlesThroughAReSort) {
  auto impulse = [](const std::string& reorder) {
    io::Deck deck =
        io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/small_flat_plate.toml");
    deck.applyOverride("run.end_time=\"60 us\"");
    deck.applyOverride("sph.reorder_interval=" + reorder);
    const scene::Scene s = scene::buildScene(deck);
    auto solver = test::makeTestSolver(s);
    test::runToEnd(*solver);
    return solver->contact().reports()[0].impulse[2];
  };
  const Real none = impulse("0"), every7 = impulse("7");
  std::printf("re-sort every 7 builds: plate impulse %.10g N s, without %.10g (relative %.2e)\n",
              every7, none, std::fabs(every7 - none) / std::fabs(none));
  ASSERT_GT(std::fabs(none), 0.5);  // the soil has loaded the plate
  EXPECT_LT(std::fabs(every7 - none), 1e-10 * std::fabs(none)) << none << " vs " << every7;
}

}  // namespace
}  // namespace ejecta
