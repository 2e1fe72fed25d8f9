/// \file
/// What a material update receives (one integration point, one step) and common helpers.
#pragma once

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::materials {

/// Rate of deformation D and spin W (1/s) over the step dt (s), at current density rho.
/// vdt = V_mid dt / m (m^3 s / kg): the specific volume change of the step is tr(D) vdt, the
/// same volume change the element's energy bookkeeping uses. time is t^{n+1}; length is the
/// element's characteristic length V / A_max (the programmed burn spreads over it).
struct StrainIncrement {
  math::Sym D;
  math::Skew W;
  Real dt;
  Real rho;
  Real vdt;
  Real time;
  Real length;
};

/// Material point state updated in place: Cauchy stress (Pa, tension positive), equivalent
/// plastic strain, the model's history variables, and the specific internal energy e (J/kg).
/// Models with kUpdatesEnergy advance e themselves (their pressure depends on it); for the
/// others the element books the stress power.
struct MaterialPoint {
  math::Sym sigma;
  Real eps_p;
  Real* history;
  Real e;
};

/// The material point of entity i (element or particle) from its state arrays: stress (6 per
/// entity), equivalent plastic strain, history (stride per entity, none when 0), specific
/// internal energy. Elements and particles share it, so both hand the models the same point.
EJ_HD inline MaterialPoint loadMaterialPoint(const Real* stress, const Real* plastic_strain,
                                             Real* history, int history_stride, const Real* energy,
                                             Index i) {
  MaterialPoint mp;
  for (int k = 0; k < 6; ++k) mp.sigma.c[k] = stress[6 * i + k];
  mp.eps_p = plastic_strain[i];
  mp.history = history_stride > 0 ? &history[history_stride * i] : nullptr;
  mp.e = energy[i];
  return mp;
}

/// Stress and plastic strain of the updated point back to entity i (energy is booked by the
/// caller: elements and particles integrate it differently).
EJ_HD inline void storeMaterialPoint(const MaterialPoint& mp, Real* stress, Real* plastic_strain,
                                     Index i) {
  for (int k = 0; k < 6; ++k) stress[6 * i + k] = mp.sigma.c[k];
  plastic_strain[i] = mp.eps_p;
}

/// True for models that advance the internal energy in their update (equation-of-state models).
template <class M>
inline constexpr bool updatesEnergy = requires {
  M::kUpdatesEnergy;
};

/// Pressure p = -tr(sigma) / 3 (compression positive).
EJ_INLINE Real pressureOf(const math::Sym& sigma) {
  return -math::trace(sigma) / 3.0;
}

/// sigma = s - p I.
EJ_INLINE math::Sym stressFrom(const math::Sym& s, Real p) {
  return math::Sym{{s.c[0] - p, s.c[1] - p, s.c[2] - p, s.c[3], s.c[4], s.c[5]}};
}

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
