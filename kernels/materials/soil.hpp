/// \file
/// Soil: tabulated compaction EOS with a pressure-dependent, elastic-perfectly-plastic deviatoric
/// strength (a pseudo-tensor-like model, after LS-DYNA MAT_PSEUDO_TENSOR / MAT_SOIL_AND_FOAM),
/// device half.
#pragma once

#include "kernels/materials/eos.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::materials {

/// Per step: pressure from the compaction EOS (implicit in the energy); deviatoric trial stress
/// s = s_old + Jaumann rotation + 2 G dev(D) dt, scaled back radially to sigma_y(p) (the table
/// holds its end values: the last one is the plateau); at the tension cutoff p = p_min the
/// deviatoric stress vanishes. G is fixed, or G = 3 K (1 - 2 nu) / (2 (1 + nu)) with K the
/// current unloading bulk modulus. The deviatoric work enters e after the pressure (it reaches the
/// pressure only through gamma E, one step later). History slot 0: the largest compaction.
struct SoilModel {
  static constexpr int kHistory = TabulatedCompactionEos::kHistory;
  static constexpr bool kUpdatesEnergy = true;
  TabulatedCompactionEos eos;
  Table yield;  ///< sigma_y(p), Pa vs Pa
  Real G;       ///< shear modulus (Pa); used when nu < 0
  Real nu;      ///< Poisson ratio for G from K; < 0 when G is given
  Real rho0;
  Real p_min;  ///< tension cutoff (Pa, <= 0)
  Real c_floor;

  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    const Real dv = math::trace(inc.D) * inc.vdt;
    const Real p_old = pressureOf(mp.sigma);
    const math::Sym s_old = math::deviator(mp.sigma);
    const Real V = rho0 / inc.rho;
    const EosCoefficients k = eos.coefficients(V, mp.history);
    const Real p = eosEnergyUpdate(k, 1.0, rho0, dv, mp.e - 0.5 * p_old * dv, p_min, mp.e);
    const Real K = eos.unloadingModulus(mp.history);
    const Real g = nu < 0.0 ? G : 1.5 * K * (1.0 - 2.0 * nu) / (1.0 + nu);
    math::Sym s = math::add(s_old, math::jaumannIncrement(s_old, inc.W, inc.dt));
    const math::Sym d = math::deviator(inc.D);
    for (int c = 0; c < 6; ++c) s.c[c] += 2.0 * g * inc.dt * d.c[c];
    if (p <= p_min) {
      s = math::Sym{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
    } else {
      const Real sy = yield.eval(p);
      const Real seq = math::vonMisesOfDeviator(s);
      if (seq > sy) {
        const Real f = sy > 0.0 ? sy / seq : 0.0;
        s = math::scale(s, f);
        if (g > 0.0) mp.eps_p += (seq - sy) / (3.0 * g);
      }
    }
    mp.e += 0.5 * math::ddot(math::add(s_old, s), inc.D) * inc.vdt;
    mp.sigma = stressFrom(s, p);
    // Grains that have lost contact (at the tension cutoff, below the reference density) carry
    // no stress; their wave speed is that of re-contact, at the reference state. Evaluated at
    // the current density it grows as 1/rho without bound: soil ejecta expanding in a void
    // (SPH particles at 1/4000 of their density) drove the step to zero.
    const bool separated = p <= p_min && inc.rho < rho0;
    const Real rho_c = separated ? rho0 : inc.rho;
    const Real c_b = separated ? eosSoundSpeed(eos.coefficients(1.0, mp.history), 1.0, 1.0, rho0,
                                               rho0, mp.e, p, c_floor)
                               : eosSoundSpeed(k, 1.0, V, inc.rho, rho0, mp.e, p, c_floor);
    const Real c2 = c_b * c_b + 4.0 * g / (3.0 * rho_c);
    return std::sqrt(c2);
  }
};

}  // namespace ejecta::materials
