/// \file
/// Stress-based SPH (Libersky & Petschek 1991 form, as in LS-DYNA's SPH): the velocity gradient
/// consistent with the continuity equation, the material update on the shared material library,
/// and the symmetric momentum and energy equations with Monaghan viscosity and optional Monaghan
/// artificial stress. Each particle writes only its own entries: results do not depend on the
/// thread count.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <variant>

#include "backends/macros.hpp"
#include "backends/parallel_types.hpp"
#include "backends/view.hpp"
#include "kernels/materials/strain_increment.hpp"
#include "kernels/sph/kernel.hpp"
#include "kernels/sph/neighbors.hpp"

namespace ejecta::sph {

/// Per-part constants read by the pair loops: [alpha, beta, epsilon, kernel, gradient
/// correction (1: on), summation density (1: on), conductivity alpha_u, viscosity
/// reconstruction (1: on)] per part.
inline constexpr int kPartStride = 10;
/// The viscosity reconstruction's closeness factor (forceSum): full reconstruction beyond this
/// many current mean spacings, a Gaussian of this width (in spacings) below it. Chosen on the
/// spherical Noh octant (docs/theory/sph.md): 1.15 overshoots the plateau at 32^3 (+6.7 %), 1.3
/// converges from below like the hexahedra.
inline constexpr Real kReconCloseness = 1.3;
inline constexpr Real kReconClosenessWidth = 0.2;

/// A particle's sums over its list run in kPairLanes partial sums: listed pair k goes to lane
/// k mod kPairLanes, and the lanes are added in one fixed tree (laneTotal). Every addition's order
/// is written here, not chosen by the compiler's vector width: SSE2, AVX2 and AVX-512 (the
/// instruction-set copies, EJ_ISA_CLONES), a build without OpenMP SIMD and the device's one thread
/// per particle give the same sums (decisions.md D-84).
inline constexpr int kPairLanes = 8;
EJ_FORCEINLINE Real laneTotal(const Real a[kPairLanes]) {
  return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
}
/// The lanes of the block of a list of n that starts at entry k0: kPairLanes, fewer in the last.
EJ_FORCEINLINE int laneCount(Index k0, Index n) {
  return n - k0 < kPairLanes ? static_cast<int>(n - k0) : kPairLanes;
}

/// Views shared by the passes.
struct SphViews {
  View<const Real> x, v, mass;
  View<Real> density, volume, h, stress, energy, heating, visc_a, plastic_strain, grad_v,
      sound_speed, art_stress;
  View<Real> div_v;  ///< tr L, where L is not kept (grad_v empty: the fused pass)
  /// With any part's gradient correction (else empty): M^-1 per particle (6) and sigma M^-1 (9).
  View<Real> correction, corrected_stress;
  View<Real> summed_density;  ///< with any part's summation density (else empty)
  /// With any part's ellipsoidal h (else empty: every h isotropic): the shape S per particle
  /// (6, symmetric, largest eigenvalue 1), the kernel's semi-axis tensor h S.
  View<Real> h_shape;
  View<Real> a, history;
  View<const Real> h0, spacing;
  View<const Index> part;
  View<const std::uint8_t> fixed;   ///< held axes (bit per axis)
  View<const std::uint8_t> status;  ///< kParticleBonded: rides on its parent element
  View<const Index> offset, count, list;
  View<const Real> part_params;
  Periodic periodic;
  Mirror mirror;    ///< with a plane on, list entries are 8 j + m (kernels/sph/neighbors.hpp)
  int kernel = -1;  ///< the kernel every part uses, or -1 when the parts differ
  bool conduction = false;      ///< some part has an artificial conductivity
  bool reconstruct = false;     ///< some part's viscosity uses the reconstructed velocities
  bool same_viscosity = false;  ///< every particle part has the same viscosity alpha and beta
};

/// How a pair loop picks its kernel: every part's common one, or per pair (the cubic spline
/// unless both parts ask for the Wendland C2: the pair kernel must be symmetric).
enum class PairKernels { Cubic, Wendland, Mixed };

/// W and (dW/dr)/r of a pair; `wendland` says whether both parts use the Wendland C2 (read only
/// for Mixed). Zero outside the support.
template <PairKernels PK>
EJ_FORCEINLINE Real pairKernel(Real r, Real inv_h, Real inv_r, bool wendland, Real& dw_r) {
  if constexpr (PK == PairKernels::Cubic) {
    return kernelValueGradInv(KernelKind::CubicSpline, r, inv_h, inv_r, dw_r);
  } else if constexpr (PK == PairKernels::Wendland) {
    return kernelValueGradInv(KernelKind::WendlandC2, r, inv_h, inv_r, dw_r);
  } else {
    Real gc, gw;
    const Real wc = kernelValueGradInv(KernelKind::CubicSpline, r, inv_h, inv_r, gc);
    const Real ww = kernelValueGradInv(KernelKind::WendlandC2, r, inv_h, inv_r, gw);
    dw_r = wendland ? gw : gc;
    return wendland ? ww : wc;
  }
}

/// Plain pointers to what the pair loops read, so that a loop reads nothing through the views'
/// structure and the host compiler can vectorise it over the pairs (gathers).
struct PairData {
  const Real* __restrict x;
  const Real* __restrict v;
  const Real* __restrict h;
  const Real* __restrict shape;  ///< h_shape (kAniso loops only)
  const Real* __restrict volume;
  const Index* __restrict part;
  const Real* __restrict part_params;
  Periodic periodic;
  Mirror mirror;
  explicit EJ_FORCEINLINE PairData(const SphViews& s)
      : x(s.x.data()),
        v(s.v.data()),
        h(s.h.data()),
        shape(s.h_shape.data()),
        volume(s.volume.data()),
        part(s.part.data()),
        part_params(s.part_params.data()),
        periodic(s.periodic),
        mirror(s.mirror) {}
  EJ_FORCEINLINE bool wendland(Index i) const {
    return part_params[kPartStride * part[i] + 3] == Real(KernelKind::WendlandC2);
  }
};

/// One listed pair (i, j): separation d = x_i - x_j (nearest image; with kMidStep moved back
/// by back v_ij), v_ij, r^2, h_i + h_j, W and g = (dW/dr)/r at h_ij = (h_i + h_j)/2; g = 0
/// outside the support (listed through the Verlet skin only) or for coincident particles.
/// grad_i W_ij = g q: q = d for isotropic h. With kAniso (ellipsoidal h, the semi-axis tensors
/// H = h S): the pair's H_ij = (H_i + H_j)/2, W = w(|H_ij^-1 d|) / det H_ij, evaluated as c
/// times the isotropic kernel of h* = (h_i + h_j)/2 at the stretched separation d* = G d,
/// G = h* H_ij^-1 (6, symmetric) and c = h*^3 / det H_ij (no cube root per pair), so
/// grad_i W = g q with q = G d* (g and w include c); hij is then the radius of the support
/// ellipsoid along d over 2 (the viscosity's h). W_ij and its gradient stay symmetric and
/// antisymmetric in the pair: momentum is exact as before.
/// With kMirror the entry is 8 j + m and j's image through the planes of m is the neighbour:
/// its position and velocity reflected, and sh[k] the sign of its tensors' shear component
/// xy, yz, zx (k = 0, 1, 2; -1 where one of the two axes is reflected). Shared by the gradient
/// and force loops.
struct PairTerm {
  Real d[3], dv[3], r2, hsum, w, g;
  Index j;
  Real sh[3];
  Real q[3], hij;
  Real G[6], c;  ///< kAniso only
};
template <bool kMirror>
EJ_FORCEINLINE void pairImage(const PairData& P, Index entry, PairTerm& t, Real xj[3], Real vj[3]) {
  if constexpr (kMirror) {
    t.j = entry >> 3;
    const int m = static_cast<int>(entry & 7);
    Real f[3];
    for (int a = 0; a < 3; ++a) {
      const bool r = (m >> a) & 1;
      f[a] = r ? -1.0 : 1.0;
      xj[a] = r ? 2.0 * P.mirror.at[a] - P.x[3 * t.j + a] : P.x[3 * t.j + a];
      vj[a] = f[a] * P.v[3 * t.j + a];
    }
    t.sh[0] = f[0] * f[1], t.sh[1] = f[1] * f[2], t.sh[2] = f[2] * f[0];
  } else {
    t.j = entry;
    for (int a = 0; a < 3; ++a) xj[a] = P.x[3 * t.j + a], vj[a] = P.v[3 * t.j + a];
    t.sh[0] = t.sh[1] = t.sh[2] = 1.0;
  }
}
/// The stretched separation of a pair: G = h* H^-1 of the pair's semi-axis tensor H (6,
/// symmetric positive definite) for the reference length h*; returns h*^3 / det H, the factor
/// that turns the isotropic kernel of h* at |G d| into the ellipsoid's normalised kernel.
EJ_FORCEINLINE Real stretchOf(const Real H[6], Real hs, Real G[6]) {
  Real A[6];
  const Real inv_det = 1.0 / math::symAdjugate(H, A), r = hs * inv_det;
  for (int k = 0; k < 6; ++k) G[k] = A[k] * r;
  return hs * hs * hs * inv_det;
}
template <PairKernels PK, bool kPeriodic, bool kMirror, bool kMidStep, bool kAniso = false>
EJ_FORCEINLINE PairTerm pairTerm(const PairData& P, Index i, Index entry, Real back, bool wend_i) {
  PairTerm t;
  Real xj[3], vj[3];
  pairImage<kMirror>(P, entry, t, xj, vj);
  const Index j = t.j;
  for (int a = 0; a < 3; ++a) {
    t.dv[a] = P.v[3 * i + a] - vj[a];
    t.d[a] = P.x[3 * i + a] - xj[a];
  }
  if constexpr (kPeriodic) P.periodic.nearestImage(t.d);
  if constexpr (kMidStep)
    for (int a = 0; a < 3; ++a) t.d[a] -= back * t.dv[a];
  t.r2 = t.d[0] * t.d[0] + t.d[1] * t.d[1] + t.d[2] * t.d[2];
  if constexpr (kAniso) {
    Real H[6];
    pairSemiAxes(P.h, P.shape, i, j, t.sh, H);
    t.hsum = P.h[i] + P.h[j];
    const Real hs = 0.5 * t.hsum;
    t.c = stretchOf(H, hs, t.G);
    Real ds[3];
    math::symApply(t.G, t.d, ds);
    math::symApply(t.G, ds, t.q);
    const Real rs2 = ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2];
    const bool in = (rs2 > 0.0) & (rs2 < t.hsum * t.hsum);
    const Real rs = std::sqrt(rs2);
    // Along d the support ellipsoid reaches 2 h* r / |d*|: hij is half of it.
    t.hij = in ? hs * std::sqrt(t.r2) / rs : hs;
    Real g;
    t.w = t.c * pairKernel<PK>(rs, 2.0 / t.hsum, 1.0 / (in ? rs : 1.0), wend_i & P.wendland(j), g);
    t.g = in ? t.c * g : 0.0;
  } else {
    t.hsum = P.h[i] + P.h[j];
    const bool in = (t.r2 > 0.0) & (t.r2 < t.hsum * t.hsum);  // r < 2 h_ij
    const Real r = std::sqrt(t.r2);
    Real g;
    t.w = pairKernel<PK>(r, 2.0 / t.hsum, 1.0 / (in ? r : 1.0), wend_i & P.wendland(j), g);
    t.g = in ? g : 0.0;
    t.q[0] = t.d[0], t.q[1] = t.d[1], t.q[2] = t.d[2];
    t.hij = 0.5 * t.hsum;
  }
  return t;
}

/// Velocity gradient of particle i over its list, the pair geometry at mid-step (back = dt/2:
/// x_ij^{n+1} - dt/2 v_ij^{n+1/2}). No jump inside the loop: pairs outside the support add zero.
/// Minv: M^-1 of the correction, 6 (symmetric) or, with kAniso, 9 (row-major; M = sum f d (x) q
/// is not symmetric when the gradient direction q is not d).
template <PairKernels PK, bool kPeriodic, bool kMirror, bool kCorrect, bool kSum,
          bool kAniso = false>
EJ_ISA_CLONES_V4 EJ_INLINE void gradientSum(const SphViews& s, Index i, Real back, Real L[9],
                                            Real Minv[9]) {
  const PairData P(s);
  const Index* __restrict list = s.list.data() + s.offset[i];
  const Index n = s.count[i];
  const bool wend_i = PK == PairKernels::Mixed && P.wendland(i);
  // The lane sums: L (9); kCorrect: M = sum f d (x) q, its xx, yy, zz, xy, yz, zx (6) and with
  // kAniso its yx, zy, xz (3); kSum: sum m_j W_ij at x^{n+1} (1).
  enum { kL = 0, kM = 9, kN = 15, kRho = 18, kSums = 19 };
  Real sum[kSums][kPairLanes] = {};
  for (Index k0 = 0; k0 < n; k0 += kPairLanes) {
    const int m = laneCount(k0, n);
    EJ_SIMD
    for (int l = 0; l < m; ++l) {
      const PairTerm t =
          pairTerm<PK, kPeriodic, kMirror, true, kAniso>(P, i, list[k0 + l], back, wend_i);
      const Real f = -P.volume[t.j] * t.g;  // -(m_j / rho_j) grad W = f q
      const Real fu = f * t.dv[0], fv = f * t.dv[1], fw = f * t.dv[2];
      const Real dx = t.d[0], dy = t.d[1], dz = t.d[2];
      const Real qx = t.q[0], qy = t.q[1], qz = t.q[2];
      if constexpr (kSum) {
        // At the end-of-step separation d + back v_ij (the gradient's is at mid-step).
        Real ee[3] = {dx + back * t.dv[0], dy + back * t.dv[1], dz + back * t.dv[2]};
        if constexpr (kAniso) {
          Real es[3];
          math::symApply(t.G, ee, es);
          for (int a = 0; a < 3; ++a) ee[a] = es[a];
        }
        const Real r = std::sqrt(ee[0] * ee[0] + ee[1] * ee[1] + ee[2] * ee[2]);
        Real unused;
        const Real w = pairKernel<PK>(r, 2.0 / t.hsum, 1.0 / (r > 0.0 ? r : 1.0),
                                      wend_i & P.wendland(t.j), unused);
        sum[kRho][l] += s.mass[t.j] * (kAniso ? t.c * w : w);
      }
      sum[kL][l] += fu * qx, sum[kL + 1][l] += fu * qy, sum[kL + 2][l] += fu * qz;
      sum[kL + 3][l] += fv * qx, sum[kL + 4][l] += fv * qy, sum[kL + 5][l] += fv * qz;
      sum[kL + 6][l] += fw * qx, sum[kL + 7][l] += fw * qy, sum[kL + 8][l] += fw * qz;
      if constexpr (kCorrect) {
        sum[kM][l] += f * dx * qx, sum[kM + 1][l] += f * dy * qy, sum[kM + 2][l] += f * dz * qz;
        sum[kM + 3][l] += f * dx * qy, sum[kM + 4][l] += f * dy * qz, sum[kM + 5][l] += f * dz * qx;
        if constexpr (kAniso)
          sum[kN][l] += f * dy * qx, sum[kN + 1][l] += f * dz * qy, sum[kN + 2][l] += f * dx * qz;
      }
    }
  }
  const Real L0 = laneTotal(sum[kL]), L1 = laneTotal(sum[kL + 1]), L2 = laneTotal(sum[kL + 2]);
  const Real L3 = laneTotal(sum[kL + 3]), L4 = laneTotal(sum[kL + 4]), L5 = laneTotal(sum[kL + 5]);
  const Real L6 = laneTotal(sum[kL + 6]), L7 = laneTotal(sum[kL + 7]), L8 = laneTotal(sum[kL + 8]);
  const Real M0 = laneTotal(sum[kM]), M1 = laneTotal(sum[kM + 1]), M2 = laneTotal(sum[kM + 2]);
  const Real M3 = laneTotal(sum[kM + 3]), M4 = laneTotal(sum[kM + 4]), M5 = laneTotal(sum[kM + 5]);
  const Real N0 = laneTotal(sum[kN]), N1 = laneTotal(sum[kN + 1]), N2 = laneTotal(sum[kN + 2]);
  const Real rho_sum = laneTotal(sum[kRho]);
  L[0] = L0, L[1] = L1, L[2] = L2, L[3] = L3, L[4] = L4, L[5] = L5, L[6] = L6, L[7] = L7, L[8] = L8;
  if constexpr (kSum) {
    Real unused;  // the particle's own term, W(0, h_i)
    Real inv_h = 1.0 / P.h[i];
    if constexpr (kAniso) {  // 1 / (det h S)^(1/3)
      Real adj[6];
      const Real det = math::symAdjugate(&P.shape[6 * i], adj);
      inv_h = 1.0 / std::cbrt(P.h[i] * P.h[i] * P.h[i] * det);
    }
    const Real w0 = pairKernel<PK>(0.0, inv_h, 0.0, wend_i, unused);
    s.summed_density[i] = rho_sum + s.mass[i] * w0;
  }
  // (xx, yy, zz, xy, yz, zx), or with kAniso row-major: I where not corrected
  for (int c = 0; c < (kAniso ? 9 : 6); ++c) Minv[c] = 0.0;
  if constexpr (kAniso)
    Minv[0] = Minv[4] = Minv[8] = 1.0;
  else
    Minv[0] = Minv[1] = Minv[2] = 1.0;
  if constexpr (kCorrect) {
    // Kernel-gradient correction (Randles & Libersky 1996; Bonet & Lok 1999): for v linear in x
    // the sum gives L_true M, with M = I only for a full, even neighbourhood; L M^-1 is exact at
    // free surfaces, interfaces and uneven spacing. Where M is far from I (det < 0.05: a free
    // face, half the support, has about 0.13; a corner, an octant, about 2e-3) the plain sum is
    // kept: below that the inverse amplifies noise (a land mine run lost 13 % of its energy
    // with 1e-3, 2.6 % with 0.05).
    // M row-major; symmetric (N = the transposed entries) unless kAniso.
    const Real m00 = M0, m01 = M3, m02 = kAniso ? N2 : M5;
    const Real m10 = kAniso ? N0 : M3, m11 = M1, m12 = M4;
    const Real m20 = M5, m21 = kAniso ? N1 : M4, m22 = M2;
    const Real c00 = m11 * m22 - m12 * m21, c01 = m02 * m21 - m01 * m22,
               c02 = m01 * m12 - m02 * m11;
    const Real det = m00 * c00 + m10 * c01 + m20 * c02;
    if (det > 0.05) {
      const Real r = 1.0 / det;
      const Real Mi[9] = {c00 * r,
                          c01 * r,
                          c02 * r,
                          (m12 * m20 - m10 * m22) * r,
                          (m00 * m22 - m02 * m20) * r,
                          (m02 * m10 - m00 * m12) * r,
                          (m10 * m21 - m11 * m20) * r,
                          (m01 * m20 - m00 * m21) * r,
                          (m00 * m11 - m01 * m10) * r};
      if constexpr (kAniso) {
        for (int c = 0; c < 9; ++c) Minv[c] = Mi[c];
      } else {
        Minv[0] = Mi[0], Minv[1] = Mi[4], Minv[2] = Mi[8];
        Minv[3] = Mi[1], Minv[4] = Mi[5], Minv[5] = Mi[2];
      }
      const Real Lr[9] = {L0, L1, L2, L3, L4, L5, L6, L7, L8};
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
          L[3 * row + col] =
              Lr[3 * row] * Mi[col] + Lr[3 * row + 1] * Mi[3 + col] + Lr[3 * row + 2] * Mi[6 + col];
    }
  }
}

/// Calls f.template run<PK, kPeriodic, kMirror, kAniso>() for the views' kernel choice,
/// periodicity, symmetry planes and h (kAniso: some part's h is ellipsoidal).
template <class F>
EJ_INLINE void dispatchPairLoop(const SphViews& s, F& f) {
  const bool periodic = s.periodic.on[0] || s.periodic.on[1] || s.periodic.on[2];
  const bool mirror = s.mirror.any();
  auto go = [&](auto pk, auto an) {
    constexpr PairKernels K = decltype(pk)::value;
    constexpr bool A = decltype(an)::value;
    if (mirror) {
      if (periodic)
        f.template run<K, true, true, A>();
      else
        f.template run<K, false, true, A>();
    } else if (periodic) {
      f.template run<K, true, false, A>();
    } else {
      f.template run<K, false, false, A>();
    }
  };
  auto kernel = [&](auto an) {
    if (s.kernel == static_cast<int>(KernelKind::CubicSpline))
      go(std::integral_constant<PairKernels, PairKernels::Cubic>{}, an);
    else if (s.kernel == static_cast<int>(KernelKind::WendlandC2))
      go(std::integral_constant<PairKernels, PairKernels::Wendland>{}, an);
    else
      go(std::integral_constant<PairKernels, PairKernels::Mixed>{}, an);
  };
  if (s.h_shape.empty())
    kernel(std::false_type{});
  else
    kernel(std::true_type{});
}

/// Velocity gradient L_i = -sum_j (m_j / rho_j) (v_i - v_j) (x) grad_i W_ij, with
/// h_ij = (h_i + h_j)/2. Its trace gives the continuity equation d rho_i/dt = -rho_i tr L_i (the
/// volume-weighted form, which stays smooth across a density jump), and sigma_i : L_i / rho_i is
/// the work term that matches the momentum equation below (semi-discrete energy conservation).
struct SphGradient {
  SphViews s;
  Real dt;  ///< step just taken: the pair geometry is taken at mid-step, x^{n+1} - dt/2 v^{n+1/2}
  struct Run {
    const SphViews& s;
    Index i;
    Real back;
    Real* L;
    Real* Minv;
    template <PairKernels PK, bool kPeriodic, bool kMirror, bool kAniso>
    EJ_INLINE void run() {
      const Real* pp = &s.part_params[kPartStride * s.part[i]];
      const bool correct = pp[4] != 0.0, sum = pp[5] != 0.0;
      if (sum) {
        if (correct)
          gradientSum<PK, kPeriodic, kMirror, true, true, kAniso>(s, i, back, L, Minv);
        else
          gradientSum<PK, kPeriodic, kMirror, false, true, kAniso>(s, i, back, L, Minv);
      } else if (correct) {
        gradientSum<PK, kPeriodic, kMirror, true, false, kAniso>(s, i, back, L, Minv);
      } else {
        gradientSum<PK, kPeriodic, kMirror, false, false, kAniso>(s, i, back, L, Minv);
      }
    }
  };
  /// L of particle i (and its correction's M^-1 stored, where kept).
  EJ_HD void sums(Index i, Real L[9]) const {
    Real Minv[9];
    Run r{s, i, 0.5 * dt, L, Minv};
    dispatchPairLoop(s, r);
    if (!s.correction.empty()) {
      const int n = s.h_shape.empty() ? 6 : 9;
      for (int c = 0; c < n; ++c) s.correction[n * i + c] = Minv[c];
    }
  }
  EJ_HD void operator()(Index i) const {
    Real L[9];
    sums(i, L);
    for (int c = 0; c < 9; ++c) s.grad_v[9 * i + c] = L[c];
  }
};

/// Axes a particle moves along (held: bit k set for axis k held at 0); its volume change is
/// all along them, so h follows tr L over this many axes.
EJ_INLINE int freeAxes(std::uint8_t held) {
  return 3 - (held & 1u) - ((held >> 1) & 1u) - ((held >> 2) & 1u);
}
/// h within the part's bounds [lo, hi] (hmin h0, hmax h0).
EJ_INLINE Real clampSmoothingLength(Real h, Real lo, Real hi) {
  return h < lo ? lo : (h > hi ? hi : h);
}

/// The volume and smoothing length at mid-step that the gradient pass takes for every particle,
/// predicted from the particle's rate of the previous step as the material pass integrates
/// them: V^{n+1/2} = V^n exp(dt/2 tr L^{n-1/2}), h^{n+1/2} = h^n exp(dt/2 tr L^{n-1/2} / d)
/// within the part's bounds (d: free axes). With V^n and h^n the stress work of a step pairs
/// with the forces of the step before (first order in dt: decisions.md D-50, D-73).
struct SphMidStep {
  View<const Real> volume, h, h0, grad_v, div_v, part_params;  ///< div_v where grad_v is empty
  View<const Index> part;
  View<const std::uint8_t> status, fixed;
  View<Real> mid_volume, mid_h;
  Real half_dt;
  EJ_HD void operator()(Index i) const {
    const bool moves =
        status[i] != kBondedStatus && status[i] != kDeadStatus && status[i] != kBornStatus;
    const Real div = !moves ? 0.0 : (grad_v.empty() ? div_v[i] : math::trace3x3(&grad_v[9 * i]));
    const Real tr = moves ? half_dt * div : 0.0;
    mid_volume[i] = moves ? volume[i] * std::exp(tr) : volume[i];
    const std::uint8_t held = fixed[i];
    const int free_axes = freeAxes(held);
    if (!moves || free_axes == 0) {
      mid_h[i] = h[i];
      return;
    }
    const Real* pp = &part_params[kPartStride * part[i]];
    const Real hm = h[i] * std::exp(tr / free_axes), lo = pp[8] * h0[i], hi = pp[9] * h0[i];
    mid_h[i] = clampSmoothingLength(hm, lo, hi);
  }
};

/// sigma M^-T of a particle (row-major 3x3; sigma M^-1 where M is symmetric), the stress the
/// corrected force pass pairs: with it the momentum equation is the transpose of the corrected
/// velocity gradient, so the pair work equals the stress work sigma : L M^-1 and total energy
/// is conserved (docs/theory/sph.md).
/// Run after the material pass (the new stress) over the particles of the pair passes.
struct SphCorrectedStress {
  SphViews s;
  EJ_HD void operator()(Index i) const {
    const Real* q = &s.stress[6 * i];
    const Real S[3][3] = {{q[0], q[3], q[5]}, {q[3], q[1], q[4]}, {q[5], q[4], q[2]}};
    Real M[3][3];  // M^-T (M^-1 where M is symmetric)
    if (s.h_shape.empty()) {
      const Real* m = &s.correction[6 * i];
      const Real Ms[3][3] = {{m[0], m[3], m[5]}, {m[3], m[1], m[4]}, {m[5], m[4], m[2]}};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) M[a][b] = Ms[a][b];
    } else {
      const Real* m = &s.correction[9 * i];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) M[a][b] = m[3 * b + a];
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        s.corrected_stress[9 * i + 3 * a + b] =
            S[a][0] * M[0][b] + S[a][1] * M[1][b] + S[a][2] * M[2][b];
  }
};

/// Monaghan (2000) artificial stress of one particle: in principal axes, R_a = -eps sigma_a /
/// rho^2 for tensile principal stresses (sigma_a > 0), zero otherwise; rotated back.
EJ_INLINE math::Sym artificialStress(const math::Sym& sigma, Real rho, Real eps) {
  Real w[3], Q[3][3];
  math::symmetricEigen(sigma, w, Q);
  Real r[3];
  for (int k = 0; k < 3; ++k) r[k] = w[k] > 0.0 ? -eps * w[k] / (rho * rho) : 0.0;
  return math::fromEigen(r, Q);
}

struct SphStepParams {
  Real dt;          ///< step just taken (0 on the set-up pass)
  Real time;        ///< t^{n+1}
  Real hmin, hmax;  ///< bounds on h / h0 of the group
  Real art_eps;     ///< artificial stress epsilon of the group (0: off)
  bool summation;   ///< the group's density by summation
  int history_stride;
  Real max_aspect = 0;  ///< the group's ellipsoidal h: its largest axis ratio (0: isotropic)
};

/// The ellipsoidal h of a particle carried through a step by its velocity gradient L: the
/// semi-axis tensor H = h S goes to (I + dt L) H, whose left stretch (the square root of
/// (I + dt L) H H^T (I + dt L)^T, by its eigen-decomposition) is the new H, so the kernel's
/// ellipsoid deforms (and turns) with the particles around it and its volume follows
/// det(I + dt L), the continuity equation's. The bounds (hmin h0, hmax h0 with h0 the longest
/// semi-axis at birth) hold the longest semi-axis, max_aspect the shortest. Writes h (the
/// longest semi-axis) and S = H / h.
EJ_INLINE void stretchSmoothing(const Real L[9], Real dt, Real lo, Real hi, Real max_aspect,
                                Real& h, Real S[6]) {
  const Real H[3][3] = {{h * S[0], h * S[3], h * S[5]},
                        {h * S[3], h * S[1], h * S[4]},
                        {h * S[5], h * S[4], h * S[2]}};
  Real A[3][3];  // (I + dt L) H
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      A[a][b] =
          H[a][b] + dt * (L[3 * a] * H[0][b] + L[3 * a + 1] * H[1][b] + L[3 * a + 2] * H[2][b]);
  auto bb = [&](int a, int b) { return A[a][0] * A[b][0] + A[a][1] * A[b][1] + A[a][2] * A[b][2]; };
  const math::Sym B{{bb(0, 0), bb(1, 1), bb(2, 2), bb(0, 1), bb(1, 2), bb(2, 0)}};
  Real w[3], Q[3][3];
  math::symmetricEigen(B, w, Q);
  // Each semi-axis at most hi; the longest at least lo (the whole ellipsoid scaled up to it,
  // so a compressed one keeps its shape); the shortest at least the longest / max_aspect.
  Real ax[3], top = 0.0;
  for (int k = 0; k < 3; ++k) {
    ax[k] = std::sqrt(w[k] > 0.0 ? w[k] : 0.0);
    ax[k] = ax[k] > hi ? hi : ax[k];
    top = ax[k] > top ? ax[k] : top;
  }
  if (!(top > 0.0)) {  // (a degenerate step: isotropic at the lower bound)
    for (int k = 0; k < 3; ++k) ax[k] = lo;
    top = lo;
  }
  const Real up = top < lo ? lo / top : 1.0;
  top *= up;
  for (int k = 0; k < 3; ++k) {
    const Real least = top / max_aspect;
    ax[k] *= up;
    ax[k] = (ax[k] < least ? least : ax[k]) / top;
  }
  h = top;
  const math::Sym shape = math::fromEigen(ax, Q);
  for (int k = 0; k < 6; ++k) S[k] = shape.c[k];
}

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
  EJ_HD void operator()(Index i) const { update(i, s.grad_v.data() + 9 * i); }
  /// With the particle's velocity gradient L (9, row-major).
  EJ_HD void update(Index i, const Real* L) const {
    // Bonded: the parent's state (kernels/sph/bonded.hpp); dead: out of the sums, state frozen.
    if (s.status[i] == kBondedStatus || s.status[i] == kDeadStatus) return;
    // A particle born in this pass has its parent's state at this time: the step just taken is
    // in it already, so it takes none here (stress and density as they are, c from the model).
    const Real dt = s.status[i] == kBornStatus ? 0.0 : p.dt;
    materials::StrainIncrement inc;
    inc.D = math::Sym{
        {L[0], L[4], L[8], 0.5 * (L[1] + L[3]), 0.5 * (L[5] + L[7]), 0.5 * (L[6] + L[2])}};
    inc.W = math::Skew{{0.5 * (L[1] - L[3]), 0.5 * (L[5] - L[7]), 0.5 * (L[6] - L[2])}};
    const Real trD = math::trace(inc.D);
    const Real rho_old = s.density[i];
    // Continuity, or (summation density) the sum of the gradient pass at x^{n+1}.
    const bool summed = !s.summed_density.empty() && p.summation && dt > 0.0;
    const Real rho = summed ? s.summed_density[i] : rho_old * std::exp(-trD * dt);
    inc.dt = dt;
    inc.rho = rho;
    inc.vdt = dt / std::sqrt(rho_old * rho);
    inc.time = p.time;
    inc.length = s.h[i];
    materials::MaterialPoint mp =
        materials::loadMaterialPoint(s.stress.data(), s.plastic_strain.data(), s.history.data(),
                                     p.history_stride, s.energy.data(), i);
    [[maybe_unused]] const math::Sym sigma_old = mp.sigma;
    const Real c = model.update(inc, mp);
    if constexpr (!materials::updatesEnergy<Model>)
      mp.e += 0.5 * math::ddot(math::add(sigma_old, mp.sigma), inc.D) * inc.vdt;
    materials::storeMaterialPoint(mp, s.stress.data(), s.plastic_strain.data(), i);
    s.energy[i] = mp.e;
    s.density[i] = rho;
    s.volume[i] = s.mass[i] / rho;
    s.sound_speed[i] = c;
    const Real lo = p.hmin * s.h0[i], hi = p.hmax * s.h0[i];
    if (p.max_aspect > 0.0) {
      Real h = s.h[i];
      stretchSmoothing(L, dt, lo, hi, p.max_aspect, h, &s.h_shape[6 * i]);
      s.h[i] = h;
    } else {
      const int free_axes = freeAxes(s.fixed[i]);
      Real h = free_axes > 0 ? s.h[i] * std::exp(trD * dt / free_axes) : s.h[i];
      s.h[i] = clampSmoothingLength(h, lo, hi);
    }
    if (p.art_eps > 0.0) {
      const math::Sym R = artificialStress(mp.sigma, rho, p.art_eps);
      for (int k = 0; k < 6; ++k) s.art_stress[6 * i + k] = R.c[k];
    }
  }
};

/// The gradient and material passes as one, for the particles of one part (Model: its
/// material; std::monostate: none, the gradient alone), where no pass reads another particle's
/// L (ParticleLayout::velocity_gradient off): L stays in registers and tr L is kept for the next
/// mid-step. The same arithmetic as the two passes: the gradient sums read the mid-step volume
/// and h (scratch), positions, velocities and masses, none of which the material update writes.
template <class Model>
struct SphGradientMaterial {
  SphGradient gradient;  ///< over the mid-step views
  SphMaterial<Model> material;
  EJ_HD void operator()(Index i) const {
    Real L[9];
    gradient.sums(i, L);
    material.s.div_v[i] = math::trace3x3(L);
    if constexpr (!std::is_same_v<Model, std::monostate>) material.update(i, L);
  }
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
/// mu_ij = h_ij v_ij . x_ij / (r^2 + 0.01 h_ij^2), coefficients averaged over the pair's parts;
/// f = W(r, h_ij) / W(dp_ij, h_ij) with dp the initial spacing (Monaghan 2000). Sums of
/// particle i over its list, with no jump inside the loop (see gradientSum).
/// kRecon (pairs whose parts both ask for it, `viscosity.limiter = "reconstruction"`): mu_ij
/// takes the velocities reconstructed linearly to the pair's midpoint from each side's velocity
/// gradient, v_ij - phi/2 (L_i + L_j) x_ij, with the slope ratio limiter
/// phi = 4 A_i A_j / (A_i + A_j)^2 for A = x_ij . L x_ij of one sign (else 0): in smooth flow
/// (uniform convergence included) the reconstructed difference is second order and the
/// viscosity nearly vanishes; across a shock the two sides' slopes differ and phi -> 0 keeps
/// it whole. phi and the reconstruction are symmetric in the pair, so Pi_ij = Pi_ji and the
/// energy equation (with the plain v_ij) still balances the momentum equation exactly.
template <PairKernels PK, bool kPeriodic, bool kMirror, bool kArtStress, bool kCorrected,
          bool kRecon = false, bool kAniso = false, bool kSameVisc = false>
EJ_ISA_CLONES_V4 EJ_INLINE void forceSum(const SphViews& s, Index i, Real acc[3], Real& heating,
                                         Real va[3]) {
  const PairData P(s);
  const Real* __restrict rho = s.density.data();
  const Real* __restrict sig = s.stress.data();
  const Real* __restrict mass = s.mass.data();
  const Real* __restrict c = s.sound_speed.data();
  const Real* __restrict art = s.art_stress.data();
  const Real* __restrict spacing = s.spacing.data();
  const Real* __restrict gv = s.grad_v.data();
  const Index* __restrict list = s.list.data() + s.offset[i];
  const Index n = s.count[i];
  const Real rho_i = rho[i], inv_rho_i = 1.0 / rho_i, c_i = c[i];
  const Real s0 = sig[6 * i], s1 = sig[6 * i + 1], s2 = sig[6 * i + 2];
  const Real s3 = sig[6 * i + 3], s4 = sig[6 * i + 4], s5 = sig[6 * i + 5];
  const Real* __restrict bs = s.corrected_stress.data();  // kCorrected: sigma M^-1, 9 each
  Real Bi[9];
  if constexpr (kCorrected)
    for (int k = 0; k < 9; ++k) Bi[k] = bs[9 * i + k];
  const Real* pp_i = &P.part_params[kPartStride * P.part[i]];
  const Real alpha_i = pp_i[0], beta_i = pp_i[1];
  const bool wend_i = PK == PairKernels::Mixed && P.wendland(i);
  // The lane sums: the acceleration (3), the heating (1), and the viscous and artificial-stress
  // part of the acceleration (3).
  enum { kA = 0, kHeat = 3, kVisc = 4, kSums = 7 };
  Real sum[kSums][kPairLanes] = {};
  for (Index k0 = 0; k0 < n; k0 += kPairLanes) {
    const int m = laneCount(k0, n);
    EJ_SIMD
    for (int l = 0; l < m; ++l) {
      const Index e = list[k0 + l];
      const PairTerm t = pairTerm<PK, kPeriodic, kMirror, false, kAniso>(P, i, e, 0.0, wend_i);
      const Index j = t.j;
      const Real d[3] = {t.d[0], t.d[1], t.d[2]};
      const Real du = t.dv[0], dv = t.dv[1], dw = t.dv[2];
      const Real r2 = t.r2, hsum = t.hsum, hij = t.hij;
      const Real gx = t.g * t.q[0], gy = t.g * t.q[1], gz = t.g * t.q[2];  // grad_i W_ij
      // m_j (sigma_i + sigma_j) / (rho_i rho_j) = (V_j / rho_i) (sigma_i + sigma_j), with
      // V_j = m_j / rho_j kept by the material pass.
      const Real cs = P.volume[j] * inv_rho_i, mj = mass[j];
      Real T0 = (s0 + sig[6 * j]) * cs, T1 = (s1 + sig[6 * j + 1]) * cs;
      Real T2 = (s2 + sig[6 * j + 2]) * cs, T3, T4, T5;
      if constexpr (kMirror) {  // an image's shear across a plane changes sign
        T3 = (s3 + t.sh[0] * sig[6 * j + 3]) * cs, T4 = (s4 + t.sh[1] * sig[6 * j + 4]) * cs;
        T5 = (s5 + t.sh[2] * sig[6 * j + 5]) * cs;
      } else {
        T3 = (s3 + sig[6 * j + 3]) * cs, T4 = (s4 + sig[6 * j + 4]) * cs;
        T5 = (s5 + sig[6 * j + 5]) * cs;
      }
      // Monaghan viscosity, evaluated for every pair and kept for approaching ones: mu = hv / A
      // with hv = h_ij v_ij . x_ij, A = r^2 + 0.01 h_ij^2, over one division.
      const Real* pp = P.part_params;  // part j's constants: pp[pj + c]
      const Index pj = kPartStride * P.part[j];
      Real vr = du * d[0] + dv * d[1] + dw * d[2];
      if constexpr (kRecon) {
        // L_i d and L_j' d, j's gradient through its image's reflections (L'_ab = f_a f_b L_ab:
        // f o (L_j (f o d))).
        const Real* Li = &gv[9 * i];
        const Real* Lj = &gv[9 * j];
        Real f[3] = {1, 1, 1};  // the image's reflections, per axis
        if constexpr (kMirror)
          for (int a = 0; a < 3; ++a) f[a] = ((e >> a) & 1) ? -1.0 : 1.0;
        const Real fd[3] = {f[0] * d[0], f[1] * d[1], f[2] * d[2]};
        Real li[3], lj[3];
        for (int a = 0; a < 3; ++a) {
          li[a] = Li[3 * a] * d[0] + Li[3 * a + 1] * d[1] + Li[3 * a + 2] * d[2];
          lj[a] = f[a] * (Lj[3 * a] * fd[0] + Lj[3 * a + 1] * fd[1] + Lj[3 * a + 2] * fd[2]);
        }
        const Real Ai = li[0] * d[0] + li[1] * d[1] + li[2] * d[2];
        const Real Aj = lj[0] * d[0] + lj[1] * d[1] + lj[2] * d[2];
        // The slope ratio limiter (minmod: the smaller ratio of the two sides' slopes), and a
        // closeness factor: pairs nearer than 1.3 mean spacings (the current spacing, dp h / h0)
        // keep the viscosity (nearly) whole, or particles stream through each other in the
        // shock, where both sides' slopes agree.
        const Real AA = Ai * Aj;
        const Real phi = AA > 0.0 ? (Ai * Ai < Aj * Aj ? Ai / Aj : Aj / Ai) : 0.0;
        const Real* __restrict h0 = s.h0.data();
        const Real dpi = spacing[i] * P.h[i] / h0[i], dpj = spacing[j] * P.h[j] / h0[j];
        const Real eta = std::sqrt(r2) / (0.5 * (dpi + dpj));
        const Real q = (eta - kReconCloseness) / kReconClosenessWidth;
        const Real close = eta < kReconCloseness ? std::exp(-q * q) : 1.0;
        vr -= 0.5 * pp_i[7] * pp[pj + 7] * close * phi * (Ai + Aj);
      }
      // kSameVisc: every part's alpha and beta are i's, and so is the pair's mean (a + a and half
      // of it are exact): j's part is not read.
      const Real alpha = kSameVisc ? alpha_i : 0.5 * (alpha_i + pp[pj]);
      const Real beta = kSameVisc ? beta_i : 0.5 * (beta_i + pp[pj + 1]);
      const Real hv = hij * vr, A = r2 + 0.01 * hij * hij;
      const Real Pi_all = (-alpha * 0.5 * (c_i + c[j]) * hv * A + beta * hv * hv) /
                          (A * A * 0.5 * (rho_i + rho[j]));
      const Real Pi = vr < 0.0 ? Pi_all : 0.0;
      Real Rg = 0.0;                   // v_ij . f^4 (R_i + R_j) grad W
      Real E[6] = {0, 0, 0, 0, 0, 0};  // kCorrected: the artificial stress term alone
      if constexpr (kArtStress) {
        // (kAniso: at the spacing along d, stretched as d is: dp h* / hij)
        const Real dp = kAniso ? 0.25 * (spacing[i] + spacing[j]) * hsum / hij
                               : 0.5 * (spacing[i] + spacing[j]);
        Real unused;
        const Real wref = pairKernel<PK>(dp, 2.0 / hsum, 1.0 / dp, wend_i & P.wendland(j), unused);
        const Real f = wref > 0.0 ? t.w / wref : 0.0, f4 = f * f * f * f;
        const Real R0 = f4 * mj * (art[6 * i] + art[6 * j]);
        const Real R1 = f4 * mj * (art[6 * i + 1] + art[6 * j + 1]);
        const Real R2 = f4 * mj * (art[6 * i + 2] + art[6 * j + 2]);
        const Real R3 = f4 * mj * (art[6 * i + 3] + t.sh[0] * art[6 * j + 3]);
        const Real R4 = f4 * mj * (art[6 * i + 4] + t.sh[1] * art[6 * j + 4]);
        const Real R5 = f4 * mj * (art[6 * i + 5] + t.sh[2] * art[6 * j + 5]);
        Rg = du * (R0 * gx + R3 * gy + R5 * gz) + dv * (R3 * gx + R1 * gy + R4 * gz) +
             dw * (R5 * gx + R4 * gy + R2 * gz);
        T0 += R0, T1 += R1, T2 += R2, T3 += R3, T4 += R4, T5 += R5;
        E[0] = R0, E[1] = R1, E[2] = R2, E[3] = R3, E[4] = R4, E[5] = R5;
      }
      const Real mPi = mj * Pi;
      if constexpr (kCorrected) {
        // (sigma_i M_i^-1 + sigma_j M_j^-1) grad_i W in place of (sigma_i + sigma_j) grad_i W;
        // the viscosity and the artificial stress keep the plain form (their own work is booked
        // with it in the heating). An image's tensor changes sign where one index is reflected.
        const Real* Bj = &bs[9 * j];
        const Real f01 = t.sh[0], f12 = t.sh[1], f20 = t.sh[2];
        const Real B00 = (Bi[0] + Bj[0]) * cs + E[0] - mPi;
        const Real B01 = (Bi[1] + f01 * Bj[1]) * cs + E[3];
        const Real B02 = (Bi[2] + f20 * Bj[2]) * cs + E[5];
        const Real B10 = (Bi[3] + f01 * Bj[3]) * cs + E[3];
        const Real B11 = (Bi[4] + Bj[4]) * cs + E[1] - mPi;
        const Real B12 = (Bi[5] + f12 * Bj[5]) * cs + E[4];
        const Real B20 = (Bi[6] + f20 * Bj[6]) * cs + E[5];
        const Real B21 = (Bi[7] + f12 * Bj[7]) * cs + E[4];
        const Real B22 = (Bi[8] + Bj[8]) * cs + E[2] - mPi;
        sum[kA][l] += B00 * gx + B01 * gy + B02 * gz;
        sum[kA + 1][l] += B10 * gx + B11 * gy + B12 * gz;
        sum[kA + 2][l] += B20 * gx + B21 * gy + B22 * gz;
      } else {
        T0 -= mPi, T1 -= mPi, T2 -= mPi;
        sum[kA][l] += T0 * gx + T3 * gy + T5 * gz;
        sum[kA + 1][l] += T3 * gx + T1 * gy + T4 * gz;
        sum[kA + 2][l] += T5 * gx + T4 * gy + T2 * gz;
      }
      sum[kHeat][l] += 0.5 * (mPi * (du * gx + dv * gy + dw * gz) - Rg);
      sum[kVisc][l] += E[0] * gx + E[3] * gy + E[5] * gz - mPi * gx;
      sum[kVisc + 1][l] += E[3] * gx + E[1] * gy + E[4] * gz - mPi * gy;
      sum[kVisc + 2][l] += E[5] * gx + E[4] * gy + E[2] * gz - mPi * gz;
    }
  }
  const Real ax = laneTotal(sum[kA]), ay = laneTotal(sum[kA + 1]), az = laneTotal(sum[kA + 2]);
  const Real vx = laneTotal(sum[kVisc]), vy = laneTotal(sum[kVisc + 1]);
  const Real vz = laneTotal(sum[kVisc + 2]);
  Real heat = laneTotal(sum[kHeat]);
  acc[0] = ax, acc[1] = ay, acc[2] = az;
  va[0] = vx, va[1] = vy, va[2] = vz;
  // Artificial conductivity (Price 2008), a loop of its own so that parts without it pay
  // nothing: du_i/dt += m_j / rho_ij alpha_u v_sig (u_i - u_j) r^.grad_i W, with
  // v_sig = sqrt(|p_i - p_j| / rho_ij) and r^.grad W = g r: antisymmetric in the pair (energy
  // exact); it spreads a jump of u across a contact that the pressure does not cross.
  if (s.conduction) {
    const Real* __restrict u = s.energy.data();
    const Real cond_i = pp_i[6], p_i = -(s0 + s1 + s2) / 3.0, u_i = u[i];
    Real csum[kPairLanes] = {};
    for (Index k0 = 0; k0 < n; k0 += kPairLanes) {
      const int m = laneCount(k0, n);
      EJ_SIMD
      for (int l = 0; l < m; ++l) {
        const PairTerm t =
            pairTerm<PK, kPeriodic, kMirror, false, kAniso>(P, i, list[k0 + l], 0.0, wend_i);
        const Index j = t.j;
        const Real cond = 0.5 * (cond_i + P.part_params[kPartStride * P.part[j] + 6]);
        const Real rho_ij = 0.5 * (rho_i + rho[j]);
        const Real p_j = -(sig[6 * j] + sig[6 * j + 1] + sig[6 * j + 2]) / 3.0;
        const Real dp = p_i > p_j ? p_i - p_j : p_j - p_i;
        // r^.grad_i W r = g (q . d)
        const Real gr = kAniso ? t.g * (t.q[0] * t.d[0] + t.q[1] * t.d[1] + t.q[2] * t.d[2]) /
                                     (t.r2 > 0.0 ? std::sqrt(t.r2) : 1.0)
                               : t.g * std::sqrt(t.r2);
        csum[l] += mass[j] / rho_ij * cond * std::sqrt(dp / rho_ij) * (u_i - u[j]) * gr;
      }
    }
    heat += laneTotal(csum);
  }
  heating = heat;
}

/// What the force pass reduces: the smallest particle step and its particle.
struct SphForceParams {
  Real gravity[3];
  Real cfl;
  int art_stress;  ///< 1 when the artificial-stress array exists
};

/// The momentum and energy sums (forceSum), the heating rate, and the step h_i/(c_i+|v_i|).
struct SphForce {
  SphViews s;
  SphForceParams p;
  struct Run {
    const SphViews& s;
    Index i;
    bool art, corrected;
    Real* acc;
    Real& heat;
    Real* va;
    template <PairKernels PK, bool kPeriodic, bool kMirror, bool kAniso>
    EJ_INLINE void run() {
      // (the reconstruction reads j's part whatever the viscosity)
      if (s.reconstruct)
        go<PK, kPeriodic, kMirror, true, kAniso, false>();
      else if (s.same_viscosity)
        go<PK, kPeriodic, kMirror, false, kAniso, true>();
      else
        go<PK, kPeriodic, kMirror, false, kAniso, false>();
    }
    template <PairKernels PK, bool kPeriodic, bool kMirror, bool kRecon, bool kAniso, bool kSame>
    EJ_INLINE void go() {
      if (corrected) {
        if (art)
          forceSum<PK, kPeriodic, kMirror, true, true, kRecon, kAniso, kSame>(s, i, acc, heat, va);
        else
          forceSum<PK, kPeriodic, kMirror, false, true, kRecon, kAniso, kSame>(s, i, acc, heat, va);
      } else if (art) {
        forceSum<PK, kPeriodic, kMirror, true, false, kRecon, kAniso, kSame>(s, i, acc, heat, va);
      } else {
        forceSum<PK, kPeriodic, kMirror, false, false, kRecon, kAniso, kSame>(s, i, acc, heat, va);
      }
    }
  };
  EJ_HD void operator()(Index i, ValLoc<Real>& dt_min) const {
    Real acc[3], heat, va[3];
    Run r{s, i, p.art_stress != 0, !s.corrected_stress.empty(), acc, heat, va};
    dispatchPairLoop(s, r);
    s.heating[i] = heat;
    for (int a = 0; a < 3; ++a) s.visc_a[3 * i + a] = va[a];
    if (s.status[i] == kBondedStatus) {
      // Bonded: the SPH force alone goes to the parent's nodes, whose step limits the run's.
      for (int a = 0; a < 3; ++a) s.a[3 * i + a] = acc[a];
      return;
    }
    for (int a = 0; a < 3; ++a) s.a[3 * i + a] = acc[a] + p.gravity[a];
    const Real* vi = &s.v[3 * i];
    const Real speed = std::sqrt(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    // (an ellipsoidal h: its shortest semi-axis)
    const Real h = s.h_shape.empty() ? s.h[i] : shortestSemiAxis(s.h[i], &s.h_shape[6 * i]);
    const Real dt = p.cfl * h / (s.sound_speed[i] + speed);
    // dt is +inf for a particle at rest in a cold gas (no wave speed): it sets no step.
    if (!(dt > 0.0) || std::isnan(dt) || !std::isfinite(acc[0] + acc[1] + acc[2] + s.energy[i])) {
      if (dt_min.val > -1.0) dt_min = ValLoc<Real>{-1.0, i};
      return;
    }
    if (dt < dt_min.val) dt_min = ValLoc<Real>{dt, i};
  }
};

/// A pass over a list of particles (the free ones and the bonded ones with a free neighbour):
/// f(ids[k]) for k in the range, so bonded particles with nothing near cost nothing.
template <class F>
struct OverParticles {
  F f;
  View<const Index> ids;
  EJ_HD void operator()(Index k) const { f(ids[k]); }
  template <class Acc>
  EJ_HD void operator()(Index k, Acc& acc) const {
    f(ids[k], acc);
  }
};

/// Central difference for particles: v^{n+1/2} = v^{n-1/2} + dt_avg a^n, x^{n+1} = x^n +
/// dt v^{n+1/2}; the viscous / artificial-stress heating of the last force pass enters e over
/// dt_avg, at the mean velocity of the step (docs/theory/sph.md, energy). Reduces the work of
/// gravity over the step (the only external force on particles). a^n is the one gather of the
/// particle force sources: a_SPH + f_contact / m (contact_force empty without particle contact).
struct SphIntegrate {
  View<Real> x, v, energy;
  View<const Real> a, contact_force, heating, visc_a, mass;
  View<const std::uint8_t> fixed;   ///< bit k: velocity component k held at 0
  View<const std::uint8_t> status;  ///< bonded particles move with their parent, not here
  Real dt_avg, dt;
  Real gravity[3];
  Periodic periodic;
  Mirror mirror;  ///< a particle that crosses a symmetry plane is reflected back (a wall)
  EJ_HD void operator()(Index i, Real& work) const {
    if (status[i] == kBondedStatus) return;
    Real gv = 0.0;
    Real a_i[3] = {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
    if (status[i] == kDeadStatus)  // no SPH force pass: gravity is all that acts (and contact)
      for (int k = 0; k < 3; ++k) a_i[k] = gravity[k];
    if (!contact_force.empty()) {
      const Real inv_m = 1.0 / mass[i];
      for (int k = 0; k < 3; ++k) a_i[k] += contact_force[3 * i + k] * inv_m;
    }
    Real dheat = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Real v_old = v[3 * i + k];
      v[3 * i + k] = (fixed[i] >> k) & 1u ? 0.0 : v_old + dt_avg * a_i[k];
      gv += gravity[k] * 0.5 * (v_old + v[3 * i + k]) * dt_avg;
      dheat -= visc_a[3 * i + k] * 0.5 * (v[3 * i + k] - v_old);
      Real xk = x[3 * i + k] + dt * v[3 * i + k];
      if (periodic.on[k])
        xk -= periodic.len[k] * std::floor((xk - periodic.lo[k]) / periodic.len[k]);
      if (mirror.on[k] && mirror.side[k] * (xk - mirror.at[k]) < 0.0) {
        // Specular: its image crossed the other way; the kinetic energy is unchanged.
        xk = 2.0 * mirror.at[k] - xk;
        v[3 * i + k] = -v[3 * i + k];
      }
      x[3 * i + k] = xk;
    }
    // The heating of the last force pass was v^{n+1/2} . (its pair forces); their work on the
    // particles over this step is at the step's mean velocity: the difference, -a_visc . dv/2,
    // books it exactly (summed over particles, the pair split of the heating adds up to it).
    // Dead particles had no force pass.
    energy[i] += dt_avg * (heating[i] + (status[i] != kDeadStatus ? dheat : 0.0));
    work += mass[i] * gv;
  }
};

}  // namespace ejecta::sph
