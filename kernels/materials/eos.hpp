/// \file
/// Equations of state written as p = A(V) + B(V) E, with V = rho0 / rho the relative volume and
/// E = rho0 e the internal energy per unit initial volume (LS-DYNA's convention), and the shared
/// implicit energy update and sound speed that every hydrodynamic model uses.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "kernels/materials/table.hpp"

namespace ejecta::materials {

/// p = A + B E at relative volume V, with dA/dV and dB/dV for the sound speed.
struct EosCoefficients {
  Real A, B, dA_dV, dB_dV;
};

/// Implicit energy update of one step for p = F (A + B E):
///   e_new = e_star - (dv / 2) p_new,
/// where e_star already holds the old energy, the work of the old pressure (-(dv/2) p_old) and
/// any other work of the step, and dv is the specific volume change (m^3/kg). Linear in e_new, so
/// solved exactly. A pressure below p_min is cut to p_min (the energy then takes the cut
/// pressure's work). Returns p_new; writes e_new.
EJ_INLINE Real eosEnergyUpdate(const EosCoefficients& k, Real F, Real rho0, Real dv, Real e_star,
                               Real p_min, Real& e_new) {
  const Real a = F * k.A, b = F * k.B * rho0;
  e_new = (e_star - 0.5 * a * dv) / (1.0 + 0.5 * b * dv);
  Real p = a + b * e_new;
  if (p < p_min) {
    p = p_min;
    e_new = e_star - 0.5 * p * dv;
  }
  return p;
}

/// Isentropic sound speed of p = F (A + B E) at (V, rho, e) and pressure p:
///   c^2 = dp/drho|_e + (p / rho^2) dp/de|_rho = F (V / rho) (p B - dA/dV - E dB/dV),
/// floored at c_floor (a state under tension can give c^2 <= 0; the floor keeps the stable step
/// finite).
EJ_INLINE Real eosSoundSpeed(const EosCoefficients& k, Real F, Real V, Real rho, Real rho0, Real e,
                             Real p, Real c_floor) {
  const Real c2 = F * (V / rho) * (p * k.B - k.dA_dV - rho0 * e * k.dB_dV);
  return c2 > c_floor * c_floor ? std::sqrt(c2) : c_floor;
}

/// Linear polynomial EOS (LS-DYNA EOS_LINEAR_POLYNOMIAL), mu = 1/V - 1:
///   p = C0 + C1 mu + C2 mu^2 + C3 mu^3 + (C4 + C5 mu + C6 mu^2) E,
/// with the C2 and C6 terms dropped in tension (mu < 0). An ideal gas of ratio gamma is
/// C4 = C5 = gamma - 1, the rest 0.
struct LinearPolynomialEos {
  static constexpr int kHistory = 0;
  Real C[7];

  EJ_HD EosCoefficients coefficients(Real V, Real*) const {
    const Real mu = 1.0 / V - 1.0;
    const Real c2 = mu < 0.0 ? 0.0 : C[2], c6 = mu < 0.0 ? 0.0 : C[6];
    const Real dmu = -1.0 / (V * V);
    return {C[0] + mu * (C[1] + mu * (c2 + mu * C[3])), C[4] + mu * (C[5] + mu * c6),
            dmu * (C[1] + mu * (2.0 * c2 + 3.0 * mu * C[3])), dmu * (C[5] + 2.0 * c6 * mu)};
  }
};

/// Mie-Grueneisen EOS in the Us-up form (LS-DYNA EOS_GRUNEISEN), mu = 1/V - 1. Compression:
///   p = rho0 C^2 mu [1 + (1 - g0/2) mu - (a/2) mu^2] / g(mu)^2 + (g0 + a mu) E,
///   g = 1 - (S1 - 1) mu - S2 mu^2/(mu + 1) - S3 mu^3/(mu + 1)^2;
/// tension: p = rho0 C^2 mu + (g0 + a mu) E. Valid while g > 0 (mu < 1/(S1 - 1) for S2 = S3 = 0).
struct GruneisenEos {
  static constexpr int kHistory = 0;
  Real rho0, C, S1, S2, S3, gamma0, a;

  EJ_HD EosCoefficients coefficients(Real V, Real*) const {
    const Real mu = 1.0 / V - 1.0;
    const Real dmu = -1.0 / (V * V);
    const Real k0 = rho0 * C * C;
    EosCoefficients r;
    r.B = gamma0 + a * mu;
    r.dB_dV = a * dmu;
    if (mu <= 0.0) {
      r.A = k0 * mu;
      r.dA_dV = k0 * dmu;
      return r;
    }
    const Real m1 = mu + 1.0;
    const Real N = k0 * mu * (1.0 + (1.0 - 0.5 * gamma0) * mu - 0.5 * a * mu * mu);
    const Real dN = k0 * (1.0 + (2.0 - gamma0) * mu - 1.5 * a * mu * mu);
    const Real g = 1.0 - (S1 - 1.0) * mu - S2 * mu * mu / m1 - S3 * mu * mu * mu / (m1 * m1);
    const Real dg =
        -(S1 - 1.0) - S2 * mu * (mu + 2.0) / (m1 * m1) - S3 * mu * mu * (mu + 3.0) / (m1 * m1 * m1);
    r.A = N / (g * g);
    r.dA_dV = (dN / (g * g) - 2.0 * N * dg / (g * g * g)) * dmu;
    return r;
  }
};

/// JWL EOS of detonation products (Lee, Hornig & Kury 1968; LS-DYNA EOS_JWL):
///   p = A (1 - w/(R1 V)) exp(-R1 V) + B (1 - w/(R2 V)) exp(-R2 V) + w E / V.
struct JwlEos {
  static constexpr int kHistory = 0;
  Real A, B, R1, R2, omega;

  EJ_HD EosCoefficients coefficients(Real V, Real*) const {
    const Real e1 = A * std::exp(-R1 * V), e2 = B * std::exp(-R2 * V);
    const Real w = omega;
    return {e1 * (1.0 - w / (R1 * V)) + e2 * (1.0 - w / (R2 * V)), w / V,
            e1 * (w / (R1 * V * V) - R1 + w / V) + e2 * (w / (R2 * V * V) - R2 + w / V),
            -w / (V * V)};
  }
  /// Pressure at (V, E) with full burn.
  EJ_HD Real pressure(Real V, Real E) const {
    const EosCoefficients k = coefficients(V, nullptr);
    return k.A + k.B * E;
  }
};

/// Tabulated compaction EOS (LS-DYNA EOS_TABULATED_COMPACTION analogue). With the compaction
/// x = -ln V (>= 0 in compression) and x_max the largest compaction reached (history slot 0):
///   loading (x >= x_max):   p = P(x) + gamma(x) E,  and x_max := x;
///   unloading / reloading:  p = P(x_max) - K(x_max) (x_max - x) + gamma(x) E,
/// P the loading curve, K the unloading bulk modulus. Both tables continue their last slope past
/// the last point. The tension cutoff is the caller's p_min.
struct TabulatedCompactionEos {
  static constexpr int kHistory = 1;
  Table pressure;  ///< P(x), Pa
  Table bulk;      ///< K(x), Pa
  Table gamma;     ///< gamma(x); n = 0 when absent
  EJ_HD EosCoefficients coefficients(Real V, Real* h) const {
    const Real x = -std::log(V);
    Real& x_max = h[0];
    EosCoefficients r{0.0, 0.0, 0.0, 0.0};
    Real slope = 0.0;
    if (x >= x_max) {
      x_max = x;
      r.A = pressure.eval(x, slope);
    } else {
      r.A = pressure.eval(x_max) - bulk.eval(x_max) * (x_max - x);
    }
    // The stiffer of the unloading modulus and the loading tangent sets the wave speed, so the
    // stable step and the bulk viscosity see the fastest wave the state can carry.
    const Real K = bulk.eval(x_max);
    r.dA_dV = -(K > slope ? K : slope) / V;
    if (gamma.n > 0) {
      Real gs = 0.0;
      r.B = gamma.eval(x, gs);
      r.dB_dV = -gs / V;
    }
    return r;
  }
  /// Unloading bulk modulus at the most compacted state (Pa).
  EJ_HD Real unloadingModulus(const Real* h) const { return bulk.eval(h[0]); }
};

}  // namespace ejecta::materials
