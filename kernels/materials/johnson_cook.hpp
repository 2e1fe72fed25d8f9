/// \file
/// Johnson-Cook plasticity with adiabatic heating (Johnson & Cook 1983), device half.
#pragma once

#include <cmath>

#include "kernels/materials/radial_return.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::materials {

/// sigma_y = (A + B ep^n) (1 + C ln max(rate/rate0, 1)) (1 - T*^m),
/// T* = (T - T_room) / (T_melt - T_room) clamped to [0, 1]. History slot 0 is the temperature,
/// raised by chi * sigma_y * d ep / (rho cp) (Taylor-Quinney fraction chi).
struct JohnsonCookModel {
  static constexpr int kHistory = 1;
  Real K, G;
  Real A, B, n, C, m;
  Real T_melt, T_room;
  Real rate0;          ///< reference strain rate (1/s)
  Real specific_heat;  ///< J/(kg K)
  Real chi;            ///< Taylor-Quinney coefficient

  EJ_HD Real flowStress(Real ep, Real rate, Real T, Real& slope) const {
    const Real rate_term = 1.0 + C * std::log(rate / rate0 > 1.0 ? rate / rate0 : 1.0);
    Real ts = (T - T_room) / (T_melt - T_room);
    ts = ts < 0.0 ? 0.0 : (ts > 1.0 ? 1.0 : ts);
    const Real thermal = 1.0 - std::pow(ts, m);
    const Real epc = ep > 0.0 ? ep : 0.0;
    const Real hard = A + B * std::pow(epc, n);
    // d/d ep of B ep^n is infinite at ep = 0 for n < 1; radialReturn brackets that case.
    slope = epc > 0.0 ? B * n * std::pow(epc, n - 1.0) * rate_term * thermal : 1e30;
    return hard * rate_term * thermal;
  }

  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    mp.sigma = elasticTrialStress(mp.sigma, inc, K, G);
    const Real rate = effectiveStrainRate(inc.D);
    const Real T = mp.history[0];
    const JohnsonCookModel& self = *this;
    auto yield = [&self, rate, T](Real ep, Real& slope) {
      return self.flowStress(ep, rate, T, slope);
    };
    const ReturnResult r = radialReturn(mp.sigma, mp.eps_p, G, yield);
    mp.eps_p += r.d_eps_p;
    mp.history[0] = T + chi * r.sigma_y * r.d_eps_p / (inc.rho * specific_heat);
    return elasticSoundSpeed(K, G, inc.rho);
  }
};

}  // namespace ejecta::materials
