/// \file
/// Taylor bar impacts, OFHC copper (Johnson-Cook), against Wilkins & Guinan's measured final
/// lengths (../shared/VALIDATION.md §6) on the default mesh (6 radial x 40 axial cells).
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/support/taylor_bar.hpp"

namespace ejecta {
namespace {

Real finalLength(const std::string& speed) {
  const test::TaylorBarResult r = test::runTaylorBar(
      {"initial_velocity.0.velocity=[\"0 m/s\", \"0 m/s\", \"-" + speed + "\"]"});
  // The bar must have come to rest (kinetic energy below 1 % of the internal energy) and the
  // energy balance must hold: otherwise the final length is not a final length.
  EXPECT_LT(r.energies.kinetic, 0.01 * r.energies.internal) << speed;
  EXPECT_NEAR(r.energies.ratio, 1.0, 0.01) << speed;
  return r.final_length;
}

// 4 % is the acceptance band for a one-point hexahedron on this coarse mesh.
TEST(TaylorBar, Copper210MetresPerSecond) {
  const Real L = finalLength("210 m/s");
  RecordProperty("final_length_mm", std::to_string(L * 1e3));
  EXPECT_NEAR(L / 15.091e-3, 1.0, 0.04) << "final length " << L * 1e3 << " mm";
}

TEST(TaylorBar, Copper153MetresPerSecond) {
  const Real L = finalLength("153 m/s");
  RecordProperty("final_length_mm", std::to_string(L * 1e3));
  EXPECT_NEAR(L / 18.307e-3, 1.0, 0.04) << "final length " << L * 1e3 << " mm";
}

TEST(TaylorBar, Copper89MetresPerSecond) {
  const Real L = finalLength("89 m/s");
  RecordProperty("final_length_mm", std::to_string(L * 1e3));
  EXPECT_NEAR(L / 21.006e-3, 1.0, 0.04) << "final length " << L * 1e3 << " mm";
}

}  // namespace
}  // namespace ejecta
