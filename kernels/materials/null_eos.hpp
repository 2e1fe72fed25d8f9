/// \file
/// Null material with an equation of state (fluids such as water or a gas), device half: no
/// deviatoric stress, pressure from the EOS with the energy advanced implicitly.
#pragma once

#include "kernels/materials/eos.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::materials {

/// One step of a pure-pressure material: e_star = e - (dv/2) p_old, then the EOS's implicit
/// update. p_min is the tension cutoff (<= 0); c_floor keeps the wave speed positive.
template <class Eos>
EJ_INLINE Real hydroStep(const Eos& eos, Real rho0, Real p_min, Real c_floor,
                         const StrainIncrement& inc, MaterialPoint& mp) {
  const Real dv = math::trace(inc.D) * inc.vdt;
  const Real e_star = mp.e - 0.5 * pressureOf(mp.sigma) * dv;
  const Real V = rho0 / inc.rho;
  const EosCoefficients k = eos.coefficients(V, mp.history);
  const Real p = eosEnergyUpdate(k, 1.0, rho0, dv, e_star, p_min, mp.e);
  mp.sigma = math::Sym{{-p, -p, -p, 0.0, 0.0, 0.0}};
  return eosSoundSpeed(k, 1.0, V, inc.rho, rho0, mp.e, p, c_floor);
}

template <class Eos>
struct NullModel {
  static constexpr int kHistory = Eos::kHistory;
  static constexpr bool kUpdatesEnergy = true;
  Eos eos;
  Real rho0;
  Real p_min;    ///< tension cutoff (Pa, <= 0)
  Real c_floor;  ///< smallest wave speed reported (m/s)

  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    return hydroStep(eos, rho0, p_min, c_floor, inc, mp);
  }
};

}  // namespace ejecta::materials
