/// \file
/// Elastic wave in a laterally confined bar (uniaxial strain): the front, driven by a
/// prescribed end velocity, travels at the P-wave speed sqrt((lambda + 2G) / rho).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

const char* kDeck = R"([run]
end_time = "130 us"
[[material]]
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
[[node_set]]
name = "driven_end"
plane = { axis = "z", at = "0 m" }
[[boundary]]
node_set = "everything"
fix = ["x", "y"]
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

}  // namespace
}  // namespace ejecta
