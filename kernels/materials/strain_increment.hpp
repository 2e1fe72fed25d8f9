/// \file
/// What a material update receives (one integration point, one step) and common helpers.
#pragma once

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::materials {

/// Rate of deformation D and spin W (1/s) over the step dt (s), at current density rho.
struct StrainIncrement {
  math::Sym D;
  math::Skew W;
  Real dt;
  Real rho;
};

/// Material point state updated in place: Cauchy stress (Pa, tension positive), equivalent
/// plastic strain, and the model's history variables.
struct MaterialPoint {
  math::Sym sigma;
  Real eps_p;
  Real* history;
};

/// Objective (Jaumann) rotation of the stress followed by the isotropic elastic increment:
/// sigma + dt (W sigma - sigma W) + dt (K tr(D) I + 2 G dev(D)).
EJ_INLINE math::Sym elasticTrialStress(const math::Sym& sigma, const StrainIncrement& inc, Real K,
                                       Real G) {
  math::Sym s = math::add(sigma, math::jaumannIncrement(sigma, inc.W, inc.dt));
  const Real trD = math::trace(inc.D);
  const Real lam_dt = (K - 2.0 * G / 3.0) * trD * inc.dt;
  const Real two_g_dt = 2.0 * G * inc.dt;
  for (int k = 0; k < 3; ++k) s.c[k] += lam_dt + two_g_dt * inc.D.c[k];
  for (int k = 3; k < 6; ++k) s.c[k] += two_g_dt * inc.D.c[k];
  return s;
}

/// Effective deviatoric strain rate sqrt(2/3 D':D') (1/s).
EJ_INLINE Real effectiveStrainRate(const math::Sym& D) {
  const math::Sym d = math::deviator(D);
  return std::sqrt(2.0 / 3.0 * math::ddot(d, d));
}

/// Longitudinal (P-wave) sound speed sqrt((K + 4G/3) / rho).
EJ_INLINE Real elasticSoundSpeed(Real K, Real G, Real rho) {
  return std::sqrt((K + 4.0 * G / 3.0) / rho);
}

}  // namespace ejecta::materials
