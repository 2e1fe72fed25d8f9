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

/// W(r, h) and (dW/dr) / r from r, 1/h and 1/r, the form the pair loops use
/// (grad W = (dW/dr / r) d); zero for r >= 2h. Both pieces of the cubic spline are evaluated
/// and one is selected, without a jump, so that the pair loops vectorise over the pairs. 1/r
/// enters only the outer piece (the caller passes it: it knows when r may be 0).
EJ_FORCEINLINE Real kernelValueGradInv(KernelKind k, Real r, Real inv_h, Real inv_r,
                                       Real& dwdr_over_r) {
  const Real q = r * inv_h;
  const Real ih3 = inv_h * inv_h * inv_h;
  if (k == KernelKind::WendlandC2) {
    // W = 21 / (16 pi h^3) (1 - q/2)^4 (2 q + 1).
    const Real s = 21.0 / (16.0 * kPi) * ih3;
    const Real t0 = 1.0 - 0.5 * q;
    const Real t = t0 > 0.0 ? t0 : 0.0;
    const Real t3 = t * t * t;
    dwdr_over_r = s * (-5.0) * t3 * inv_h * inv_h;
    return s * t3 * t * (2.0 * q + 1.0);
  }
  // W = 1/(pi h^3) {1 - 3/2 q^2 + 3/4 q^3 (q < 1); 1/4 (2 - q)^3 (1 <= q < 2)}.
  const Real s = ih3 / kPi;
  const Real t0 = 2.0 - q;
  const Real t = t0 > 0.0 ? t0 : 0.0;
  const Real w_in = s * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  const Real g_in = s * (-3.0 + 2.25 * q) * inv_h * inv_h;
  const Real w_out = s * 0.25 * t * t * t;
  const Real g_out = s * (-0.75 * t * t) * inv_h * inv_r;
  const bool inner = q < 1.0;
  dwdr_over_r = inner ? g_in : g_out;
  return inner ? w_in : w_out;
}

/// W(r, h) and dW/dr; zero for r >= 2h.
EJ_INLINE Real kernelValue(KernelKind k, Real r, Real h, Real& dwdr) {
  Real dw_r;
  const Real w = kernelValueGradInv(k, r, 1.0 / h, r > 0.0 ? 1.0 / r : 0.0, dw_r);
  dwdr = dw_r * r;
  return w;
}

}  // namespace ejecta::sph
