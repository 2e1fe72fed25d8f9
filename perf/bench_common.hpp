/// \file
/// What the benchmark suites share: the minimum time per benchmark, which the CI perf tier
/// (perf/run-ci.sh) shortens through EJECTA_BENCH_MIN_TIME (seconds) so that the whole tier
/// runs in under two minutes; a hand run keeps each suite's own, longer time.
#pragma once

#include <cstdlib>

namespace ejecta::perf {

/// The suite's minimum time, unless EJECTA_BENCH_MIN_TIME gives another (> 0).
inline double minTime(double own) {
  if (const char* s = std::getenv("EJECTA_BENCH_MIN_TIME")) {
    const double t = std::atof(s);
    if (t > 0.0) return t;
  }
  return own;
}

}  // namespace ejecta::perf
