/// \file
/// Unit parser: SI conversion of deck strings, dimension bookkeeping, and rejected input.
#include <gtest/gtest.h>

#include <cmath>

#include "core/io/units.hpp"

namespace ejecta::units {
namespace {

double si(const char* text, Dimension expect) {
  std::string err;
  auto q = parseQuantity(text, &err);
  EXPECT_TRUE(q.has_value()) << text << ": " << err;
  if (!q) return NAN;
  EXPECT_EQ(q->dim, expect) << text << " has " << describe(q->dim);
  return q->value;
}

TEST(Units, ConvertsDeckQuantitiesToSI) {
  // A few ulps: each conversion is a product of a few decimal scales, each rounded once.
  EXPECT_NEAR(si("23.47 mm", dim::Length), 0.02347, 1e-16);
  EXPECT_NEAR(si("8.96 g/cm^3", dim::Density), 8960.0, 1e-10);
  EXPECT_NEAR(si("210 m/s", dim::Velocity), 210.0, 1e-13);
  EXPECT_NEAR(si("-210 m/s", dim::Velocity), -210.0, 1e-13);
  EXPECT_NEAR(si("124 GPa", dim::Pressure), 124e9, 1e-3);
  EXPECT_NEAR(si("383 J/(kg K)", dim::SpecificHeat), 383.0, 1e-12);
  EXPECT_NEAR(si("80 us", dim::Time), 80e-6, 1e-19);
  EXPECT_NEAR(si("80 \xC2\xB5s", dim::Time), 80e-6, 1e-19);
  EXPECT_NEAR(si("5 ms", dim::Time), 5e-3, 1e-17);
  EXPECT_NEAR(si("1356 K", dim::Temperature), 1356.0, 0);
  EXPECT_NEAR(si("1 /s", dim::Rate), 1.0, 0);
  EXPECT_NEAR(si("1e3 1/s", dim::Rate), 1000.0, 0);
  EXPECT_NEAR(si("9.81 m/s^2", dim::Acceleration), 9.81, 1e-15);
  EXPECT_NEAR(si("1.6 g/cm^3", dim::Density), 1600.0, 1e-10);
  EXPECT_NEAR(si("2 kg*m/s^2", dim::Force), 2.0, 0);
  EXPECT_NEAR(si("7 kN", dim::Force), 7000.0, 0);
  EXPECT_NEAR(si("8.193 mm/us", dim::Velocity), 8193.0, 1e-9);
  EXPECT_NEAR(si("1 in", dim::Length), 0.0254, 0);
  EXPECT_NEAR(si("0.34", dim::None), 0.34, 0);
}

TEST(Units, RejectsUnknownAndMalformedUnits) {
  for (const char* bad :
       {"10 furlongs", "mm", "10 m^", "10 (m", "10 m//s", "10 degC", "abc", "1e999 m"}) {
    std::string err;
    EXPECT_FALSE(parseQuantity(bad, &err).has_value()) << bad;
    EXPECT_FALSE(err.empty()) << bad;
  }
}

TEST(Units, DescribesDimensions) {
  EXPECT_EQ(describe(dim::Length), "length (m)");
  EXPECT_EQ(describe(dim::Pressure), "pressure or stress (Pa)");
}

}  // namespace
}  // namespace ejecta::units
