/// \file
/// High explosive with programmed burn (LS-DYNA MAT_HIGH_EXPLOSIVE_BURN analogue) on the JWL
/// products EOS, device half.
#pragma once

#include "kernels/materials/eos.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::materials {

/// Burn fraction F = min(1, max(F_reached, F1, F2)) with
///   F1 = 2 (t - t_l) D / (3 l)   for t > t_l (programmed: the front crosses an element of
///        characteristic length l = V / A_max in 1.5 l / D),
///   F2 = (1 - V) / (1 - V_CJ)    (beta: compression to the CJ volume burns the element),
/// and p = F p_JWL(V, E). History: slot 0 the lighting time t_l (s), slot 1 the burn fraction
/// reached (F never decreases). The wave speed reported is the fully burnt one, and not below D
/// while the element has not burnt completely: the stable step then keeps the burn front to
/// under one cell per step (D dt <= TSSF l), and is already small enough when the front arrives.
/// Products carry no tension.
struct HighExplosiveModel {
  static constexpr int kHistory = 2;
  static constexpr bool kUpdatesEnergy = true;
  enum Burn : int { kProgrammedBeta = 0, kProgrammed = 1, kBeta = 2 };
  JwlEos jwl;
  Real rho0;
  Real D;     ///< detonation velocity (m/s)
  Real V_cj;  ///< CJ relative volume 1 - P_CJ / (rho0 D^2)
  int burn;
  Real c_floor;

  EJ_HD Real burnFraction(const StrainIncrement& inc, Real V, const Real* h) const {
    Real F = h[1];
    if (burn != kBeta && inc.time > h[0]) {
      const Real F1 = 2.0 * (inc.time - h[0]) * D / (3.0 * inc.length);
      F = F1 > F ? F1 : F;
    }
    if (burn != kProgrammed) {
      const Real F2 = (1.0 - V) / (1.0 - V_cj);
      F = F2 > F ? F2 : F;
    }
    return F < 1.0 ? F : 1.0;
  }

  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    const Real dv = math::trace(inc.D) * inc.vdt;
    const Real e_star = mp.e - 0.5 * pressureOf(mp.sigma) * dv;
    const Real V = rho0 / inc.rho;
    const Real F = burnFraction(inc, V, mp.history);
    mp.history[1] = F;
    const EosCoefficients k = jwl.coefficients(V, nullptr);
    const Real p = eosEnergyUpdate(k, F, rho0, dv, e_star, 0.0, mp.e);
    mp.sigma = math::Sym{{-p, -p, -p, 0.0, 0.0, 0.0}};
    const Real p_full = k.A + k.B * rho0 * mp.e;
    const Real c = eosSoundSpeed(k, 1.0, V, inc.rho, rho0, mp.e, p_full, c_floor);
    return F < 1.0 && c < D ? D : c;
  }
};

}  // namespace ejecta::materials
