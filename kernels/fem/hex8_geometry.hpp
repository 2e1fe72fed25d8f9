/// \file
/// Geometry of the 8-node hexahedron: the exact mean-gradient (Flanagan-Belytschko) operator
/// B_iI = dV/dx_iI, the volume, and the face areas used by the characteristic length.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta::fem {

/// Node order (LS-DYNA): natural coordinates of node I are
/// xi = (-,+,+,-,-,+,+,-), eta = (-,-,+,+,-,-,+,+), zeta = (-,-,-,-,+,+,+,+).
/// Face f, local node a (counter-clockwise seen from outside): bottom, top, front (eta = -1),
/// back, left (xi = -1), right.
EJ_INLINE int hex8FaceNode(int f, int a) {
  constexpr int node[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                              {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  return node[f][a];
}

/// Natural coordinate of node I along axis a (xi, eta, zeta), each -1 or +1.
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

/// Adds one face's contribution to B (see computeHex8Geometry) and tracks the largest face.
/// Node indices are literals at every call site, so after inlining all indexing is static.
EJ_FORCEINLINE void addHex8Face(const Hex8Coords& X, Hex8Geometry& g, int n0, int n1, int n2,
                                int n3, Real& max_area2) {
  Real A[3], C[3], H[3];
  for (int i = 0; i < 3; ++i) {
    const Real x0 = X.x[i][n0], x1 = X.x[i][n1], x2 = X.x[i][n2], x3 = X.x[i][n3];
    A[i] = 0.25 * (-x0 + x1 + x2 - x3);
    C[i] = 0.25 * (-x0 - x1 + x2 + x3);
    H[i] = 0.25 * (x0 - x1 + x2 - x3);
  }
  Real P[3], Q[3], R[3];
  cross(A, C, P);
  cross(A, H, Q);
  cross(H, C, R);
  const Real third = 1.0 / 3.0;
  for (int i = 0; i < 3; ++i) {
    const Real p = P[i], q = third * Q[i], r = third * R[i];
    g.B[i][n0] += p - q - r;
    g.B[i][n1] += p + q - r;
    g.B[i][n2] += p + q + r;
    g.B[i][n3] += p - q + r;
  }
  const Real a2 = 16.0 * (P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
  max_area2 = a2 > max_area2 ? a2 : max_area2;
}

/// Computes B exactly. dV/dx_I is the flux of node I's shape function through the boundary,
/// a sum over the three faces that contain I. For a bilinear face with nodes a = 0..3 at
/// (s_a, t_a) = (-,-), (+,-), (+,+), (-,+): x_s = A + H t, x_t = C + H s with
/// A = (-x0+x1+x2-x3)/4, C = (-x0-x1+x2+x3)/4, H = (x0-x1+x2-x3)/4, so
/// n dA = (AxC + s AxH + t HxC) ds dt and
/// integral N_a n dA = AxC + (s_a/3) AxH + (t_a/3) HxC. The face area vector is 4 AxC.
/// The volume follows from Euler's theorem for the cubic V(x): V = (1/3) sum_iI x_iI B_iI.
/// Faces as in hex8FaceNode.
EJ_FORCEINLINE void computeHex8Geometry(const Hex8Coords& X, Hex8Geometry& g) {
  for (int i = 0; i < 3; ++i)
    for (int I = 0; I < 8; ++I) g.B[i][I] = 0.0;
  Real max_area2 = 0.0;
  addHex8Face(X, g, 0, 3, 2, 1, max_area2);
  addHex8Face(X, g, 4, 5, 6, 7, max_area2);
  addHex8Face(X, g, 0, 1, 5, 4, max_area2);
  addHex8Face(X, g, 2, 3, 7, 6, max_area2);
  addHex8Face(X, g, 0, 4, 7, 3, max_area2);
  addHex8Face(X, g, 1, 2, 6, 5, max_area2);
  Real v = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int I = 0; I < 8; ++I) v += X.x[i][I] * g.B[i][I];
  g.volume = v / 3.0;
  g.max_face_area = std::sqrt(max_area2);
}

/// Velocity gradient L_ij = (1/V) sum_I v_iI B_jI (exact for linear velocity fields).
EJ_INLINE void velocityGradient(const Real v[3][8], const Hex8Geometry& g, Real L[3][3]) {
  const Real inv_v = 1.0 / g.volume;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Real s = 0.0;
      for (int I = 0; I < 8; ++I) s += v[i][I] * g.B[j][I];
      L[i][j] = s * inv_v;
    }
}

}  // namespace ejecta::fem
