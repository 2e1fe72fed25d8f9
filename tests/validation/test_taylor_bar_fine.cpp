/// \file
/// Slow tier: the 210 m/s Taylor bar on a mesh refined 2x in each direction must land closer
/// to the measured 15.091 mm than the default mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/support/taylor_bar.hpp"

namespace ejecta {
namespace {

Real finalLength(int radial, int axial) {
  return test::runTaylorBar({"mesh.0.cells.radial=" + std::to_string(radial),
                             "mesh.0.cells.axial=" + std::to_string(axial)})
      .final_length;
}

TEST(TaylorBarFine, RefinementMovesTowardsTheMeasurement) {
  const Real measured = 15.091e-3;
  const Real coarse = finalLength(6, 40);
  const Real fine = finalLength(12, 80);
  RecordProperty("coarse_mm", std::to_string(coarse * 1e3));
  RecordProperty("fine_mm", std::to_string(fine * 1e3));
  EXPECT_LT(std::fabs(fine - measured), std::fabs(coarse - measured))
      << "coarse " << coarse * 1e3 << " mm, fine " << fine * 1e3 << " mm";
  EXPECT_NEAR(fine / measured, 1.0, 0.04);
}

}  // namespace
}  // namespace ejecta
