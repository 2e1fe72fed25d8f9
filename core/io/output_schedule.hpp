/// \file
/// When a periodic output is due: every `interval` seconds of simulated time, and at most once
/// per cycle (the final write skips a cycle already written).
#pragma once

#include <cstdint>

#include "backends/types.hpp"

namespace ejecta::io {

class OutputSchedule {
 public:
  /// First output time after t (a restart continues the series past its time).
  OutputSchedule(Real interval, Real t) : interval_(interval), next_(interval) { advancePast(t); }
  bool due(Real t) const { return t >= next_ * (1 - 1e-12); }
  /// Moves the next time beyond t.
  void advancePast(Real t) {
    while (next_ <= t * (1 + 1e-12)) next_ += interval_;
  }
  void written(std::int64_t cycle) { last_cycle_ = cycle; }
  bool writtenAt(std::int64_t cycle) const { return last_cycle_ == cycle; }

 private:
  Real interval_, next_;
  std::int64_t last_cycle_ = -1;
};

}  // namespace ejecta::io
