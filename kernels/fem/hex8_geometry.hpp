/// \file
/// Geometry of the 8-node hexahedron: the exact mean-gradient (Flanagan-Belytschko) operator
/// B_iI = dV/dx_iI, the volume, and the face areas used by the characteristic length.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta::fem {

/// Natural coordinate of node I along axis a, each -1 or +1. Node order (LS-DYNA):
/// xi = (-,+,+,-,-,+,+,-), eta = (-,-,+,+,-,-,+,+), zeta = (-,-,-,-,+,+,+,+).
EJ_INLINE Real hex8NodeNatural(int I, int a) {
  constexpr Real xi[3][8] = {
      {-1, 1, 1, -1, -1, 1, 1, -1}, {-1, -1, 1, 1, -1, -1, 1, 1}, {-1, -1, -1, -1, 1, 1, 1, 1}};
  return xi[a][I];
}

/// Trilinear shape functions N_I = (1 + xi xi_I)(1 + eta eta_I)(1 + zeta zeta_I) / 8.
EJ_INLINE void hex8ShapeFunctions(Real xi, Real eta, Real zeta, Real N[8]) {
  for (int I = 0; I < 8; ++I)
    N[I] = 0.125 * (1.0 + xi * hex8NodeNatural(I, 0)) * (1.0 + eta * hex8NodeNatural(I, 1)) *
           (1.0 + zeta * hex8NodeNatural(I, 2));
}

/// Element coordinates gathered from the nodes, one row per axis.
struct Hex8Coords {
  Real x[3][8];
};

/// Result of the geometry pass.
struct Hex8Geometry {
  Real B[3][8];        ///< B_iI = dV/dx_iI = integral of dN_I/dx_i over the element (m^2)
  Real volume;         ///< exact trilinear volume (m^3)
  Real max_face_area;  ///< largest face area (m^2), for l_e = V / A_max
};

EJ_INLINE void cross(const Real a[3], const Real b[3], Real out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/// W elements side by side, lane fastest (X[i][I][w]: axis i of node I of element w). Every
/// geometry function below is written once in this lane form, and each lane's arithmetic is the
/// same whatever W is; the scalar forms are W = 1. The loops over w are what the compiler
/// vectorises across elements.
template <int W>
struct Hex8GeometryBatch {
  Real B[3][8][W];
  Real volume[W];
};

/// One row of the exact mean gradient. dV/dx_I depends only on the y and z rows, bilinearly:
/// dV/dx_I = sum_JK C_IJK y_J z_K with C antisymmetric in J, K and entries multiples of 1/12.
/// Called as (a, b) = (y, z) it returns B_x; (z, x) gives B_y and (x, y) gives B_z by the
/// cyclic symmetry of V. The coefficients were generated from the face-flux form (see
/// computeHex8GeometryBatch) in exact rational arithmetic; FB 1981 (eq. 79) give the same form.
template <int W>
EJ_FORCEINLINE void hex8GradientComponentBatch(const Real a[8][W], const Real b[8][W],
                                               Real out[8][W]) {
  const Real k = 1.0 / 12.0;
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    out[0][w] =
        k * (a[1][w] * (-b[2][w] - b[3][w] + b[4][w] + b[5][w]) + a[2][w] * (b[1][w] - b[3][w]) +
             a[3][w] * (b[1][w] + b[2][w] - b[4][w] - b[7][w]) +
             a[4][w] * (-b[1][w] + b[3][w] - b[5][w] + b[7][w]) + a[5][w] * (-b[1][w] + b[4][w]) +
             a[7][w] * (b[3][w] - b[4][w]));
    out[1][w] =
        k * (a[0][w] * (b[2][w] + b[3][w] - b[4][w] - b[5][w]) +
             a[2][w] * (-b[0][w] - b[3][w] + b[5][w] + b[6][w]) + a[3][w] * (-b[0][w] + b[2][w]) +
             a[4][w] * (b[0][w] - b[5][w]) + a[5][w] * (b[0][w] - b[2][w] + b[4][w] - b[6][w]) +
             a[6][w] * (-b[2][w] + b[5][w]));
    out[2][w] =
        k * (a[0][w] * (-b[1][w] + b[3][w]) + a[1][w] * (b[0][w] + b[3][w] - b[5][w] - b[6][w]) +
             a[3][w] * (-b[0][w] - b[1][w] + b[6][w] + b[7][w]) + a[5][w] * (b[1][w] - b[6][w]) +
             a[6][w] * (b[1][w] - b[3][w] + b[5][w] - b[7][w]) + a[7][w] * (-b[3][w] + b[6][w]));
    out[3][w] =
        k * (a[0][w] * (-b[1][w] - b[2][w] + b[4][w] + b[7][w]) + a[1][w] * (b[0][w] - b[2][w]) +
             a[2][w] * (b[0][w] + b[1][w] - b[6][w] - b[7][w]) + a[4][w] * (-b[0][w] + b[7][w]) +
             a[6][w] * (b[2][w] - b[7][w]) + a[7][w] * (-b[0][w] + b[2][w] - b[4][w] + b[6][w]));
    out[4][w] =
        k * (a[0][w] * (b[1][w] - b[3][w] + b[5][w] - b[7][w]) + a[1][w] * (-b[0][w] + b[5][w]) +
             a[3][w] * (b[0][w] - b[7][w]) + a[5][w] * (-b[0][w] - b[1][w] + b[6][w] + b[7][w]) +
             a[6][w] * (-b[5][w] + b[7][w]) + a[7][w] * (b[0][w] + b[3][w] - b[5][w] - b[6][w]));
    out[5][w] =
        k * (a[0][w] * (b[1][w] - b[4][w]) + a[1][w] * (-b[0][w] + b[2][w] - b[4][w] + b[6][w]) +
             a[2][w] * (-b[1][w] + b[6][w]) + a[4][w] * (b[0][w] + b[1][w] - b[6][w] - b[7][w]) +
             a[6][w] * (-b[1][w] - b[2][w] + b[4][w] + b[7][w]) + a[7][w] * (b[4][w] - b[6][w]));
    out[6][w] =
        k * (a[1][w] * (b[2][w] - b[5][w]) + a[2][w] * (-b[1][w] + b[3][w] - b[5][w] + b[7][w]) +
             a[3][w] * (-b[2][w] + b[7][w]) + a[4][w] * (b[5][w] - b[7][w]) +
             a[5][w] * (b[1][w] + b[2][w] - b[4][w] - b[7][w]) +
             a[7][w] * (-b[2][w] - b[3][w] + b[4][w] + b[5][w]));
    out[7][w] =
        k * (a[0][w] * (-b[3][w] + b[4][w]) + a[2][w] * (b[3][w] - b[6][w]) +
             a[3][w] * (b[0][w] - b[2][w] + b[4][w] - b[6][w]) +
             a[4][w] * (-b[0][w] - b[3][w] + b[5][w] + b[6][w]) + a[5][w] * (-b[4][w] + b[6][w]) +
             a[6][w] * (b[2][w] + b[3][w] - b[4][w] - b[5][w]));
  }
}

/// Computes B exactly. dV/dx_I is the flux of node I's shape function through the boundary,
/// a sum over the three faces that contain I. For a bilinear face with nodes a = 0..3 at
/// (s_a, t_a) = (-,-), (+,-), (+,+), (-,+): x_s = A + H t, x_t = C + H s with
/// A = (-x0+x1+x2-x3)/4, C = (-x0-x1+x2+x3)/4, H = (x0-x1+x2-x3)/4, so
/// n dA = (AxC + s AxH + t HxC) ds dt and
/// integral N_a n dA = AxC + (s_a/3) AxH + (t_a/3) HxC.
/// Summed over the faces, this is the bilinear form of hex8GradientComponentBatch, which is what
/// is evaluated (straight-line code, each B entry written once). The volume follows from Euler's
/// theorem for the cubic V(x): V = (1/3) sum_iI x_iI B_iI.
template <int W>
EJ_FORCEINLINE void computeHex8GeometryBatch(const Real X[3][8][W], Hex8GeometryBatch<W>& g) {
  hex8GradientComponentBatch<W>(X[1], X[2], g.B[0]);
  hex8GradientComponentBatch<W>(X[2], X[0], g.B[1]);
  hex8GradientComponentBatch<W>(X[0], X[1], g.B[2]);
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    Real v = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int I = 0; I < 8; ++I) v += X[i][I][w] * g.B[i][I][w];
    g.volume[w] = v / 3.0;
  }
}

/// Squared area of face (n0..n3) on every lane: its area vector, the integral of n dA, is
/// (x2 - x0) x (x3 - x1) / 2.
template <int W>
EJ_FORCEINLINE void hex8FaceArea2Batch(const Real X[3][8][W], int n0, int n1, int n2, int n3,
                                       Real out[W]) {
  EJ_SIMD
  for (int w = 0; w < W; ++w) {
    Real d1[3], d2[3], n[3];
    for (int i = 0; i < 3; ++i) {
      d1[i] = X[i][n2][w] - X[i][n0][w];
      d2[i] = X[i][n3][w] - X[i][n1][w];
    }
    cross(d1, d2, n);
    out[w] = 0.25 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
}

/// Largest face area (m^2) on every lane, for l_e = V / A_max. Faces (node quadruples
/// counter-clockwise seen from outside): bottom, top, front (eta = -1), back, left (xi = -1),
/// right; the largest is taken in that order.
template <int W>
EJ_FORCEINLINE void hex8MaxFaceAreaBatch(const Real X[3][8][W], Real out[W]) {
  constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  Real a2[W], f[W];
  hex8FaceArea2Batch<W>(X, kFaces[0][0], kFaces[0][1], kFaces[0][2], kFaces[0][3], a2);
  for (int k = 1; k < 6; ++k) {
    hex8FaceArea2Batch<W>(X, kFaces[k][0], kFaces[k][1], kFaces[k][2], kFaces[k][3], f);
    EJ_SIMD
    for (int w = 0; w < W; ++w) a2[w] = f[w] > a2[w] ? f[w] : a2[w];
  }
  EJ_SIMD
  for (int w = 0; w < W; ++w) out[w] = std::sqrt(a2[w]);
}

/// A per-node field of one element (3 x 8) to the one-lane form, and back.
EJ_FORCEINLINE void hex8ToLane(const Real in[3][8], Real out[3][8][1]) {
  for (int i = 0; i < 3; ++i)
    for (int I = 0; I < 8; ++I) out[i][I][0] = in[i][I];
}
EJ_FORCEINLINE void hex8FromLane(const Real in[3][8][1], Real out[3][8]) {
  for (int i = 0; i < 3; ++i)
    for (int I = 0; I < 8; ++I) out[i][I] = in[i][I][0];
}

/// B, volume and largest face area of one element.
EJ_FORCEINLINE void computeHex8Geometry(const Hex8Coords& X, Hex8Geometry& g) {
  Real Y[3][8][1];
  hex8ToLane(X.x, Y);
  Hex8GeometryBatch<1> b;
  computeHex8GeometryBatch<1>(Y, b);
  hex8FromLane(b.B, g.B);
  g.volume = b.volume[0];
  hex8MaxFaceAreaBatch<1>(Y, &g.max_face_area);
}

/// Velocity gradient L_ij = inv_v sum_I v_iI B_jI on every lane (exact for linear velocity
/// fields), inv_v = 1 / V.
template <int W>
EJ_FORCEINLINE void velocityGradientBatch(const Real v[3][8][W], const Real B[3][8][W],
                                          const Real inv_v[W], Real L[3][3][W]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Real s[W];
      EJ_SIMD
      for (int w = 0; w < W; ++w) s[w] = 0.0;
      for (int I = 0; I < 8; ++I) {
        EJ_SIMD
        for (int w = 0; w < W; ++w) s[w] += v[i][I][w] * B[j][I][w];
      }
      EJ_SIMD
      for (int w = 0; w < W; ++w) L[i][j][w] = s[w] * inv_v[w];
    }
}

/// Velocity gradient of one element.
EJ_INLINE void velocityGradient(const Real v[3][8], const Hex8Geometry& g, Real L[3][3]) {
  Real vl[3][8][1], Bl[3][8][1], Ll[3][3][1];
  hex8ToLane(v, vl);
  hex8ToLane(g.B, Bl);
  const Real inv_v[1] = {1.0 / g.volume};
  velocityGradientBatch<1>(vl, Bl, inv_v, Ll);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) L[i][j] = Ll[i][j][0];
}

}  // namespace ejecta::fem
