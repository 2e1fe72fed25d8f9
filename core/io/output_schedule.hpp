/// \file
/// When a periodic output is due: every `interval` seconds of simulated time, and at most once
/// per cycle (the final write skips a cycle already written).
#pragma once

#include <cmath>
#include <cstdint>

#include "backends/types.hpp"

namespace ejecta::io {

class OutputSchedule {
 public:
  /// First output time after t (a restart continues the series past its time).
  OutputSchedule(Real interval, Real t) : interval_(interval), next_(interval) { advancePast(t); }
  bool due(Real t) const { return t >= next_ * (1 - 1e-12); }
  /// Moves the next time beyond t by whole intervals, added one by one (the times a restarted
  /// series takes are the uninterrupted run's); bounded: more than a million intervals behind
  /// go in one multiple, and an interval below the resolution of t ends on the first time past t.
  void advancePast(Real t) {
    const Real limit = t * (1 + 1e-12);
    if (next_ > limit) return;
    const Real behind = std::floor((limit - next_) / interval_);
    if (behind > 1e6) next_ += (behind - 1.0) * interval_;
    for (int k = 0; k < 1000000 + 2 && next_ <= limit; ++k) next_ += interval_;
    if (next_ <= limit) next_ = limit * (1 + 1e-12);  // not due again at t
  }
  void written(std::int64_t cycle) { last_cycle_ = cycle; }
  bool writtenAt(std::int64_t cycle) const { return last_cycle_ == cycle; }

 private:
  Real interval_, next_;
  std::int64_t last_cycle_ = -1;
};

}  // namespace ejecta::io
