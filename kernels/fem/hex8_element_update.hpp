/// \file
/// One explicit step of a hexahedron group: kinematics at the mid-step configuration, material
/// update, bulk viscosity, stress-divergence and hourglass corner forces at the new
/// configuration, energy increments, and the element's stable time step.
#pragma once

#include <cmath>
#include <cstdint>

#include "backends/macros.hpp"
#include "backends/parallel_types.hpp"
#include "backends/view.hpp"
#include "kernels/fem/bulk_viscosity.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/fem/hex8_hourglass.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::fem {

/// Element status codes (HexState::status).
enum ElementStatus : std::uint8_t { kAlive = 0, kEroded = 1, kConverted = 2 };

/// Views of the hexahedron and node state that the element update reads and writes.
struct HexUpdateViews {
  View<const Index> connectivity;  ///< 8 per element
  View<const Real> x;              ///< node positions x^{n+1}, 3 per node
  View<const Real> v;              ///< node velocities v^{n+1/2}, 3 per node
  View<const Real> mass;           ///< element mass (kg)
  View<std::uint8_t> status;
  View<Real> stress;         ///< 6 per element (Pa)
  View<Real> strain;         ///< 6 per element, integral of D dt
  View<Real> plastic_strain;
  View<Real> energy;         ///< specific internal energy (J/kg)
  View<Real> density;
  View<Real> volume;
  View<Real> hourglass;      ///< 12 per element: generalised hourglass forces Q of the last pass
  View<Real> bulk_viscosity;  ///< q of the last pass (Pa)
  View<Real> hourglass_energy;  ///< accumulated hourglass energy (J)
  View<Real> viscous_work;      ///< accumulated bulk-viscosity work (J)
  View<Real> history;           ///< history_stride per element
  View<Real> corner_force;      ///< 24 per element: (corner I, axis i) at e*24 + I*3 + i
};

/// Per-group control: step, viscosity, hourglass, erosion.
struct HexStepParams {
  Real dt;  ///< step just taken, dt^{n+1/2}; 0 on the initialisation pass
  BulkViscosityParams bulk;
  HourglassForm hourglass_form;
  Real hourglass_coef;
  int erode_on_failure;  ///< 1: an inverted element erodes instead of stopping the run
  int history_stride;
};

/// Marker returned as the element time step when an element fails (inverted or non-finite).
inline constexpr Real kFailedElementDt = -1.0;

template <class Model>
struct HexUpdate {
  HexUpdateViews s;
  HexStepParams p;
  Model model;

  EJ_HD void operator()(Index e, ValLoc<Real>& dt_min) const {
    if (s.status[e] != kAlive) return;
    Hex8Coords X, Xm;
    Real V[3][8];
    for (int I = 0; I < 8; ++I) {
      const Index n = s.connectivity[8 * e + I];
      for (int i = 0; i < 3; ++i) {
        X.x[i][I] = s.x[3 * n + i];
        V[i][I] = s.v[3 * n + i];
        Xm.x[i][I] = X.x[i][I] - 0.5 * p.dt * V[i][I];
      }
    }
    // Rate of deformation from the mid-step configuration: exact zero for rigid rotation.
    Hex8Geometry geo;
    computeHex8Geometry(Xm, geo);
    const Real vol_mid = geo.volume;
    Real L[3][3];
    velocityGradient(V, geo, L);
    computeHex8Geometry(X, geo);
    const Real vol = geo.volume;
    if (!(vol > 0.0) || !(vol_mid > 0.0)) {
      s.volume[e] = vol;
      fail(e, dt_min);
      return;
    }
    materials::StrainIncrement inc;
    inc.D = math::Sym{{L[0][0], L[1][1], L[2][2], 0.5 * (L[0][1] + L[1][0]),
                       0.5 * (L[1][2] + L[2][1]), 0.5 * (L[2][0] + L[0][2])}};
    inc.W = math::Skew{{0.5 * (L[0][1] - L[1][0]), 0.5 * (L[1][2] - L[2][1]),
                        0.5 * (L[2][0] - L[0][2])}};
    inc.dt = p.dt;
    inc.rho = s.mass[e] / vol;

    materials::MaterialPoint mp;
    for (int k = 0; k < 6; ++k) mp.sigma.c[k] = s.stress[6 * e + k];
    const math::Sym sigma_old = mp.sigma;
    mp.eps_p = s.plastic_strain[e];
    mp.history = p.history_stride > 0 ? &s.history[p.history_stride * e] : nullptr;
    const Real c = model.update(inc, mp);

    // Internal energy: trapezoidal stress power over the step.
    const Real dE = 0.5 * math::ddot(math::add(sigma_old, mp.sigma), inc.D) * vol_mid * p.dt;
    const Real trD = math::trace(inc.D);
    const Real l = vol / geo.max_face_area;
    // Rate forces (bulk viscosity, viscous hourglass) act from the first step on: the set-up pass
    // (dt = 0) has no step behind it, and work they did there would be booked nowhere.
    const bool rates = p.dt > 0.0;
    const Real q = rates ? bulkViscosity(p.bulk, inc.rho, l, c, trD) : 0.0;
    const Real q_old = s.bulk_viscosity[e];

    // Stress divergence: f_iI = -(sigma_ij - q delta_ij) B_jI.
    Real f[3][8];
    const Real sxx = mp.sigma.c[0] - q, syy = mp.sigma.c[1] - q, szz = mp.sigma.c[2] - q;
    const Real sxy = mp.sigma.c[3], syz = mp.sigma.c[4], szx = mp.sigma.c[5];
    for (int I = 0; I < 8; ++I) {
      const Real bx = geo.B[0][I], by = geo.B[1][I], bz = geo.B[2][I];
      f[0][I] = -(sxx * bx + sxy * by + szx * bz);
      f[1][I] = -(sxy * bx + syy * by + syz * bz);
      f[2][I] = -(szx * bx + syz * by + szz * bz);
    }
    Real dE_hg = 0.0;
    if (p.hourglass_form != HourglassForm::None) dE_hg = hourglass(e, X, geo, V, inc.rho, c, l, f);

    for (int I = 0; I < 8; ++I)
      for (int i = 0; i < 3; ++i) s.corner_force[24 * e + 3 * I + i] = f[i][I];
    for (int k = 0; k < 6; ++k) {
      s.stress[6 * e + k] = mp.sigma.c[k];
      s.strain[6 * e + k] += inc.D.c[k] * p.dt;
    }
    s.plastic_strain[e] = mp.eps_p;
    s.energy[e] += dE / s.mass[e];
    s.density[e] = inc.rho;
    s.volume[e] = vol;
    s.hourglass_energy[e] += dE_hg;
    // Trapezoidal like the stress power: the force of q^n acts between the half steps around t^n,
    // so this is the work the q forces do on the nodes (exact energy bookkeeping).
    s.viscous_work[e] += -0.5 * (q_old + q) * trD * vol_mid * p.dt;
    s.bulk_viscosity[e] = q;

    const Real dt_e = elementTimeStep(p.bulk, l, c, trD);
    if (!(dt_e > 0.0) || !std::isfinite(dt_e + s.energy[e] + math::trace(mp.sigma))) {
      fail(e, dt_min);
      return;
    }
    if (dt_e < dt_min.val) dt_min = ValLoc<Real>{dt_e, e};
  }

  /// Flanagan-Belytschko hourglass forces added to f; returns the hourglass energy increment.
  /// Viscous: Q = kv q with kv = QM rho c l^2 / 4 (LS-DYNA type 3 scaling, l = V / A_max).
  /// Stiffness: Q += ks q dt with ks = QM rho c^2 l / 4.
  /// Q is stored per element; the energy increment is (Q_old + Q_new)/2 . q dt for both forms,
  /// the work the hourglass forces do on the nodes.
  EJ_HD Real hourglass(Index e, const Hex8Coords& X, const Hex8Geometry& geo, const Real V[3][8],
                       Real rho, Real c, Real l, Real f[3][8]) const {
    Real g[4][8], q[3][4], Q[3][4];
    hourglassShapeVectors(X, geo, g);
    hourglassModeRates(V, g, q);
    Real dE = 0.0;
    const bool viscous = p.hourglass_form == HourglassForm::Viscous;
    const Real k = viscous ? (p.dt > 0.0 ? 0.25 * p.hourglass_coef * rho * c * l * l : 0.0)
                           : 0.25 * p.hourglass_coef * rho * c * c * l * p.dt;
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 4; ++a) {
        Real& h = s.hourglass[12 * e + 4 * i + a];
        const Real h_old = h;
        h = viscous ? k * q[i][a] : h_old + k * q[i][a];
        Q[i][a] = h;
        dE += 0.5 * (h_old + h) * q[i][a] * p.dt;
      }
    addHourglassForces(Q, g, f);
    return dE;
  }

  EJ_HD void fail(Index e, ValLoc<Real>& dt_min) const {
    for (int k = 0; k < 24; ++k) s.corner_force[24 * e + k] = 0.0;
    if (p.erode_on_failure) {
      s.status[e] = kEroded;
      return;
    }
    if (dt_min.val > kFailedElementDt) dt_min = ValLoc<Real>{kFailedElementDt, e};
  }
};

}  // namespace ejecta::fem
