/// \file
/// J2 radial return with an arbitrary monotone yield function, safeguarded Newton iteration.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::materials {

/// Result of a return mapping: plastic strain increment and the final yield stress.
struct ReturnResult {
  Real d_eps_p;
  Real sigma_y;
};

/// Maps the trial stress back to the von Mises surface sigma_eq = sigma_y(eps_p + d_eps_p).
/// Solves r(d) = sigma_eq_trial - 3 G d - sigma_y(eps_p + d) = 0 for d >= 0 by Newton steps kept
/// inside a bracket [lo, hi] (bisection when a step leaves it), so curves with an infinite
/// initial slope (Johnson-Cook with n < 1) converge. yield(ep, slope) returns sigma_y(ep) and
/// writes d sigma_y / d ep. The deviatoric trial stress is scaled radially on return.
template <class Yield>
EJ_INLINE ReturnResult radialReturn(math::Sym& sigma, Real eps_p, Real G, const Yield& yield) {
  const math::Sym s = math::deviator(sigma);
  const Real seq = math::vonMisesOfDeviator(s);
  Real slope = 0.0;
  const Real sy0 = yield(eps_p, slope);
  if (seq <= sy0) return {0.0, sy0};
  Real lo = 0.0, hi = (seq - sy0) / (3.0 * G);  // r(lo) > 0, r(hi) <= 0 for hardening >= 0
  Real d = hi * 3.0 * G / (3.0 * G + (slope > 0.0 && std::isfinite(slope) ? slope : 0.0));
  Real sy = sy0;
  for (int it = 0; it < 40; ++it) {
    sy = yield(eps_p + d, slope);
    const Real r = seq - 3.0 * G * d - sy;
    if (r > 0.0)
      lo = d;
    else
      hi = d;
    if (std::fabs(r) <= 1e-12 * seq || hi - lo <= 1e-15 * (hi > 1.0 ? hi : 1.0)) break;
    const Real dn = d + r / (3.0 * G + slope);
    d = (dn > lo && dn < hi && std::isfinite(dn)) ? dn : 0.5 * (lo + hi);
  }
  sy = yield(eps_p + d, slope);
  const Real factor = sy / seq;
  const Real p = math::trace(sigma) / 3.0;
  for (int k = 0; k < 3; ++k) sigma.c[k] = s.c[k] * factor + p;
  for (int k = 3; k < 6; ++k) sigma.c[k] = s.c[k] * factor;
  return {d, sy};
}

}  // namespace ejecta::materials
