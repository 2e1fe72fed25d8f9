/// \file
/// Stress-based SPH (Libersky & Petschek 1991 form, as in LS-DYNA's SPH): the velocity gradient
/// consistent with the continuity equation, the material update on the shared material library,
/// and the symmetric momentum and energy equations with Monaghan viscosity and optional Monaghan
/// artificial stress. Each particle writes only its own entries: results do not depend on the
/// thread count.
#pragma once

#include <cmath>
#include <cstdint>

#include "backends/macros.hpp"
#include "backends/parallel_types.hpp"
#include "backends/view.hpp"
#include "kernels/materials/strain_increment.hpp"
#include "kernels/sph/kernel.hpp"
#include "kernels/sph/neighbors.hpp"

namespace ejecta::sph {

/// Per-part constants read by the pair loops: [alpha, beta, epsilon, kernel] per part.
inline constexpr int kPartStride = 4;

/// Views shared by the passes.
struct SphViews {
  View<const Real> x, v, mass;
  View<Real> density, volume, h, stress, energy, heating, plastic_strain, grad_v, sound_speed,
      art_stress;
  View<Real> a, history;
  View<const Real> h0, spacing;
  View<const Index> part;
  View<const std::uint8_t> fixed;  ///< held axes (bit per axis)
  View<const Index> offset, count, list;
  View<const Real> part_params;
  Periodic periodic;
};

/// Kernel of a pair: the parts' common kernel, the cubic spline when they differ (symmetric).
EJ_INLINE KernelKind pairKernel(const SphViews& s, Index i, Index j) {
  const Real ki = s.part_params[kPartStride * s.part[i] + 3];
  const Real kj = s.part_params[kPartStride * s.part[j] + 3];
  return ki == kj ? static_cast<KernelKind>(static_cast<int>(ki)) : KernelKind::CubicSpline;
}

/// Geometry of a listed pair at the current positions: separation d = x_i - x_j (nearest
/// image), v_ij, r, and the kernel at h_ij = (h_i + h_j)/2.
struct SphPair {
  Real d[3], dv[3];
  Real r2, r;
  KernelKind kernel;
  Real w, dw_r;  ///< W(r, h_ij) and (dW/dr) / r
};

/// Fills p for (i, j); false when the pair lies outside the support 2 h_ij (listed through the
/// Verlet skin only) or coincides.
EJ_INLINE bool pairAt(const SphViews& s, Index i, Index j, SphPair& p, Real back = 0.0) {
  for (int a = 0; a < 3; ++a) {
    p.d[a] = s.x[3 * i + a] - s.x[3 * j + a];
    p.dv[a] = s.v[3 * i + a] - s.v[3 * j + a];
  }
  s.periodic.nearestImage(p.d);
  for (int a = 0; a < 3; ++a) p.d[a] -= back * p.dv[a];
  p.r2 = p.d[0] * p.d[0] + p.d[1] * p.d[1] + p.d[2] * p.d[2];
  const Real hij = 0.5 * (s.h[i] + s.h[j]);
  if (!(p.r2 > 0.0) || p.r2 >= 4.0 * hij * hij) return false;
  p.r = std::sqrt(p.r2);
  p.kernel = pairKernel(s, i, j);
  p.w = kernelValueGradInv(p.kernel, p.r, 2.0 / (s.h[i] + s.h[j]), p.dw_r);
  return true;
}

/// Velocity gradient L_i = -sum_j (m_j / rho_j) (v_i - v_j) (x) grad_i W_ij, with
/// h_ij = (h_i + h_j)/2. Its trace gives the continuity equation d rho_i/dt = -rho_i tr L_i (the
/// volume-weighted form, which stays smooth across a density jump), and sigma_i : L_i / rho_i is
/// the work term that matches the momentum equation below (semi-discrete energy conservation).
struct SphGradient {
  SphViews s;
  Real dt;  ///< step just taken: the pair geometry is taken at mid-step, x^{n+1} - dt/2 v^{n+1/2}
  EJ_HD void operator()(Index i) const {
    Real L[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    const Index o = s.offset[i], n = s.count[i];
    for (Index k = 0; k < n; ++k) {
      const Index j = s.list[o + k];
      SphPair q;
      if (!pairAt(s, i, j, q, 0.5 * dt)) continue;
      const Real f = -s.volume[j] * q.dw_r;  // -(m_j / rho_j) grad W = f d
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) L[3 * a + b] += f * q.dv[a] * q.d[b];
    }
    for (int c = 0; c < 9; ++c) s.grad_v[9 * i + c] = L[c];
  }
};

/// Eigen-decomposition of a symmetric 3x3 (Jacobi rotations): A = Q diag(w) Q^T.
EJ_INLINE void symmetricEigen(const math::Sym& s, Real w[3], Real Q[3][3]) {
  Real A[3][3] = {{s.c[0], s.c[3], s.c[5]}, {s.c[3], s.c[1], s.c[4]}, {s.c[5], s.c[4], s.c[2]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Q[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 12; ++sweep) {
    const Real off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
    const Real scale = A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2];
    if (off <= 1e-30 * scale || off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (A[p][q] == 0.0) continue;
        const Real theta = (A[q][q] - A[p][p]) / (2.0 * A[p][q]);
        const Real t =
            (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const Real c = 1.0 / std::sqrt(t * t + 1.0), sn = t * c;
        for (int k = 0; k < 3; ++k) {
          const Real akp = A[k][p], akq = A[k][q];
          A[k][p] = c * akp - sn * akq;
          A[k][q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const Real apk = A[p][k], aqk = A[q][k];
          A[p][k] = c * apk - sn * aqk;
          A[q][k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const Real qkp = Q[k][p], qkq = Q[k][q];
          Q[k][p] = c * qkp - sn * qkq;
          Q[k][q] = sn * qkp + c * qkq;
        }
      }
  }
  for (int k = 0; k < 3; ++k) w[k] = A[k][k];
}

/// Monaghan (2000) artificial stress of one particle: in principal axes, R_a = -eps sigma_a /
/// rho^2 for tensile principal stresses (sigma_a > 0), zero otherwise; rotated back.
EJ_INLINE math::Sym artificialStress(const math::Sym& sigma, Real rho, Real eps) {
  Real w[3], Q[3][3];
  symmetricEigen(sigma, w, Q);
  Real r[3];
  for (int k = 0; k < 3; ++k) r[k] = w[k] > 0.0 ? -eps * w[k] / (rho * rho) : 0.0;
  auto comp = [&](int a, int b) {
    return Q[a][0] * r[0] * Q[b][0] + Q[a][1] * r[1] * Q[b][1] + Q[a][2] * r[2] * Q[b][2];
  };
  return math::Sym{{comp(0, 0), comp(1, 1), comp(2, 2), comp(0, 1), comp(1, 2), comp(2, 0)}};
}

struct SphStepParams {
  Real dt;          ///< step just taken (0 on the set-up pass)
  Real time;        ///< t^{n+1}
  Real hmin, hmax;  ///< bounds on h / h0 of the group
  Real art_eps;     ///< artificial stress epsilon of the group (0: off)
  int history_stride;
};

/// Material update of one particle of a group: density by the continuity equation
/// (rho^{n+1} = rho^n exp(-tr D dt)), smoothing length by dh/dt = (h/d) tr D within
/// [hmin h0, hmax h0] with d the particle's free axes (3; 1 for a particle held to motion along
/// one axis, whose volume change is all along it), stress (and energy) by the material model
/// with the SPH velocity gradient.
template <class Model>
struct SphMaterial {
  SphViews s;
  SphStepParams p;
  Model model;
  EJ_HD void operator()(Index i) const {
    const Real* L = &s.grad_v[9 * i];
    materials::StrainIncrement inc;
    inc.D = math::Sym{
        {L[0], L[4], L[8], 0.5 * (L[1] + L[3]), 0.5 * (L[5] + L[7]), 0.5 * (L[6] + L[2])}};
    inc.W = math::Skew{{0.5 * (L[1] - L[3]), 0.5 * (L[5] - L[7]), 0.5 * (L[6] - L[2])}};
    const Real trD = math::trace(inc.D);
    const Real rho_old = s.density[i];
    const Real rho = rho_old * std::exp(-trD * p.dt);
    inc.dt = p.dt;
    inc.rho = rho;
    inc.vdt = p.dt / std::sqrt(rho_old * rho);
    inc.time = p.time;
    inc.length = s.h[i];
    materials::MaterialPoint mp;
    for (int k = 0; k < 6; ++k) mp.sigma.c[k] = s.stress[6 * i + k];
    [[maybe_unused]] const math::Sym sigma_old = mp.sigma;
    mp.eps_p = s.plastic_strain[i];
    mp.history = p.history_stride > 0 ? &s.history[p.history_stride * i] : nullptr;
    mp.e = s.energy[i];
    const Real c = model.update(inc, mp);
    if constexpr (!materials::updatesEnergy<Model>)
      mp.e += 0.5 * math::ddot(math::add(sigma_old, mp.sigma), inc.D) * inc.vdt;
    for (int k = 0; k < 6; ++k) s.stress[6 * i + k] = mp.sigma.c[k];
    s.plastic_strain[i] = mp.eps_p;
    s.energy[i] = mp.e;
    s.density[i] = rho;
    s.volume[i] = s.mass[i] / rho;
    s.sound_speed[i] = c;
    const std::uint8_t held = s.fixed[i];
    const int free_axes = 3 - (held & 1u) - ((held >> 1) & 1u) - ((held >> 2) & 1u);
    Real h = free_axes > 0 ? s.h[i] * std::exp(trD * p.dt / free_axes) : s.h[i];
    const Real lo = p.hmin * s.h0[i], hi = p.hmax * s.h0[i];
    s.h[i] = h < lo ? lo : (h > hi ? hi : h);
    if (p.art_eps > 0.0) {
      const math::Sym R = artificialStress(mp.sigma, rho, p.art_eps);
      for (int k = 0; k < 6; ++k) s.art_stress[6 * i + k] = R.c[k];
    }
  }
};

/// What the force pass reduces: the smallest particle step and its particle.
struct SphForceParams {
  Real gravity[3];
  Real cfl;
  int art_stress;  ///< 1 when the artificial-stress array exists
};

/// Momentum and energy, pair-symmetric:
///   dv_i/dt = sum_j m_j ((sigma_i + sigma_j)/(rho_i rho_j) + f^4 (R_i + R_j) - Pi_ij I) grad_i W
/// (the (sigma_i + sigma_j)/(rho_i rho_j) form: sigma_i sum_j (m_j/rho_j) grad W vanishes for a
/// full neighbourhood whatever the density field, so a contact between gases of different
/// density feels no spurious push; the sigma/rho^2 form gave the light side a kick of
/// sigma_i/rho_i^2 grad rho)
///   de_i/dt (beyond the material's sigma : L / rho) =
///     1/2 sum_j m_j (Pi_ij v_ij . grad_i W - v_ij . f^4 (R_i + R_j) grad_i W),
/// Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij for approaching pairs (Monaghan 1992),
/// mu_ij = h_ij v_ij . x_ij / (r^2 + 0.01 h_ij^2); f = W(r, h_ij) / W(dp_ij, h_ij) with dp the
/// initial spacing (Monaghan 2000). Writes a_i, the heating rate, and the step h_i/(c_i+|v_i|).
struct SphForce {
  SphViews s;
  SphForceParams p;
  EJ_HD void operator()(Index i, ValLoc<Real>& dt_min) const {
    Real acc[3] = {0, 0, 0};
    Real heat = 0.0;
    const Real rho_i = s.density[i];
    const Real inv_rho_i = 1.0 / rho_i;
    const Real* si = &s.stress[6 * i];
    const Index o = s.offset[i], n = s.count[i];
    const Real* pi = &s.part_params[kPartStride * s.part[i]];
    for (Index k = 0; k < n; ++k) {
      const Index j = s.list[o + k];
      SphPair q;
      if (!pairAt(s, i, j, q)) continue;
      const Real* d = q.d;
      const Real* dv = q.dv;
      const Real r2 = q.r2, hij = 0.5 * (s.h[i] + s.h[j]);
      const Real dw_r = q.dw_r;
      Real g[3];
      for (int a = 0; a < 3; ++a) g[a] = dw_r * d[a];  // grad_i W_ij
      const Real rho_j = s.density[j];
      const Real* sj = &s.stress[6 * j];
      // m_j (sigma_i + sigma_j) / (rho_i rho_j) = (V_j / rho_i) (sigma_i + sigma_j): the pair's
      // stress term per unit m_j, with V_j = m_j / rho_j kept by the material pass.
      const Real mj = s.mass[j];
      const Real cs = s.volume[j] * inv_rho_i;
      Real T[6];  // m_j (...) grad W: the stress part carries cs, the rest m_j
      for (int c = 0; c < 6; ++c) T[c] = (si[c] + sj[c]) * cs;
      // Monaghan viscosity, coefficients averaged over the pair's parts.
      const Real vr = dv[0] * d[0] + dv[1] * d[1] + dv[2] * d[2];
      Real Pi = 0.0;
      if (vr < 0.0) {
        const Real* pj = &s.part_params[kPartStride * s.part[j]];
        const Real alpha = 0.5 * (pi[0] + pj[0]), beta = 0.5 * (pi[1] + pj[1]);
        const Real mu = hij * vr / (r2 + 0.01 * hij * hij);
        const Real cij = 0.5 * (s.sound_speed[i] + s.sound_speed[j]);
        Pi = (-alpha * cij * mu + beta * mu * mu) / (0.5 * (rho_i + rho_j));
      }
      Real Rf[6] = {0, 0, 0, 0, 0, 0};
      if (p.art_stress) {
        Real dwr;
        const Real dp = 0.5 * (s.spacing[i] + s.spacing[j]);
        const Real wref = kernelValue(q.kernel, dp, hij, dwr);
        if (wref > 0.0) {
          const Real f = q.w / wref, f4 = f * f * f * f;
          for (int c = 0; c < 6; ++c)
            Rf[c] = f4 * (s.art_stress[6 * i + c] + s.art_stress[6 * j + c]);
        }
      }
      for (int c = 0; c < 6; ++c) T[c] += mj * Rf[c];
      T[0] -= mj * Pi;
      T[1] -= mj * Pi;
      T[2] -= mj * Pi;
      acc[0] += T[0] * g[0] + T[3] * g[1] + T[5] * g[2];
      acc[1] += T[3] * g[0] + T[1] * g[1] + T[4] * g[2];
      acc[2] += T[5] * g[0] + T[4] * g[1] + T[2] * g[2];
      const Real vg = dv[0] * g[0] + dv[1] * g[1] + dv[2] * g[2];
      const Real Rg[3] = {Rf[0] * g[0] + Rf[3] * g[1] + Rf[5] * g[2],
                          Rf[3] * g[0] + Rf[1] * g[1] + Rf[4] * g[2],
                          Rf[5] * g[0] + Rf[4] * g[1] + Rf[2] * g[2]};
      heat += 0.5 * mj * (Pi * vg - (dv[0] * Rg[0] + dv[1] * Rg[1] + dv[2] * Rg[2]));
    }
    for (int a = 0; a < 3; ++a) s.a[3 * i + a] = acc[a] + p.gravity[a];
    s.heating[i] = heat;
    const Real* vi = &s.v[3 * i];
    const Real speed = std::sqrt(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    const Real dt = p.cfl * s.h[i] / (s.sound_speed[i] + speed);
    if (!(dt > 0.0) || !std::isfinite(dt + acc[0] + acc[1] + acc[2] + s.energy[i])) {
      if (dt_min.val > -1.0) dt_min = ValLoc<Real>{-1.0, i};
      return;
    }
    if (dt < dt_min.val) dt_min = ValLoc<Real>{dt, i};
  }
};

/// Central difference for particles: v^{n+1/2} = v^{n-1/2} + dt_avg a^n, x^{n+1} = x^n +
/// dt v^{n+1/2}; the viscous / artificial-stress heating of the last force pass enters e over
/// dt_avg. Reduces the work of gravity over the step (the only external force on particles).
struct SphIntegrate {
  View<Real> x, v, energy;
  View<const Real> a, heating, mass;
  View<const std::uint8_t> fixed;  ///< bit k: velocity component k held at 0
  Real dt_avg, dt;
  Real gravity[3];
  Periodic periodic;
  EJ_HD void operator()(Index i, Real& work) const {
    Real gv = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Real v_old = v[3 * i + k];
      v[3 * i + k] = (fixed[i] >> k) & 1u ? 0.0 : v_old + dt_avg * a[3 * i + k];
      gv += gravity[k] * 0.5 * (v_old + v[3 * i + k]) * dt_avg;
      Real xk = x[3 * i + k] + dt * v[3 * i + k];
      if (periodic.on[k])
        xk -= periodic.len[k] * std::floor((xk - periodic.lo[k]) / periodic.len[k]);
      x[3 * i + k] = xk;
    }
    energy[i] += dt_avg * heating[i];
    work += mass[i] * gv;
  }
};

}  // namespace ejecta::sph
