/// \file
/// Flanagan-Belytschko (1981) hourglass control for the one-point hexahedron: hourglass shape
/// vectors orthogonal to linear fields, and the viscous and stiffness resisting forces.
#pragma once

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "kernels/fem/hex8_geometry.hpp"

namespace ejecta::fem {

enum class HourglassForm : int { None = 0, Viscous = 1, Stiffness = 2 };

/// Hourglass base vector Gamma_a at node I: eta*zeta, zeta*xi, xi*eta, xi*eta*zeta.
EJ_INLINE Real hourglassBase(int a, int I) {
  constexpr Real gamma[4][8] = {{1, 1, -1, -1, -1, -1, 1, 1},
                                {1, -1, -1, 1, -1, 1, 1, -1},
                                {1, -1, 1, -1, 1, -1, 1, -1},
                                {-1, 1, -1, 1, 1, -1, 1, -1}};
  return gamma[a][I];
}

/// FB hourglass shape vectors g_aI = Gamma_aI - (1/V) (sum_J Gamma_aJ x_iJ) B_iI.
/// sum_I g_aI x_jI = 0 for every linear field, so rigid motion and uniform strain excite no
/// hourglass force (FB 1981, eq. 3.19 without the 1/8 normalisation).
EJ_INLINE void hourglassShapeVectors(const Hex8Coords& X, const Hex8Geometry& geo, Real g[4][8]) {
  const Real inv_v = 1.0 / geo.volume;
  for (int a = 0; a < 4; ++a) {
    Real h[3];
    for (int i = 0; i < 3; ++i) {
      Real s = 0.0;
      for (int I = 0; I < 8; ++I) s += hourglassBase(a, I) * X.x[i][I];
      h[i] = s * inv_v;
    }
    for (int I = 0; I < 8; ++I)
      g[a][I] =
          hourglassBase(a, I) - (h[0] * geo.B[0][I] + h[1] * geo.B[1][I] + h[2] * geo.B[2][I]);
  }
}

/// Hourglass mode rates q_ia = sum_I v_iI g_aI (m/s).
EJ_INLINE void hourglassModeRates(const Real v[3][8], const Real g[4][8], Real q[3][4]) {
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 4; ++a) {
      Real s = 0.0;
      for (int I = 0; I < 8; ++I) s += v[i][I] * g[a][I];
      q[i][a] = s;
    }
}

/// Projections out_a = Gamma_a . a of a nodal scalar field onto the four base vectors, on
/// every lane (the signs written out: additions only).
template <int W>
EJ_FORCEINLINE void hourglassProjectBatch(const Real a[8][W], Real out[4][W]) {
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    const Real s01 = a[0][w] + a[1][w], d01 = a[0][w] - a[1][w];
    const Real s23 = a[2][w] + a[3][w], d23 = a[2][w] - a[3][w];
    const Real s45 = a[4][w] + a[5][w], d45 = a[4][w] - a[5][w];
    const Real s67 = a[6][w] + a[7][w], d67 = a[6][w] - a[7][w];
    out[0][w] = s01 - s23 - s45 + s67;
    out[1][w] = d01 - d23 - d45 + d67;
    out[2][w] = d01 + d23 + d45 + d67;
    out[3][w] = -d01 - d23 + d45 + d67;
  }
}

/// f_I = -sum_a Q_a Gamma_aI for one axis on every lane (the transpose of the projection),
/// written as 0 - (...) so that it is bitwise a subtraction from a zeroed force.
template <int W>
EJ_FORCEINLINE void hourglassSpreadBatch(const Real Q[4][W], Real f[8][W]) {
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    const Real p = Q[0][w] + Q[1][w], m = Q[0][w] - Q[1][w];
    const Real r = Q[2][w] - Q[3][w], t = Q[2][w] + Q[3][w];
    f[0][w] = 0.0 - (p + r);
    f[1][w] = 0.0 - (m - r);
    f[2][w] = 0.0 - (r - p);
    f[3][w] = 0.0 - (-m - r);
    f[4][w] = 0.0 - (t - p);
    f[5][w] = 0.0 - (-m - t);
    f[6][w] = 0.0 - (p + t);
    f[7][w] = 0.0 - (m - t);
  }
}

/// Adds the nodal forces f_iI -= sum_a Q_ia g_aI of the generalised hourglass forces Q (N).
/// Reference form with explicit shape vectors; the element update uses the algebraically equal
/// split g = Gamma - h B (see hex8_element_update.hpp), tested against this one.
EJ_INLINE void addHourglassForces(const Real Q[3][4], const Real g[4][8], Real f[3][8]) {
  for (int i = 0; i < 3; ++i)
    for (int I = 0; I < 8; ++I)
      f[i][I] -= Q[i][0] * g[0][I] + Q[i][1] * g[1][I] + Q[i][2] * g[2][I] + Q[i][3] * g[3][I];
}

}  // namespace ejecta::fem
