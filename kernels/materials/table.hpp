/// \file
/// Fixed-capacity piecewise-linear table y(x), device-safe (a POD copied into kernels).
#pragma once

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta::materials {

/// y(x) linear between points, x strictly increasing. Outside [x_0, x_{n-1}] the table either
/// holds the end value (Extend::Hold) or continues the end segment's slope (Extend::Slope).
struct Table {
  static constexpr int kMaxPoints = 48;
  enum class Extend : int { Hold, Slope };
  int n;
  Extend extend;
  Real x[kMaxPoints];
  Real y[kMaxPoints];

  /// Value at v; writes dy/dx (0 where the table holds its end value).
  EJ_HD Real eval(Real v, Real& slope) const {
    if (n == 1) {
      slope = 0.0;
      return y[0];
    }
    if (extend == Extend::Hold && (v <= x[0] || v >= x[n - 1])) {
      slope = 0.0;
      return v <= x[0] ? y[0] : y[n - 1];
    }
    int k = 0;
    while (k < n - 2 && v > x[k + 1]) ++k;
    slope = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
    return y[k] + slope * (v - x[k]);
  }
  EJ_HD Real eval(Real v) const {
    Real s;
    return eval(v, s);
  }
};

}  // namespace ejecta::materials
