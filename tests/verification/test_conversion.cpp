/// \file
/// FEM -> SPH conversion (issue 15, first part): conservation across the conversion of a
/// translating, spinning block (mass and linear momentum to round-off, the conversion energy
/// equal to the kinetic energy change, the energy balance continuous), the sub-cell placement
/// and volume split for nq = 1, 2, 3, and the triggers firing at the stated time and strain and
/// not before. On every backend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "core/fem/conversion.hpp"
#include "core/fields/initial_state.hpp"
#include "core/io/histories.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// A 2 x 2 x 2 elastic steel block of 1 mm cells moving at v0 and spinning about z, converting
/// at `conversion`.
std::string blockDeck(const std::string& conversion, const std::string& extra = "") {
  std::ostringstream d;
  d << "[run]\nend_time = \"3 us\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\nconversion = " << conversion << "\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\n"
    << "max = [\"2 mm\", \"2 mm\", \"2 mm\"]\ncells = [2, 2, 2]\n"
    << "[[initial_velocity]]\npart = \"block\"\nvelocity = [\"30 m/s\", \"-10 m/s\", \"5 m/s\"]\n"
    << "angular_velocity = [0, 0, 20000]\ncenter = [\"1 mm\", \"1 mm\", \"1 mm\"]\n"
    << extra;
  return d.str();
}

struct Totals {
  Real mass = 0, p[3] = {0, 0, 0}, L[3] = {0, 0, 0}, ke = 0;
};

Totals totals(const driver::Solver& s) {
  Totals t;
  auto add = [&](const Array<Real>& m, const Array<Real>& x, const Array<Real>& v, Index n) {
    for (Index i = 0; i < n; ++i) {
      const Real* xi = &x[3 * i];
      const Real* vi = &v[3 * i];
      t.mass += m[i];
      for (int a = 0; a < 3; ++a) t.p[a] += m[i] * vi[a];
      t.L[0] += m[i] * (xi[1] * vi[2] - xi[2] * vi[1]);
      t.L[1] += m[i] * (xi[2] * vi[0] - xi[0] * vi[2]);
      t.L[2] += m[i] * (xi[0] * vi[1] - xi[1] * vi[0]);
      t.ke += 0.5 * m[i] * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    }
  };
  add(s.nodes().mass(), s.nodes().position(), s.nodes().velocity(), s.nodes().size());
  add(s.particles().mass(), s.particles().position(), s.particles().velocity(),
      s.particles().size());
  return t;
}

Index converted(const driver::Solver& s) {
  Index n = 0;
  for (Index e = 0; e < s.hexes().size(); ++e) n += s.hexes().status()[e] == fem::kConverted;
  return n;
}

TEST(Conversion, ConservesMassAndMomentumAndBooksTheKineticEnergy) {
  for (int nq : {1, 2, 3}) {
    const scene::Scene s = test::sceneFromString(
        blockDeck("{ nq = " + std::to_string(nq) + ", failure_time = \"1 us\" }"));
    auto solver = test::makeTestSolver(s);
    ASSERT_EQ(solver->particles().size(), 0);
    Totals before;
    Real ratio_before = 0, volume_before = 0;
    while (converted(*solver) == 0) {
      ASSERT_LT(solver->time(), 1e-6) << "nothing converted at the failure time";
      before = totals(*solver);
      ratio_before = solver->energies().ratio;
      volume_before = 0;
      for (Index e = 0; e < solver->hexes().size(); ++e)
        volume_before += solver->hexes().volume()[e];
      solver->step();
    }
    // Converted at the first step at or past 1 us, all 8 elements at once.
    EXPECT_GE(solver->time(), 1e-6);
    EXPECT_EQ(converted(*solver), 8);
    const ParticleState& P = solver->particles();
    ASSERT_EQ(P.size(), 8 * nq * nq * nq);
    // Across the step that converted: mass exactly, momentum to round-off (no external force
    // acts; the conversion itself is checked alone below).
    const Totals after = totals(*solver);
    const Real p_scale = std::fabs(before.p[0]) + std::fabs(before.p[1]) + std::fabs(before.p[2]);
    EXPECT_NEAR(after.mass, before.mass, 1e-12 * before.mass) << "nq " << nq;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(after.p[a], before.p[a], 1e-12 * p_scale) << a;
    // Every node has lost its mass (every element converted).
    for (Index n = 0; n < solver->nodes().size(); ++n) EXPECT_EQ(solver->nodes().mass()[n], 0.0);
    // The volume is split exactly among the particles (at the conversion's state).
    Real volume_after = 0;
    for (Index i = 0; i < P.size(); ++i) volume_after += P.mass()[i] / P.density()[i];
    EXPECT_NEAR(volume_after, volume_before, 1e-3 * volume_before);  // one elastic step apart
    // The energy balance stays closed: the kinetic energy conversion removes (10-14 % of the
    // total here) is booked, so the ratio moves only by the step's own integration error
    // (1.3e-6 measured for this spinning block); unbooked, it would fall by 0.1.
    const auto e = solver->energies();
    EXPECT_GT(e.conversion, 0.0) << "interpolation removes kinetic energy (Jensen)";
    EXPECT_NEAR(e.ratio, ratio_before, 1e-5) << "conversion energy " << e.conversion;
    std::printf("nq %d: conversion energy %.4e J of KE %.4e J; angular momentum z %.6e -> %.6e\n",
                nq, e.conversion, before.ke, before.L[2], after.L[2]);
  }
}

// The conversion itself, on a state with arbitrary nodal velocities and no step around it:
// linear momentum carries over to round-off, and the conversion energy is exactly the kinetic
// energy it removed (nodal shares less particles).
TEST(Conversion, ConversionEnergyIsExactlyTheKineticEnergyRemoved) {
  const scene::Scene s = test::sceneFromString(blockDeck("{ nq = 2, failure_time = \"1 us\" }"));
  State st;
  initializeState(s, st);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (Index k = 0; k < 3 * st.nodes.size(); ++k) st.nodes.velocity()[k] = u(rng);
  Real ie0 = 0;  // random specific energies: what the elements hand to their particles
  for (Index e = 0; e < st.hexes.size(); ++e) {
    st.hexes.energy()[e] = 1e3 * (u(rng) + 60.0);
    ie0 += st.hexes.mass()[e] * st.hexes.energy()[e];
  }
  st.clock.time = 1e-6;
  fem::Conversion conv;
  conv.setup(s, st);
  const std::vector<Index> elems = conv.due(st);
  ASSERT_EQ(elems.size(), 8u);
  auto sums = [&](Real p[3]) {
    Real ke = 0;
    p[0] = p[1] = p[2] = 0;
    auto add = [&](const Array<Real>& m, const Array<Real>& v, Index n) {
      for (Index i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) p[a] += m[i] * v[3 * i + a];
        ke += 0.5 * m[i] *
              (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
      }
    };
    add(st.nodes.mass(), st.nodes.velocity(), st.nodes.size());
    add(st.particles.mass(), st.particles.velocity(), st.particles.size());
    return ke;
  };
  Real p0[3], p1[3];
  const Real ke0 = sums(p0);
  const Range born = st.particles.append(conv.particleCount(st, elems));
  conv.fill(st, elems, st.particles, born);
  conv.retire(st, elems);
  const Real ke1 = sums(p1);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(p1[a], p0[a], 1e-13 * (std::fabs(p0[a]) + 1e-6)) << a;
  EXPECT_GT(ke0 - ke1, 0.0);
  EXPECT_NEAR(st.budget.conversion, ke0 - ke1, 1e-13 * ke0);
  EXPECT_NEAR(conv.energyByPart()[0], ke0 - ke1, 1e-13 * ke0);
  // Every element converted: all the kinetic energy left is the particles' (glstat/matsum's
  // converted_kinetic_energy), and they carry the elements' internal energy.
  Real ie1 = 0;
  for (Index i = 0; i < st.particles.size(); ++i)
    ie1 += st.particles.mass()[i] * st.particles.energy()[i];
  EXPECT_NEAR(conv.handedKineticByPart()[0], ke1, 1e-13 * ke0);
  EXPECT_NEAR(conv.handedInternalByPart()[0], ie0, 1e-13 * ie0);
  EXPECT_NEAR(ie1, ie0, 1e-13 * ie0);
  std::printf("conversion of random nodal velocities: %.6e J of %.6e J kinetic\n", ke0 - ke1, ke0);
  // nq = 2 places the particles at the sub-cell centres: +-0.5 mm about each element centre.
  std::set<long> xs;
  for (Index i = 0; i < st.particles.size(); ++i)
    xs.insert(std::lround(st.particles.position()[3 * i] * 1e5));  // 0.01 mm units
  EXPECT_EQ(xs, (std::set<long>{25, 75, 125, 175}));
}

// h of the new particles: CSLH x the undeformed particle spacing (LS-DYNA's rule, the default)
// or, with h = "current", CSLH x the spacing of the parent's current volume: for a parent at
// 8x its volume, twice as long. For births (uncoupled) and releases (adaptable) alike.
TEST(Conversion, SmoothingLengthRules) {
  for (const char* zone : {"uncoupled", "adaptable"})
    for (const char* rule : {"undeformed", "current"}) {
      const scene::Scene s = test::sceneFromString(
          blockDeck(std::string("{ nq = 2, failure_time = \"1 us\", zone = \"") + zone +
                    "\", h = \"" + rule + "\" }"));
      State st;
      initializeState(s, st);
      fem::Conversion conv;
      conv.setup(s, st);
      conv.addBonded(st);  // 64 for the adaptable part, none for the uncoupled one
      for (Index e = 0; e < st.hexes.size(); ++e) st.hexes.volume()[e] *= 8.0;
      std::vector<Index> all;
      for (Index e = 0; e < st.hexes.size(); ++e) all.push_back(e);
      if (std::string(zone) == "uncoupled") {
        ASSERT_EQ(st.particles.size(), 0);
        const Range born = st.particles.append(conv.particleCount(st, all));
        conv.fill(st, all, st.particles, born);
      } else {
        EXPECT_EQ(conv.release(st, all), 64);
      }
      ASSERT_EQ(st.particles.size(), 64);
      const Real undeformed = 1.2 * 0.5e-3;  // CSLH x (1 mm^3 / 8)^(1/3)
      const Real expect = std::string(rule) == "current" ? 2.0 * undeformed : undeformed;
      for (Index i = 0; i < st.particles.size(); ++i) {
        EXPECT_NEAR(st.particles.initialSmoothingLength()[i], expect, 1e-15) << zone << rule;
        EXPECT_NEAR(st.particles.smoothingLength()[i], expect, 1e-15) << zone << rule;
      }
    }
}

// h = "auto": the block stretched 8x along z and turned 30 degrees about x converts into
// particles whose h is an ellipsoid along the stretch: semi-axes CSLH x the sub-cell spacing
// (0.5, 0.5, 4) mm, its determinant CSLH^3 x the particle's volume (1 mm^3), turned with the
// block; with max_aspect 4 the short axes are raised to a quarter of the long one. Released
// bonded particles take the same.
TEST(Conversion, AutoSmoothingLengthIsTheParentsStretchedLattice) {
  const Real c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6);
  for (const char* zone : {"uncoupled", "adaptable"})
    for (const Real aspect : {16.0, 4.0}) {
      const scene::Scene s = test::sceneFromString(
          blockDeck(std::string("{ nq = 2, failure_time = \"1 us\", zone = \"") + zone +
                    "\", h = \"auto\", max_aspect = " + std::to_string(aspect) + " }"));
      State st;
      initializeState(s, st);
      fem::Conversion conv;
      conv.setup(s, st);
      conv.addBonded(st);
      for (Index n = 0; n < st.nodes.size(); ++n) {
        Real* x = &st.nodes.position()[3 * n];
        const Real y = x[1], z = 8.0 * x[2];
        x[1] = c * y - sn * z, x[2] = sn * y + c * z;
      }
      for (Index e = 0; e < st.hexes.size(); ++e) st.hexes.volume()[e] *= 8.0;
      std::vector<Index> all;
      for (Index e = 0; e < st.hexes.size(); ++e) all.push_back(e);
      if (std::string(zone) == "uncoupled") {
        const Range born = st.particles.append(conv.particleCount(st, all));
        conv.fill(st, all, st.particles, born);
      } else {
        EXPECT_EQ(conv.release(st, all), 64);
      }
      ASSERT_EQ(st.particles.size(), 64);
      const Real lo = 1.2 * 0.5e-3 * std::max(1.0, 8.0 / aspect), hi = 1.2 * 4e-3;
      // The expected tensor h S: lo along x, and along the turned y and z axes.
      const Real ey[3] = {0, c, sn}, ez[3] = {0, -sn, c};
      Real H[3][3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          H[a][b] = lo * ((a == 0 && b == 0) + ey[a] * ey[b]) + hi * ez[a] * ez[b];
      const Real expect[6] = {H[0][0], H[1][1], H[2][2], H[0][1], H[1][2], H[2][0]};
      for (Index i = 0; i < st.particles.size(); ++i) {
        const Real h = st.particles.smoothingLength()[i];
        EXPECT_NEAR(h, hi, 1e-15) << zone;
        EXPECT_EQ(st.particles.initialSmoothingLength()[i], h);
        for (int k = 0; k < 6; ++k)
          EXPECT_NEAR(h * st.particles.smoothingShape()[6 * i + k], expect[k], 1e-15) << zone << k;
      }
    }
}

/// A 1 mm steel cube (nu = 0, one element) held laterally, on a fixed base, its top moved at
/// `top_velocity` along z; `table` is the part's conversion or erosion line.
std::string cubeDeck(const std::string& end_time, const std::string& table,
                     const std::string& top_velocity) {
  return "[run]\nend_time = \"" + end_time + "\"\n" +
         "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
         "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.0\n"
         "[[part]]\nname = \"bar\"\nmaterial = \"steel\"\n" +
         table +
         "\n[[mesh]]\ngenerator = \"box\"\npart = \"bar\"\nmin = [0, 0, 0]\n"
         "max = [\"1 mm\", \"1 mm\", \"1 mm\"]\ncells = [1, 1, 1]\n"
         "[[node_set]]\nname = \"base\"\nplane = { axis = \"z\", at = 0 }\n"
         "[[node_set]]\nname = \"top\"\nplane = { axis = \"z\", at = \"1 mm\" }\n"
         "[[node_set]]\nname = \"all\"\nall = true\n"
         "[[boundary]]\nnode_set = \"all\"\nfix = [\"x\", \"y\"]\n"
         "[[boundary]]\nnode_set = \"base\"\nfix = [\"z\"]\n"
         "[[boundary]]\nnode_set = \"top\"\nvelocity = { z = \"" +
         top_velocity + "\" }\n";
}

// A bar stretched at 100 m/s over 1 mm converts when its largest principal strain (the
// integrated rate of deformation, ln L/L0 along the bar to second order in the step) reaches
// 0.1: at the first state with L >= e^0.1 L0, not before.
TEST(Conversion, PrincipalStrainTriggerFiresAtTheStrainAndNotBefore) {
  const std::string deck = cubeDeck("2 us", "conversion = { principal_strain = 0.1 }", "100 m/s");
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const Index top = s.node_sets[1].nodes[0];
  Real length_before = 1e-3, length = 1e-3;
  while (converted(*solver) == 0) {
    ASSERT_LT(solver->time(), 2e-6) << "never converted";
    length_before = solver->nodes().position()[3 * top + 2];
    solver->step();
    length = solver->nodes().position()[3 * top + 2];
  }
  const Real strain = std::log(length / 1e-3), strain_before = std::log(length_before / 1e-3);
  std::printf("converted at t = %.4e s: ln(L/L0) = %.5f (previous state %.5f)\n", solver->time(),
              strain, strain_before);
  EXPECT_LT(strain_before, 0.1);
  EXPECT_GE(strain, 0.1 - 1e-3);  // the integrated D is ln(L/L0) to second order in the step
  EXPECT_EQ(solver->particles().size(), 1);
}

// A cube crushed at 100 m/s against a fixed base converts when its critical step (l / c with the
// bulk-viscosity correction, before the step scale) falls below 1.5e-7 s (from 1.81e-7 s at
// the start): at the first state below it, not before.
TEST(Conversion, MinimumStepTriggerFiresAtTheStepAndNotBefore) {
  const std::string deck =
      cubeDeck("5 us", "conversion = { min_time_step = \"1.5e-7 s\" }", "-100 m/s");
  const scene::Scene s = test::sceneFromString(deck);
  auto solver = test::makeTestSolver(s);
  const Real dt0 = solver->hexes().stableStep()[0];
  // l / c = 1.98e-7 s less the bulk-viscosity term of the -1e5 /s compression rate.
  EXPECT_GT(dt0, 1.5e-7);
  EXPECT_LT(dt0, 1e-3 / std::sqrt(200e9 / 7850.0));
  Real before = dt0;
  while (converted(*solver) == 0) {
    ASSERT_LT(solver->time(), 5e-6) << "never converted";
    before = solver->hexes().stableStep()[0];
    solver->step();
  }
  const Real at = solver->hexes().stableStep()[0];
  std::printf("converted at t = %.4e s: critical step %.4e s (previous state %.4e s)\n",
              solver->time(), at, before);
  EXPECT_GE(before, 1.5e-7);
  EXPECT_LT(at, 1.5e-7);
  EXPECT_EQ(solver->particles().size(), 1);
  // The same limit as erosion: the element erodes at the same state instead.
  std::string eroding = deck;
  eroding.replace(eroding.find("conversion = "), std::string("conversion = ").size(), "erosion = ");
  const scene::Scene s_eroding = test::sceneFromString(eroding);  // outlives its solver
  auto other = test::makeTestSolver(s_eroding);
  while (other->hexes().status()[0] == fem::kAlive) {
    ASSERT_LT(other->time(), 5e-6) << "never eroded";
    other->step();
  }
  EXPECT_EQ(other->hexes().status()[0], fem::kEroded);
  EXPECT_EQ(other->time(), solver->time());
}

TEST(Conversion, DeckErrors) {
  for (const auto& [conv, what] : std::vector<std::pair<std::string, std::string>>{
           {"{ nq = 4, failure_time = 1e-6 }", "must be 1, 2 or 3"},
           {"{ nq = 1 }", "needs a trigger"},
           {"{ failure_time = 1e-6, h = \"auto\", max_aspect = 0.5 }", "must lie in [1, 16]"},
           {"{ failure_time = 1e-6, max_aspect = 2 }", "only with h = \"auto\""},
           {"{ failure_time = -1e-6 }", "must not be negative"},
           {"{ failure_time = 1e-6 }\nerosion = { plastic_strain = 0.1 }",
            "cannot both convert and erode"}}) {
    try {
      test::sceneFromString(blockDeck(conv));
      ADD_FAILURE() << conv << " was accepted";
    } catch (const io::DeckError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

// The histories and summary report the conversion: glstat's conversion_energy and
// converted_elements, summary.json's conversion_energy_J and counts.
TEST(Conversion, HistoriesAndSummaryReportIt) {
  namespace fs = std::filesystem;
  const fs::path out = test::scratchPath("ejecta_conversion_outputs");
  fs::remove_all(out);
  const auto r =
      test::runCli({"run", test::sourceDir() + "/inputs/verification/charge_conversion.toml",
                    "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream g(out / "glstat.csv");
  std::string header, line, last;
  std::getline(g, header);
  const auto names = test::csvFields(header);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  ASSERT_LT(column("converted_elements"), names.size()) << header;
  while (std::getline(g, line)) last = line;
  const auto row = test::csvFields(last);
  EXPECT_EQ(row[column("converted_elements")], "108");  // 6 x 6 x 3 elements
  // What conversion handed on: the particles' kinetic energy at birth plus the conversion
  // loss is the elements' kinetic energy share, and the internal energy is all the elements'.
  EXPECT_GT(std::stod(row[column("converted_internal_energy [J]")]), 0.0);
  EXPECT_GE(std::stod(row[column("converted_kinetic_energy [J]")]), 0.0);
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  EXPECT_NE(ss.str().find("\"converted_elements\": 108"), std::string::npos);
  EXPECT_EQ(ss.str().find("\"conversion_energy_J\": 0.0"), std::string::npos);
  fs::remove_all(out);
}

// A gauge in a converting element (issue 17) follows the particle its material became at the
// tracer: the nearest of its element's new particles when it converts (nq = 1: the element's
// own particle, at its centre), and from then on that particle's state, found by its id
// through the re-sorts.
TEST(Conversion, GaugeFollowsTheParticleItsElementBecame) {
  std::ifstream in(test::sourceDir() + "/inputs/verification/charge_conversion.toml");
  std::stringstream deck;
  deck << in.rdbuf()
       << "\n[[gauge]]\nname = \"in_charge\"\npart = \"charge\"\n"
          "point = [\"1.2 mm\", \"-0.7 mm\", \"-2.6 mm\"]\n";
  const scene::Scene s = test::sceneFromString(deck.str());
  ASSERT_EQ(s.gauges.size(), 1u);
  auto solver = test::makeTestSolver(s);
  // The element: cells of 2 mm from (-6, -6, -6) mm, so (3, 2, 1); its centre (1, -1, -3) mm.
  const Real centre[3] = {1e-3, -1e-3, -3e-3};
  EXPECT_EQ(solver->gaugeParticles()[0], -1);
  while (solver->gaugeParticles()[0] < 0 && solver->time() < s.run.end_time) solver->step();
  ASSERT_GE(solver->gaugeParticles()[0], 0) << "the charge converts at 4 us";
  const std::int64_t id = solver->gaugeParticles()[0];
  auto find = [&]() {
    const auto gid = hostRead(solver->particles().globalId());
    for (Index i = 0; i < solver->particles().size(); ++i)
      if (gid[i] == id) return i;
    return Index(-1);
  };
  {
    // Right after the conversion pass the particle is its parent's: of every element's centre
    // (from the nodes as the slab has expanded by 4 us), the gauge element's is the nearest.
    const Index i = find();
    ASSERT_GE(i, 0);
    const auto x = hostRead(solver->particles().position());
    const auto xn = hostRead(solver->nodes().position());
    Index nearest = -1;
    Real best = 1e300;
    for (Index e = 0; e < s.mesh.elementCount(); ++e) {
      Real c[3] = {0, 0, 0}, d2 = 0;
      for (int I = 0; I < 8; ++I)
        for (int a = 0; a < 3; ++a) c[a] += 0.125 * xn[3 * s.mesh.conn[8 * e + I] + a];
      for (int a = 0; a < 3; ++a) d2 += (c[a] - x[3 * i + a]) * (c[a] - x[3 * i + a]);
      if (d2 < best) best = d2, nearest = e;
    }
    EXPECT_EQ(nearest, s.gauges[0].element);
    // ... which is the cell (3, 2, 1) of the 2 mm grid, centred at (1, -1, -3) mm at t = 0.
    Real c0[3] = {0, 0, 0};
    for (int I = 0; I < 8; ++I)
      for (int a = 0; a < 3; ++a)
        c0[a] += 0.125 * s.mesh.x[3 * s.mesh.conn[8 * s.gauges[0].element + I] + a];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c0[a], centre[a], 1e-12) << a;
  }
  test::runToEnd(*solver);
  const auto samples = io::gaugeSamples(s, solver->state(), solver->gaugeParticles());
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].status, fem::kConverted);
  EXPECT_EQ(samples[0].particle, id);
  const Index i = find();
  ASSERT_GE(i, 0);
  const auto x = hostRead(solver->particles().position());
  const auto sigma = hostRead(solver->particles().stress());
  for (int a = 0; a < 3; ++a) EXPECT_EQ(samples[0].x[a], x[3 * i + a]) << a;
  for (int c = 0; c < 6; ++c) EXPECT_EQ(samples[0].stress[c], sigma[6 * i + c]) << c;
  EXPECT_EQ(samples[0].density, hostRead(solver->particles().density())[i]);
}

}  // namespace
}  // namespace ejecta
