/// \file
/// J2 elastic-plastic material with piecewise-linear isotropic hardening and optional
/// Cowper-Symonds rate scaling (LS-DYNA MAT_024 analogue), device half.
#pragma once

#include <cmath>

#include "kernels/materials/radial_return.hpp"
#include "kernels/materials/strain_increment.hpp"
#include "kernels/materials/table.hpp"

namespace ejecta::materials {

/// Yield stress vs equivalent plastic strain: a Table with Extend::Slope (linear between
/// points, the last segment extrapolated).
using HardeningCurve = Table;

struct J2PlasticModel {
  static constexpr int kHistory = 0;
  Real K;
  Real G;
  HardeningCurve curve;
  Real cs_C;  ///< Cowper-Symonds C (1/s); 0 disables rate scaling
  Real cs_p;  ///< Cowper-Symonds exponent p

  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    mp.sigma = elasticTrialStress(mp.sigma, inc, K, G);
    Real rate_factor = 1.0;
    if (cs_C > 0.0) rate_factor += std::pow(effectiveStrainRate(inc.D) / cs_C, 1.0 / cs_p);
    const HardeningCurve& c = curve;
    auto yield = [&c, rate_factor](Real ep, Real& slope) {
      const Real s = c.eval(ep, slope);
      slope *= rate_factor;
      return s * rate_factor;
    };
    mp.eps_p += radialReturn(mp.sigma, mp.eps_p, G, yield).d_eps_p;
    return elasticSoundSpeed(K, G, inc.rho);
  }
};

}  // namespace ejecta::materials
