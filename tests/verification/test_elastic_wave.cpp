/// \file
/// Elastic wave in a laterally confined bar (uniaxial strain): the front, driven by a
/// prescribed end velocity, travels at the P-wave speed sqrt((lambda + 2G) / rho).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// A 1 m steel bar of 5 mm cells, held laterally (uniaxial strain), after a [run] table.
const std::string kBar = R"([[material]]
name = "steel"
model = "elastic"
density = "7850 kg/m^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3
[[part]]
name = "bar"
material = "steel"
[[mesh]]
generator = "box"
part = "bar"
min = [0, 0, 0]
max = ["5 mm", "5 mm", "1 m"]
cells = [1, 1, 200]
[[node_set]]
name = "everything"
all = true
[[boundary]]
node_set = "everything"
fix = ["x", "y"]
)";

const std::string kDeck = "[run]\nend_time = \"130 us\"\n" + kBar + R"([[node_set]]
name = "driven_end"
plane = { axis = "z", at = "0 m" }
[[boundary]]
node_set = "driven_end"
velocity = { z = "1 m/s" }
)";

/// Time at which v_z of the node nearest z first reaches half the driven velocity, linearly
/// interpolated between cycles.
struct Station {
  Index node = -1;
  Real crossing = -1;
  Real v_prev = 0, t_prev = 0;
};

TEST(ElasticWave, ConfinedBarFrontSpeedIsThePWaveSpeed) {
  const scene::Scene s = test::sceneFromString(kDeck);
  auto solver = test::makeTestSolver(s);
  const Real E = 200e9, nu = 0.3, rho = 7850;
  const Real lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  const Real c = std::sqrt((lambda + 2 * G) / rho);
  Station st[2];
  const Real z_st[2] = {0.3, 0.7};
  const auto& x = solver->nodes().position();
  for (int k = 0; k < 2; ++k)
    for (Index n = 0; n < solver->nodes().size(); ++n)
      if (std::fabs(x[3 * n + 2] - z_st[k]) < 1e-6 && x[3 * n] < 1e-9 && x[3 * n + 1] < 1e-9)
        st[k].node = n;
  ASSERT_GE(st[0].node, 0);
  ASSERT_GE(st[1].node, 0);
  while (!solver->done()) {
    solver->step();
    for (auto& p : st) {
      const Real vz = solver->nodes().velocity()[3 * p.node + 2];
      if (p.crossing < 0 && vz >= 0.5) {
        p.crossing = p.t_prev + (0.5 - p.v_prev) / (vz - p.v_prev) * (solver->time() - p.t_prev);
      }
      p.v_prev = vz;
      p.t_prev = solver->time();
    }
  }
  ASSERT_GT(st[0].crossing, 0);
  ASSERT_GT(st[1].crossing, 0);
  const Real speed = (z_st[1] - z_st[0]) / (st[1].crossing - st[0].crossing);
  RecordProperty("measured_speed", std::to_string(speed));
  RecordProperty("theory_speed", std::to_string(c));
  EXPECT_NEAR(speed / c, 1.0, 0.01) << "front " << speed << " m/s, theory " << c << " m/s";
}

/// A slab of the confined bar kicked to 1 m/s (z in [0.4, 0.6] m) sends a P pulse each way;
/// with `ends` the two end faces are Lysmer non-reflecting boundaries (or, empty, free).
std::string pulseDeck(const std::string& ends) {
  return "[run]\nend_time = \"200 us\"\n" + kBar + R"([[node_set]]
name = "slab"
box = { min = ["-1 mm", "-1 mm", "0.4 m"], max = ["6 mm", "6 mm", "0.6 m"] }
[[node_set]]
name = "ends"
box = { min = ["-1 mm", "-1 mm", "-1 mm"], max = ["6 mm", "6 mm", "1 mm"] }
[[node_set]]
name = "top"
box = { min = ["-1 mm", "-1 mm", "999 mm"], max = ["6 mm", "6 mm", "1001 mm"] }
[[initial_velocity]]
node_set = "slab"
velocity = [0, 0, "1 m/s"]
)" + ends;
}

/// Energy stored in the bar (kinetic + internal) when both pulses have had time to leave it
/// (the rear of the downward pulse reaches z = 0 after 0.6 m / c = 102 us; 200 us leaves room
/// for the dispersed tail), over the kick's energy; and the energy ratio (the dashpots' work is
/// external work, so the balance stays closed).
struct Left {
  Real stored, ratio;
};
Left energyLeft(const std::string& ends) {
  const scene::Scene s = test::sceneFromString(pulseDeck(ends));
  auto solver = test::makeTestSolver(s);
  const auto e0 = solver->energies();
  const Real initial = e0.kinetic + e0.internal;
  test::runToEnd(*solver);
  const auto e = solver->energies();
  std::printf("  kinetic %.3e, internal %.3e, bulk viscosity %.3e, external work %.3e of %.3e J\n",
              e.kinetic, e.internal, e.viscous, e.external_work, initial);
  return {(e.kinetic + e.internal) / initial, e.ratio};
}

// Lysmer-Kuhlemeyer dashpots (rho c_p on the normal velocity) on both ends of the confined bar
// absorb the plane P pulses: what is left stored is the reflected part. Issue 16 asks for < 5 %;
// measured 3.2e-8 (the step-shaped pulse loses 4.1 % of its energy to bulk viscosity on the way,
// dissipated, not reflected). Free ends keep it (93 %, the rest in bulk viscosity): the control.
TEST(ElasticWave, NonReflectingEndsAbsorbAPlanePWave) {
  const Left absorbed = energyLeft(
      "[[boundary]]\nnode_set = \"ends\"\nnon_reflecting = true\n"
      "[[boundary]]\nnode_set = \"top\"\nnon_reflecting = true\n");
  const Left free_ends = energyLeft("");
  std::printf("stored energy left after the pulses: %.3e with non-reflecting ends, %.3f free\n",
              absorbed.stored, free_ends.stored);
  EXPECT_LT(absorbed.stored, 0.05);
  EXPECT_NEAR(absorbed.ratio, 1.0, 1e-3);  // the energy left through the boundary is booked
  EXPECT_GT(free_ends.stored, 0.85);
}

// A conforming interface between two parts is inside the domain, not on its boundary (the faces
// where a charge meets its bed). Regression: the full-scale land mine deck's non-reflecting set
// (every soil node below the surface) put dashpots on the charge's cavity and took 3.4 MJ of
// its 14 MJ by 41 us. The bar is split into two parts at z = 0.8 m (the same material) and
// only the interface's nodes are made non-reflecting: the pulses must cross and come back as
// in the one-part bar with free ends, to round-off (the control: the same split bar).
TEST(ElasticWave, NonReflectingSetSkipsAnInterfaceBetweenParts) {
  const std::string deck = pulseDeck(R"([[node_set]]
name = "interface"
box = { min = ["-1 mm", "-1 mm", "799 mm"], max = ["6 mm", "6 mm", "801 mm"] }
[[boundary]]
node_set = "interface"
non_reflecting = true
)");
  scene::Scene split = test::sceneFromString(deck);
  ASSERT_EQ(split.parts.size(), 1u);
  split.parts.push_back(split.parts[0]);
  split.parts[1].name = "upper";
  Index moved = 0;
  for (Index e = 0; e < split.mesh.elementCount(); ++e) {
    Real zc = 0;
    for (int k = 0; k < 8; ++k) zc += 0.125 * split.mesh.x[3 * split.mesh.conn[8 * e + k] + 2];
    if (zc > 0.8) split.mesh.part[e] = 1, ++moved;
  }
  ASSERT_EQ(moved, 40);
  auto solver = test::makeTestSolver(split);
  const auto e0 = solver->energies();
  test::runToEnd(*solver);
  const auto e = solver->energies();
  const Real stored = (e.kinetic + e.internal) / (e0.kinetic + e0.internal);
  const Left free_ends = energyLeft("");
  std::printf(
      "split bar, interface set non-reflecting: %.6f stored, external work %.3e J; one "
      "part, free ends: %.6f\n",
      stored, e.external_work, free_ends.stored);
  // No dashpot did work (the one-part free bar books 2e-18 J of round-off at its fixed sides).
  EXPECT_LT(std::fabs(e.external_work), 1e-12 * (e0.kinetic + e0.internal));
  EXPECT_NEAR(stored, free_ends.stored, 1e-12);
}

}  // namespace
}  // namespace ejecta
