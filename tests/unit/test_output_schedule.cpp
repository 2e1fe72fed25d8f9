/// \file
/// Output schedules: sample times advance by whole intervals; advancePast always ends, past t,
/// even for an interval below the floating-point resolution of t (it used to loop forever) or
/// far behind t (a restart late in a long run).
#include <gtest/gtest.h>

#include "core/io/output_schedule.hpp"

namespace ejecta {
namespace {

TEST(OutputSchedule, DueAtWholeIntervals) {
  io::OutputSchedule s(0.1, 0.0);
  EXPECT_FALSE(s.due(0.05));
  EXPECT_TRUE(s.due(0.1));
  s.advancePast(0.1);
  EXPECT_FALSE(s.due(0.15));
  EXPECT_TRUE(s.due(0.2 + 1e-15));
  s.advancePast(0.35);  // several intervals in one step: the next one after t
  EXPECT_FALSE(s.due(0.39));
  EXPECT_TRUE(s.due(0.4));
}

TEST(OutputSchedule, IntervalBelowTheResolutionOfTimeEnds) {
  io::OutputSchedule s(1e-30, 1e-6);  // 1e24 intervals behind, each below the ulp of 1e-6
  EXPECT_FALSE(s.due(1e-6));
  s.advancePast(2e-6);
  EXPECT_FALSE(s.due(2e-6));
}

TEST(OutputSchedule, FarBehindGoesInOneMultiple) {
  io::OutputSchedule s(1e-9, 10.0);  // 1e10 intervals behind: a restart at t = 10 s
  EXPECT_FALSE(s.due(10.0));
  EXPECT_TRUE(s.due(10.0 + 2e-9));
}

}  // namespace
}  // namespace ejecta
