/// \file
/// One explicit step of a hexahedron group: geometry at the new configuration, mid-step
/// kinematics, material update, bulk viscosity, stress-divergence and hourglass corner forces,
/// energy increments, and the element's stable time step.
#pragma once

#include <cmath>
#include <cstdint>

#include "backends/macros.hpp"
#include "backends/parallel_types.hpp"
#include "backends/view.hpp"
#include "kernels/fem/bulk_viscosity.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/fem/hex8_hourglass.hpp"
#include "kernels/fem/monotonic_q.hpp"
#include "kernels/materials/strain_increment.hpp"

namespace ejecta::fem {

/// Element status codes (HexState::status).
enum ElementStatus : std::uint8_t { kAlive = 0, kEroded = 1, kConverted = 2 };

/// Where the element pass puts its corner forces (D-82). A node that the elements of only one
/// part of the pass load, in the order the node gather sums them, takes its corners' forces
/// as the pass goes (node_force, zeroed before the pass); an element with any other node
/// ("gathered": the node step sums its corners from `stored` through the node -> corner CSR,
/// in global element order) stores its 24 values. Either way a node's force is the same sum
/// in the same order, so the bits do not depend on which nodes are gathered.
struct CornerSink {
  View<Real> node_force;              ///< 3 per node
  View<const std::uint8_t> gathered;  ///< per node: 1 where the node gather sums `stored`
  View<const Index> slot;             ///< per element: its values at stored[24 slot], or -1
  View<Real> stored;                  ///< 24 per element with a slot: (I, i) at 3 I + i
};

/// Views of the hexahedron and node state that the element update reads and writes.
struct HexUpdateViews {
  View<const Index> connectivity;  ///< 8 per element
  View<const Real> x;              ///< node positions x^{n+1}, 3 per node
  View<const Real> v;              ///< node velocities v^{n+1/2}, 3 per node
  View<const Real> mass;           ///< element mass (kg)
  View<std::uint8_t> status;
  View<Real> stress;  ///< 6 per element (Pa)
  View<Real> strain;  ///< 6 per element, integral of D dt
  View<Real> plastic_strain;
  View<Real> energy;  ///< specific internal energy (J/kg)
  View<Real> density;
  View<Real> volume;
  View<Real> hourglass;       ///< 12 per element: generalised hourglass forces Q of the last pass
  View<Real> bulk_viscosity;  ///< q of the last pass (Pa)
  View<Real> sound_speed;     ///< c of the last pass (m/s); empty unless bonded particles read it
  View<Real> stable_step;     ///< the element's critical step of the last pass (s), or empty
  View<Real> history;         ///< history_stride per element
  CornerSink corners;         ///< the corner forces (f_iI of corner I, axis i)
  MonotonicQViews monotonic;  ///< empty unless the viscosity is limited
};

/// Per-group control: step, viscosity, hourglass, erosion.
struct HexStepParams {
  Real dt;    ///< step just taken, dt^{n+1/2}; 0 on the initialisation pass
  Real time;  ///< t^{n+1}
  BulkViscosityParams bulk;
  HourglassForm hourglass_form;
  Real hourglass_coef;
  int erode_on_failure;  ///< 1: an inverted element erodes instead of stopping the run
  int history_stride;
};

/// L_mid = L (I - h L)^-1 on every lane, by the adjugate of the 3x3 matrix M = I - h L.
template <int W>
EJ_FORCEINLINE void midStepGradientBatch(const Real L[3][3][W], Real h, Real out[3][3][W]) {
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    Real M[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) M[i][j] = (i == j ? 1.0 : 0.0) - h * L[i][j][w];
    Real adj[3][3];
    adj[0][0] = M[1][1] * M[2][2] - M[1][2] * M[2][1];
    adj[0][1] = M[0][2] * M[2][1] - M[0][1] * M[2][2];
    adj[0][2] = M[0][1] * M[1][2] - M[0][2] * M[1][1];
    adj[1][0] = M[1][2] * M[2][0] - M[1][0] * M[2][2];
    adj[1][1] = M[0][0] * M[2][2] - M[0][2] * M[2][0];
    adj[1][2] = M[0][2] * M[1][0] - M[0][0] * M[1][2];
    adj[2][0] = M[1][0] * M[2][1] - M[1][1] * M[2][0];
    adj[2][1] = M[0][1] * M[2][0] - M[0][0] * M[2][1];
    adj[2][2] = M[0][0] * M[1][1] - M[0][1] * M[1][0];
    const Real inv_det = 1.0 / (M[0][0] * adj[0][0] + M[0][1] * adj[1][0] + M[0][2] * adj[2][0]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out[i][j][w] =
            inv_det * (L[i][0][w] * adj[0][j] + L[i][1][w] * adj[1][j] + L[i][2][w] * adj[2][j]);
  }
}

/// What one pass over a group reduces: the smallest element step with its element, and the
/// hourglass and bulk-viscosity work done in the step (J). Summing the work here instead of in
/// per-element arrays saves 64 bytes of traffic per element-cycle.
struct HexPassSums {
  ValLoc<Real> dt;
  Real hourglass_work;
  Real viscous_work;
  Index eroded;  ///< elements that eroded in this pass
};

/// Marker returned as the element time step when an element fails (inverted or non-finite).
inline constexpr Real kFailedElementDt = -1.0;

/// The hexahedron update, written once for W elements side by side in vector lanes. Gather,
/// geometry, kinematics, hourglass and stress divergence run across the lanes; the material,
/// the viscosity and the stores run one element at a time in lane order. A lane whose element
/// is not alive, or has just inverted, computes on placeholder values and writes nothing but
/// what the scalar update writes for it. Each lane's arithmetic, and the order of the pass sums,
/// are those of one element at a time (W = 1), so results do not depend on W.
template <class Model>
struct HexUpdate {
  HexUpdateViews s;
  HexStepParams p;
  Model model;

  EJ_HD void operator()(Index e, HexPassSums& sums) const {
    if (s.status[e] != kAlive) return putZeroForces(e);
    const Index es[1] = {e};
    lanes<1>(es, sums);
  }

  /// One explicit step of elements es[0 .. W-1].
  template <int W>
  EJ_ISA_CLONES EJ_HD void lanes(const Index es[W], HexPassSums& sums) const {
    // Node positions x^{n+1} and velocities v^{n+1/2}, and the geometry at x^{n+1}.
    Real X[3][8][W], V[3][8][W];
    for (int w = 0; w < W; ++w)
      for (int I = 0; I < 8; ++I) {
        const Index n = s.connectivity[8 * es[w] + I];
        for (int i = 0; i < 3; ++i) {
          X[i][I][w] = s.x[3 * n + i];
          V[i][I][w] = s.v[3 * n + i];
        }
      }
    Hex8GeometryBatch<W> geo;
    computeHex8GeometryBatch<W>(X, geo);
    Real area[W];
    hex8MaxFaceAreaBatch<W>(X, area);

    // live: alive with a positive volume. The others get a unit volume, area and mass so that
    // their lanes stay finite; nothing of theirs is stored.
    bool live[W];
    Real vol[W], inv_v[W], vol_mid[W], mass[W], l[W];
    for (int w = 0; w < W; ++w) {
      const Index e = es[w];
      live[w] = s.status[e] == kAlive && geo.volume[w] > 0.0;
      vol[w] = live[w] ? geo.volume[w] : 1.0;
      mass[w] = live[w] ? s.mass[e] : 1.0;
      vol_mid[w] = 0.5 * ((live[w] ? s.volume[e] : 1.0) + vol[w]);
      l[w] = vol[w] / (live[w] ? area[w] : 1.0);
      inv_v[w] = 1.0 / vol[w];
    }

    // Velocity gradient at the mid-step configuration. The mean gradient at x^{n+1} of a field
    // that is linear in x^{n+1/2} = x^{n+1} - dt/2 v with gradient L_mid is
    // L_new = L_mid (I + dt/2 L_mid)^-1, hence L_mid = L_new (I - dt/2 L_new)^-1: exact for the
    // linear part of the motion (rigid rotation gives a skew L_mid, so zero D, to round-off),
    // and one geometry evaluation per element instead of two.
    Real Ln[3][3][W], L[3][3][W];
    velocityGradientBatch<W>(V, geo.B, inv_v, Ln);
    midStepGradientBatch<W>(Ln, 0.5 * p.dt, L);

    // The material, the bulk viscosity and the element's stored state, one element at a time.
    // S = sigma - q I; rho and c feed the hourglass scaling.
    constexpr bool kEos = materials::updatesEnergy<Model>;
    const bool rates = p.dt > 0.0;
    Real S[3][3][W], rho[W], c[W], trD[W], health[W];
    for (int w = 0; w < W; ++w) {
      const Index e = es[w];
      if (!live[w]) {
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) S[i][j][w] = 0.0;
        rho[w] = c[w] = trD[w] = health[w] = 0.0;
        continue;
      }
      materials::StrainIncrement inc;
      inc.D = math::Sym{{L[0][0][w], L[1][1][w], L[2][2][w], 0.5 * (L[0][1][w] + L[1][0][w]),
                         0.5 * (L[1][2][w] + L[2][1][w]), 0.5 * (L[2][0][w] + L[0][2][w])}};
      inc.W = math::Skew{{0.5 * (L[0][1][w] - L[1][0][w]), 0.5 * (L[1][2][w] - L[2][1][w]),
                          0.5 * (L[2][0][w] - L[0][2][w])}};
      inc.dt = p.dt;
      inc.rho = mass[w] / vol[w];
      inc.vdt = vol_mid[w] * p.dt / mass[w];
      inc.time = p.time;
      inc.length = l[w];
      const Real tr = math::trace(inc.D);
      const Real q_old = s.bulk_viscosity[e];
      materials::MaterialPoint mp =
          materials::loadMaterialPoint(s.stress.data(), s.plastic_strain.data(), s.history.data(),
                                       p.history_stride, s.energy.data(), e);
      [[maybe_unused]] const math::Sym sigma_old = mp.sigma;
      // Equation-of-state models take the bulk-viscosity work as heat (shock heating): the half
      // from q^n before their pressure update, the half from q^{n+1} after it.
      if constexpr (kEos) mp.e -= 0.5 * q_old * tr * inc.vdt;
      const Real cw = model.update(inc, mp);

      // Rate forces (bulk viscosity, viscous hourglass) act from the first step on: the set-up
      // pass (dt = 0) has no step behind it, and work they did there would be booked nowhere.
      // The limited viscosity acts on the part of the compression that is not smooth; the work
      // below stays -q tr D (the force is -q B whatever set q), and the step keeps the full tr D.
      Real trD_q = tr;
      if (p.bulk.limiter == ViscosityLimiter::Monotonic && rates && tr < 0.0)
        trD_q = tr * monotonicQFraction(s.monotonic, e);
      const Real q = rates ? bulkViscosity(p.bulk, inc.rho, l[w], cw, trD_q) : 0.0;

      materials::storeMaterialPoint(mp, s.stress.data(), s.plastic_strain.data(), e);
      if (!s.strain.empty())
        for (int k = 0; k < 6; ++k) s.strain[6 * e + k] += inc.D.c[k] * p.dt;
      // Trapezoidal like the stress power: the force of q^n acts between the half steps around
      // t^n, so this is the work the q forces do on the nodes (exact energy bookkeeping).
      [[maybe_unused]] const Real q_work = -0.5 * (q_old + q) * tr * vol_mid[w] * p.dt;
      if constexpr (kEos) {
        s.energy[e] = mp.e - 0.5 * q * tr * inc.vdt;
      } else {
        // Internal energy: trapezoidal stress power over the step.
        const Real dE = 0.5 * math::ddot(math::add(sigma_old, mp.sigma), inc.D) * vol_mid[w] * p.dt;
        s.energy[e] += dE / mass[w];
        sums.viscous_work += q_work;
      }
      s.density[e] = inc.rho;
      s.volume[e] = vol[w];
      s.bulk_viscosity[e] = q;
      if (!s.sound_speed.empty()) s.sound_speed[e] = cw;
      health[w] = s.energy[e] + math::trace(mp.sigma);
      rho[w] = inc.rho;
      c[w] = cw;
      trD[w] = tr;
      S[0][0][w] = mp.sigma.c[0] - q;
      S[0][1][w] = mp.sigma.c[3];
      S[0][2][w] = mp.sigma.c[5];
      S[1][0][w] = mp.sigma.c[3];
      S[1][1][w] = mp.sigma.c[1] - q;
      S[1][2][w] = mp.sigma.c[4];
      S[2][0][w] = mp.sigma.c[5];
      S[2][1][w] = mp.sigma.c[4];
      S[2][2][w] = mp.sigma.c[2] - q;
    }

    // Corner forces f_iI = -S_ij B_jI - (hourglass): hourglass() writes the hourglass part along
    // the base vectors into f and folds the part along B into S.
    Real f[3][8][W];
    Real Q[3][4][W], dE_hg[W];
    if (p.hourglass_form != HourglassForm::None)
      hourglass<W>(es, X, V, Ln, rho, c, l, inv_v, S, f, Q, dE_hg);
    else
      for (int w = 0; w < W; ++w) {
        dE_hg[w] = 0.0;
        for (int i = 0; i < 3; ++i)
          for (int I = 0; I < 8; ++I) f[i][I][w] = 0.0;
      }
    for (int i = 0; i < 3; ++i)
      for (int I = 0; I < 8; ++I) {
        EJ_SIMD
        for (int w = 0; w < W; ++w)
          f[i][I][w] -= S[i][0][w] * geo.B[0][I][w] + S[i][1][w] * geo.B[1][I][w] +
                        S[i][2][w] * geo.B[2][I][w];
      }

    // Forces, hourglass state, the step and the pass sums, one element at a time.
    for (int w = 0; w < W; ++w) {
      const Index e = es[w];
      if (s.status[e] != kAlive) {
        putZeroForces(e);
        continue;
      }
      if (!live[w]) {
        s.volume[e] = geo.volume[w];
        fail(e, sums);
        continue;
      }
      putForces(e, [&](int i, int I) { return f[i][I][w]; });
      if (p.hourglass_form != HourglassForm::None)
        for (int i = 0; i < 3; ++i)
          for (int a = 0; a < 4; ++a) s.hourglass[12 * e + 4 * i + a] = Q[i][a][w];
      sums.hourglass_work += dE_hg[w];
      const Real dt_e = elementTimeStep(p.bulk, l[w], c[w], trD[w]);
      if (!s.stable_step.empty()) s.stable_step[e] = dt_e;
      // dt_e is +inf for an element at rest in a cold gas (no wave speed, no compression): it
      // sets no step, and is not a failure.
      if (!(dt_e > 0.0) || std::isnan(dt_e) || !std::isfinite(health[w])) {
        fail(e, sums);
        continue;
      }
      if (dt_e < sums.dt.val) sums.dt = ValLoc<Real>{dt_e, e};
    }
  }

  /// Flanagan-Belytschko hourglass control on every lane: the new generalised forces Q (stored
  /// per element by the caller) and the hourglass energy increments dE.
  /// Viscous: Q = kv q with kv = QM rho c l^2 / 4 (LS-DYNA type 3 scaling, l = V / A_max).
  /// Stiffness: Q += ks q dt with ks = QM rho c^2 l / 4.
  /// The energy increment is (Q_old + Q_new)/2 . q dt for both forms, the work the hourglass
  /// forces do on the nodes.
  /// With the FB shape vectors g_a = Gamma_a - h_a B, h_aj = (Gamma_a . x_j) / V, the mode rates
  /// are q_ia = Gamma_a . v_i - sum_j L_ij (Gamma_a . x_j) (L the mean velocity gradient), and the
  /// forces -Q g split into -Q Gamma (written to f here) and +T B with
  /// T_ij = sum_a Q_ia h_aj (subtracted from S, so the caller's stress divergence applies it).
  /// No 4x8 shape-vector matrix is formed; the result equals the explicit form
  /// (addHourglassForces), which the tests check.
  template <int W>
  EJ_ISA_CLONES EJ_HD void hourglass(const Index es[W], const Real X[3][8][W],
                                     const Real V[3][8][W], const Real Ln[3][3][W],
                                     const Real rho[W], const Real c[W], const Real l[W],
                                     const Real inv_v[W], Real S[3][3][W], Real f[3][8][W],
                                     Real Q[3][4][W], Real dE[W]) const {
    Real xg[3][4][W], vg[3][4][W], h_old[3][4][W], qr[3][4][W], k[W], work[W];
    for (int i = 0; i < 3; ++i) {
      hourglassProjectBatch<W>(X[i], xg[i]);
      hourglassProjectBatch<W>(V[i], vg[i]);
    }
    for (int w = 0; w < W; ++w)
      for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 4; ++a) h_old[i][a][w] = s.hourglass[12 * es[w] + 4 * i + a];
    const bool viscous = p.hourglass_form == HourglassForm::Viscous;
    EJ_SIMD
    for (int w = 0; w < W; ++w) {
      k[w] = viscous ? (p.dt > 0.0 ? 0.25 * p.hourglass_coef * rho[w] * c[w] * l[w] * l[w] : 0.0)
                     : 0.25 * p.hourglass_coef * rho[w] * c[w] * c[w] * l[w] * p.dt;
      work[w] = 0.0;
    }
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 4; ++a) {
        EJ_SIMD
        for (int w = 0; w < W; ++w)
          qr[i][a][w] = vg[i][a][w] - (Ln[i][0][w] * xg[0][a][w] + Ln[i][1][w] * xg[1][a][w] +
                                       Ln[i][2][w] * xg[2][a][w]);
        if (viscous) {
          EJ_SIMD
          for (int w = 0; w < W; ++w) Q[i][a][w] = k[w] * qr[i][a][w];
        } else {
          EJ_SIMD
          for (int w = 0; w < W; ++w) Q[i][a][w] = h_old[i][a][w] + k[w] * qr[i][a][w];
        }
        EJ_SIMD
        for (int w = 0; w < W; ++w)
          work[w] += 0.5 * (h_old[i][a][w] + Q[i][a][w]) * qr[i][a][w] * p.dt;
      }
    for (int w = 0; w < W; ++w) dE[w] = work[w];
    for (int i = 0; i < 3; ++i) {
      hourglassSpreadBatch<W>(Q[i], f[i]);
      for (int j = 0; j < 3; ++j) {
        EJ_SIMD
        for (int w = 0; w < W; ++w)
          S[i][j][w] -= inv_v[w] * (Q[i][0][w] * xg[j][0][w] + Q[i][1][w] * xg[j][1][w] +
                                    Q[i][2][w] * xg[j][2][w] + Q[i][3][w] * xg[j][3][w]);
      }
    }
  }

  /// Element e's corner forces f(i, I) into the sink, corner by corner in increasing I (the
  /// order the node gather reads an element's corners in).
  template <class F>
  EJ_HD void putForces(Index e, const F& f) const {
    const CornerSink& c = s.corners;
    const Index slot = c.slot[e];
    for (int I = 0; I < 8; ++I) {
      const Index n = s.connectivity[8 * e + I];
      const bool direct = slot < 0 || !c.gathered[n];
      for (int i = 0; i < 3; ++i) {
        const Real fi = f(i, I);
        if (slot >= 0) c.stored[24 * slot + 3 * I + i] = fi;
        if (direct) c.node_force[3 * n + i] += fi;
      }
    }
  }
  /// An element that loads no node adds zeros (the node gather adds its zero corners: the same
  /// bits, a -0 sum included).
  EJ_HD void putZeroForces(Index e) const {
    putForces(e, [](int, int) { return 0.0; });
  }

  EJ_HD void fail(Index e, HexPassSums& sums) const {
    putZeroForces(e);
    if (p.erode_on_failure) {
      s.status[e] = kEroded;
      ++sums.eroded;
      return;
    }
    if (sums.dt.val > kFailedElementDt) sums.dt = ValLoc<Real>{kFailedElementDt, e};
  }
};

/// The same update for W consecutive elements per call (index b covers elements
/// begin + W b ... begin + W b + W - 1), in vector lanes.
template <class Model, int W>
struct HexUpdateBatch {
  HexUpdate<Model> k;
  Index begin;
  /// When set, batch b is the elements list[W b .. W b + W - 1] (a rank's elements that read no
  /// ghost node, or those that do); else begin + W b onward.
  View<const Index> list = {};

  EJ_HD void operator()(Index b, HexPassSums& sums) const {
    Index es[W];
    for (int w = 0; w < W; ++w) es[w] = list.empty() ? begin + W * b + w : list[W * b + w];
    k.template lanes<W>(es, sums);
  }
};

/// The element pass over a list of elements (the tail of a listed batch run).
template <class Model>
struct HexUpdateListed {
  HexUpdate<Model> k;
  View<const Index> list;
  EJ_HD void operator()(Index i, HexPassSums& sums) const { k(list[i], sums); }
};

}  // namespace ejecta::fem
