/// \file
/// SPH smoothing kernels in 3-D with support 2h: the cubic B-spline (Monaghan & Lattanzio 1985)
/// and the Wendland C2 (Wendland 1995), each with its radial derivative.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta::sph {

enum class KernelKind : int { CubicSpline = 0, WendlandC2 = 1 };

inline constexpr Real kPi = 3.14159265358979323846;

/// W(r, h) and (dW/dr) / r from r and 1/h, the form the pair loops use (grad W = (dW/dr / r) d):
/// the inner branch of the cubic spline and the Wendland C2 need no division.
EJ_INLINE Real kernelValueGradInv(KernelKind k, Real r, Real inv_h, Real& dwdr_over_r) {
  const Real q = r * inv_h;
  const Real ih3 = inv_h * inv_h * inv_h;
  if (q >= 2.0) {
    dwdr_over_r = 0.0;
    return 0.0;
  }
  if (k == KernelKind::WendlandC2) {
    // W = 21 / (16 pi h^3) (1 - q/2)^4 (2 q + 1).
    const Real s = 21.0 / (16.0 * kPi) * ih3;
    const Real t = 1.0 - 0.5 * q;
    const Real t3 = t * t * t;
    dwdr_over_r = s * (-5.0) * t3 * inv_h * inv_h;
    return s * t3 * t * (2.0 * q + 1.0);
  }
  // W = 1/(pi h^3) {1 - 3/2 q^2 + 3/4 q^3 (q < 1); 1/4 (2 - q)^3 (1 <= q < 2)}.
  const Real s = ih3 / kPi;
  if (q < 1.0) {
    dwdr_over_r = s * (-3.0 + 2.25 * q) * inv_h * inv_h;
    return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  }
  const Real t = 2.0 - q;
  dwdr_over_r = s * (-0.75 * t * t) * inv_h / r;
  return s * 0.25 * t * t * t;
}

/// W(r, h) and dW/dr; zero for r >= 2h.
EJ_INLINE Real kernelValue(KernelKind k, Real r, Real h, Real& dwdr) {
  Real dw_r;
  const Real w = kernelValueGradInv(k, r, 1.0 / h, dw_r);
  dwdr = dw_r * r;
  return w;
}

}  // namespace ejecta::sph
