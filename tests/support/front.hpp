/// \file
/// Wave-front arrival times for the 1-D column tests.
#pragma once

#include "backends/types.hpp"

namespace ejecta::test {

/// First time a sampled signal reaches a threshold, linearly interpolated between samples.
struct Crossing {
  Real threshold = 0;
  Real time = -1;  ///< < 0 until the signal has crossed
  Real v_prev = 0, t_prev = 0;

  void observe(Real v, Real t) {
    if (time < 0 && v >= threshold && t > t_prev)
      time = v > v_prev ? t_prev + (threshold - v_prev) / (v - v_prev) * (t - t_prev) : t;
    v_prev = v;
    t_prev = t;
  }
  bool crossed() const { return time >= 0; }
};

}  // namespace ejecta::test
