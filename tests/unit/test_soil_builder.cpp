/// \file
/// Three-spring soil builder at its limits: the dry soil reproduces the Sjoebo curve (exactly at
/// the reference's own density, rescaled by air-void fraction at others), the saturated soil has
/// the series water-grain modulus once voids are closed, the curves stiffen monotonically with
/// moisture, and the strength plateau falls with saturation.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/scene/three_spring_soil.hpp"

namespace ejecta::scene {
namespace {

// Sjoebo sand (VALIDATION.md section 2) [seen]: density and pressure of the compaction curve.
const double kRho[] = {1674.0, 1739.5, 1873.8, 1997.0, 2143.8,
                       2250.0, 2380.0, 2485.0, 2585.0, 2671.3};
const double kP[] = {0.0,     4.577e6, 14.98e6, 29.15e6, 59.18e6,
                     98.10e6, 179.4e6, 289.4e6, 450.2e6, 650.7e6};
constexpr int kSub = 4;  // builder sub-points per reference segment

/// Loading pressure of a built soil at volumetric strain eps (linear in the table, as the EOS).
double pressureAt(const ThreeSpringSoil& s, double eps) {
  for (std::size_t k = 0; k + 1 < s.strain.size(); ++k)
    if (eps >= s.strain[k + 1])
      return s.pressure[k] + (s.pressure[k + 1] - s.pressure[k]) * (eps - s.strain[k]) /
                                 (s.strain[k + 1] - s.strain[k]);
  return s.pressure.back();
}

TEST(ThreeSpringSoil, DryLimitAtTheReferenceDensityIsTheSjoboCurve) {
  ThreeSpringInput in;
  in.dry_density = 1674.0;
  in.grain_density = 2641.0;
  in.moisture = 0.0;
  const ThreeSpringSoil s = buildThreeSpringSoil(in);
  for (int k = 0; k < 10; ++k) {
    const double eps = std::log(1674.0 / kRho[k]);
    EXPECT_NEAR(s.pressure[kSub * k], kP[k], 1e-9 * 650.7e6) << k;
    // 1e-5: the reference's last point sits on the fully compacted line to its four digits.
    EXPECT_NEAR(s.strain[kSub * k], eps, 1e-5) << k;
  }
}

TEST(ThreeSpringSoil, DryLimitRescalesTheCurveByAirVoidFraction) {
  // At another density, the pressure that closes a fraction xi of the air voids is the
  // reference's: V/V0 - (grain volume at p) = a0 (1 - xi).
  const SkeletonCurve& ref = sjoboSkeleton();
  for (double rho_d : {1450.0, 1600.0, 1800.0}) {
    ThreeSpringInput in;
    in.dry_density = rho_d;
    const ThreeSpringSoil s = buildThreeSpringSoil(in);
    EXPECT_NEAR(s.air_fraction, 1.0 - rho_d / 2650.0, 1e-15);
    for (std::size_t k = 0; k < ref.xi.size(); ++k) {
      const double p = s.pressure[kSub * k];
      EXPECT_EQ(p, ref.pressure[k]);
      const double air = std::exp(s.strain[kSub * k]) - s.grain_fraction * grainVolume(p, 2650.0);
      EXPECT_NEAR(air, s.air_fraction * (1.0 - ref.xi[k]), 1e-12) << rho_d << " " << k;
    }
  }
}

TEST(ThreeSpringSoil, SaturatedLimitHasTheSeriesWaterGrainModulus) {
  ThreeSpringInput in;
  in.dry_density = 1600.0;
  in.saturated = true;
  const ThreeSpringSoil s = buildThreeSpringSoil(in);
  EXPECT_NEAR(s.saturation, 1.0, 1e-15);
  EXPECT_NEAR(s.air_fraction, 0.0, 1e-15);
  EXPECT_NEAR(s.bulk_density, 1600.0 + 1000.0 * (1.0 - 1600.0 / 2650.0), 1e-9);
  // Series (Reuss / Wood) modulus of the phases at p = 0: water rho C^2 = 2.25 GPa, grains
  // rho_g c_s^2 (VALIDATION.md sections 2 and 4).
  const double n = 1.0 - 1600.0 / 2650.0;
  const double Kw = 1000.0 * 1500.0 * 1500.0, Kg = 2650.0 * 4636.0 * 4636.0;
  const double K_series = 1.0 / (n / Kw + (1.0 - n) / Kg);
  EXPECT_NEAR(s.mixture_modulus / K_series, 1.0, 1e-12);
  // The built curve's first secant and its unloading modulus at p = 0: within 1 % (the first
  // sub-segment reaches 1.1 MPa, where the water Hugoniot has stiffened by ~0.2 %).
  const double secant = s.pressure[1] / (s.strain[0] - s.strain[1]);
  EXPECT_NEAR(secant / K_series, 1.0, 0.01);
  EXPECT_NEAR(s.bulk[0] / K_series, 1.0, 0.01);
  EXPECT_EQ(s.closure_strain, 0.0);
}

TEST(ThreeSpringSoil, MoistureStiffensTheCurveAndLowersThePlateau) {
  double prev_p = -1, prev_plateau = 1e300;
  for (double w : {0.0, 0.05, 0.10, 0.15, 0.20, 0.25}) {
    ThreeSpringInput in;
    in.dry_density = 1500.0;
    in.moisture = w;
    const ThreeSpringSoil s = buildThreeSpringSoil(in);
    const double p = pressureAt(s, -0.1);
    EXPECT_GT(p, prev_p) << w;
    EXPECT_LT(s.plateau, prev_plateau) << w;
    EXPECT_NEAR(s.bulk_density, 1500.0 * (1.0 + w), 1e-9);
    prev_p = p;
    prev_plateau = s.plateau;
  }
}

TEST(ThreeSpringSoil, UnloadingIsNeverSofterThanLoading) {
  for (double w : {0.0, 0.1, 0.2}) {
    ThreeSpringInput in;
    in.dry_density = 1550.0;
    in.moisture = w;
    const ThreeSpringSoil s = buildThreeSpringSoil(in);
    for (std::size_t k = 0; k + 1 < s.strain.size(); ++k) {
      const double slope = (s.pressure[k + 1] - s.pressure[k]) / (s.strain[k] - s.strain[k + 1]);
      EXPECT_GE(s.bulk[k], slope * (1 - 1e-12)) << w << " " << k;
    }
  }
}

TEST(ThreeSpringSoil, ImpossibleSoilsAreRejected) {
  ThreeSpringInput in;
  in.dry_density = 1600.0;
  in.moisture = 0.3;  // saturation moisture is 0.2456
  EXPECT_THROW(buildThreeSpringSoil(in), std::invalid_argument);
  in.moisture = 0.0;
  in.dry_density = 2700.0;
  EXPECT_THROW(buildThreeSpringSoil(in), std::invalid_argument);
}

}  // namespace
}  // namespace ejecta::scene
