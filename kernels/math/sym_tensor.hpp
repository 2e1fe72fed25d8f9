/// \file
/// Small fixed-size tensor algebra for kernels: symmetric 3x3 tensors in the order
/// (xx, yy, zz, xy, yz, zx) and the spin as its three independent components.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta::math {

/// Symmetric tensor, components xx yy zz xy yz zx (LS-DYNA order).
struct Sym {
  Real c[6];
};

/// Skew tensor W stored as (w_xy, w_yz, w_zx), W_xy = -W_yx etc.
struct Skew {
  Real c[3];
};

EJ_INLINE Real trace(const Sym& a) {
  return a.c[0] + a.c[1] + a.c[2];
}
/// tr A of a row-major 3x3 A, summed in trace(Sym)'s order (A_xx + A_yy) + A_zz.
EJ_INLINE Real trace3x3(const Real a[9]) {
  return a[0] + a[4] + a[8];
}

/// a : b, counting each off-diagonal component twice.
EJ_INLINE Real ddot(const Sym& a, const Sym& b) {
  return a.c[0] * b.c[0] + a.c[1] * b.c[1] + a.c[2] * b.c[2] +
         2.0 * (a.c[3] * b.c[3] + a.c[4] * b.c[4] + a.c[5] * b.c[5]);
}

EJ_INLINE Sym deviator(const Sym& a) {
  const Real m = trace(a) / 3.0;
  return Sym{{a.c[0] - m, a.c[1] - m, a.c[2] - m, a.c[3], a.c[4], a.c[5]}};
}

/// von Mises equivalent of a deviatoric tensor: sqrt(3/2 s:s).
EJ_INLINE Real vonMisesOfDeviator(const Sym& s) {
  return std::sqrt(1.5 * ddot(s, s));
}

EJ_INLINE Real vonMises(const Sym& a) {
  return vonMisesOfDeviator(deviator(a));
}

/// Jaumann rotation increment: returns dt (W sigma - sigma W) for symmetric sigma and skew W.
EJ_INLINE Sym jaumannIncrement(const Sym& s, const Skew& w, Real dt) {
  // W = [[0, wxy, -wzx], [-wxy, 0, wyz], [wzx, -wyz, 0]].
  const Real wxy = w.c[0], wyz = w.c[1], wzx = w.c[2];
  const Real sxx = s.c[0], syy = s.c[1], szz = s.c[2], sxy = s.c[3], syz = s.c[4], szx = s.c[5];
  // (W s)_ij - (s W)_ij = (W s)_ij + (W s)_ji since (s W) = -(W s)^T.
  const Real ws_xx = wxy * sxy - wzx * szx;
  const Real ws_yy = -wxy * sxy + wyz * syz;
  const Real ws_zz = wzx * szx - wyz * syz;
  const Real ws_xy = wxy * syy - wzx * syz;
  const Real ws_yx = -wxy * sxx + wyz * szx;
  const Real ws_yz = -wxy * szx + wyz * szz;
  const Real ws_zy = wzx * sxy - wyz * syy;
  const Real ws_zx = wzx * sxx - wyz * sxy;
  const Real ws_xz = wxy * syz - wzx * szz;
  return Sym{{2.0 * ws_xx * dt, 2.0 * ws_yy * dt, 2.0 * ws_zz * dt, (ws_xy + ws_yx) * dt,
              (ws_yz + ws_zy) * dt, (ws_zx + ws_xz) * dt}};
}

EJ_INLINE Sym add(const Sym& a, const Sym& b) {
  return Sym{{a.c[0] + b.c[0], a.c[1] + b.c[1], a.c[2] + b.c[2], a.c[3] + b.c[3], a.c[4] + b.c[4],
              a.c[5] + b.c[5]}};
}

EJ_INLINE Sym scale(const Sym& a, Real s) {
  return Sym{{a.c[0] * s, a.c[1] * s, a.c[2] * s, a.c[3] * s, a.c[4] * s, a.c[5] * s}};
}

EJ_INLINE bool isFinite(const Sym& a) {
  Real sum = 0;
  for (int k = 0; k < 6; ++k) sum += a.c[k];
  return std::isfinite(sum);
}

/// Eigenvalues of a symmetric tensor, largest first, in closed form (trigonometric solution
/// of the characteristic cubic for the deviator; exact for a diagonal tensor).
EJ_INLINE void eigenvalues(const Sym& a, Real out[3]) {
  const Real m = trace(a) / 3.0;
  const Real off = a.c[3] * a.c[3] + a.c[4] * a.c[4] + a.c[5] * a.c[5];
  const Real dx = a.c[0] - m, dy = a.c[1] - m, dz = a.c[2] - m;
  const Real p2 = (dx * dx + dy * dy + dz * dz + 2.0 * off) / 6.0;
  if (!(p2 > 0.0)) {
    out[0] = out[1] = out[2] = m;
    return;
  }
  const Real p = std::sqrt(p2);
  // det((a - m I) / p) / 2 = cos(3 phi), clamped against round-off.
  const Real bx = dx / p, by = dy / p, bz = dz / p;
  const Real bxy = a.c[3] / p, byz = a.c[4] / p, bzx = a.c[5] / p;
  const Real det =
      bx * (by * bz - byz * byz) - bxy * (bxy * bz - byz * bzx) + bzx * (bxy * byz - by * bzx);
  Real r = 0.5 * det;
  r = r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r);
  const Real phi = std::acos(r) / 3.0;
  constexpr Real kTwoPiThirds = 2.0943951023931957;
  out[0] = m + 2.0 * p * std::cos(phi);
  out[2] = m + 2.0 * p * std::cos(phi + kTwoPiThirds);
  out[1] = 3.0 * m - out[0] - out[2];
}

/// Eigen-decomposition of a symmetric 3x3 (Jacobi rotations): A = Q diag(w) Q^T.
EJ_INLINE void symmetricEigen(const Sym& s, Real w[3], Real Q[3][3]) {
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

/// The symmetric tensor Q diag(w) Q^T (Q's columns the eigenvectors, as symmetricEigen gives).
EJ_INLINE Sym fromEigen(const Real w[3], const Real Q[3][3]) {
  auto comp = [&](int a, int b) {
    return Q[a][0] * w[0] * Q[b][0] + Q[a][1] * w[1] * Q[b][1] + Q[a][2] * w[2] * Q[b][2];
  };
  return Sym{{comp(0, 0), comp(1, 1), comp(2, 2), comp(0, 1), comp(1, 2), comp(2, 0)}};
}

/// G e for a symmetric G given as its 6 components (xx, yy, zz, xy, yz, zx).
EJ_FORCEINLINE void symApply(const Real G[6], const Real e[3], Real out[3]) {
  out[0] = G[0] * e[0] + G[3] * e[1] + G[5] * e[2];
  out[1] = G[3] * e[0] + G[1] * e[1] + G[4] * e[2];
  out[2] = G[5] * e[0] + G[4] * e[1] + G[2] * e[2];
}

/// The adjugate of a symmetric tensor (6 in, 6 out, same order); returns the determinant.
EJ_FORCEINLINE Real symAdjugate(const Real H[6], Real A[6]) {
  const Real a = H[0], b = H[3], c = H[5], d = H[1], e = H[4], f = H[2];
  A[0] = d * f - e * e, A[3] = c * e - b * f, A[5] = b * e - c * d;
  A[1] = a * f - c * c, A[4] = b * c - a * e, A[2] = a * d - b * b;
  return a * A[0] + b * A[3] + c * A[5];
}

}  // namespace ejecta::math
