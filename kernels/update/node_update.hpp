/// \file
/// Nodal step of the central-difference scheme: the element forces (summed into the node by the
/// element pass, or gathered from stored corners through the node->corner CSR; deterministic,
/// no atomics), contact forces and gravity, constraints, then v and x.
#pragma once

#include <cstdint>

#include "backends/macros.hpp"
#include "backends/view.hpp"

namespace ejecta::update {

/// Boundary code bits per node: fixed per axis, prescribed velocity per axis.
enum BoundaryBits : std::uint8_t {
  kFixX = 1,
  kFixY = 2,
  kFixZ = 4,
  kPrescribeX = 8,
  kPrescribeY = 16,
  kPrescribeZ = 32
};

struct NodeUpdateViews {
  View<const Real> node_force;      ///< 3 per node: the element pass's direct sums, or empty
  View<const Index> corner_offset;  ///< CSR offsets, nnodes + 1; empty without hexahedra
  View<const Index> corner;         ///< stored corners 8 slot + I, by element per node
  View<const Real> corner_force;    ///< 24 per stored element (fem::CornerSink)
  View<const Real> mass;
  View<const std::uint8_t> boundary;
  View<const Real> prescribed_velocity;  ///< 3 per node where a prescribed bit is set
  View<const Real> contact_force;        ///< 3 per node; empty without node contact
  View<const Real> coupling_force;       ///< 3 per node: bonded particles' SPH forces, or empty
  View<const Real> load;                 ///< 3 per node: applied point loads; empty without
  /// 6 per node (xx, yy, zz, xy, yz, zx): the dashpot C of a non-reflecting boundary, force
  /// -C v (Lysmer and Kuhlemeyer 1969; see NodeUpdate::damp), booked as external work; empty
  /// without
  View<const Real> damper;
  View<Real> x, v;
  View<Real> a;  ///< 3 per node where a history reads it, or empty
};

struct NodeStepParams {
  Real dt_avg;  ///< (dt^{n-1/2} + dt^{n+1/2}) / 2: velocity step
  Real dt_new;  ///< dt^{n+1/2}: position step
  Real gravity[3];
};

/// v^{n+1/2} = v^{n-1/2} + dt_avg f/m; x^{n+1} = x^n + dt_new v^{n+1/2}. Accumulates the work of
/// the external forces (gravity, point loads and constraint reactions), F_ext . v_avg dt_avg
/// with F_ext dt_avg = m dv - f_int dt_avg, which is consistent with the kinetic energy change
/// (f_int: element and contact forces).
struct NodeUpdate {
  NodeUpdateViews s;
  NodeStepParams p;

  EJ_HD void operator()(Index n, Real& external_work) const {
    const Real m = s.mass[n];
    if (!(m > 0.0)) return;
    const std::uint8_t code = s.boundary[n];
    Real fn[3];
    elementForce(n, fn);
    if (!s.contact_force.empty())
      for (int i = 0; i < 3; ++i) fn[i] += s.contact_force[3 * n + i];
    if (!s.coupling_force.empty())
      for (int i = 0; i < 3; ++i) fn[i] += s.coupling_force[3 * n + i];
    Real v_new[3];
    for (int i = 0; i < 3; ++i) {
      const Real f_load = s.load.empty() ? 0.0 : s.load[3 * n + i];
      v_new[i] = s.v[3 * n + i] + p.dt_avg * ((fn[i] + f_load) / m + p.gravity[i]);
    }
    if (!s.damper.empty()) damp(n, m, code, v_new);
    for (int i = 0; i < 3; ++i) {
      const Real f = fn[i];
      const Real v_old = s.v[3 * n + i];
      Real vi = v_new[i];
      if (code & (kFixX << i)) vi = 0.0;
      if (code & (kPrescribeX << i)) vi = s.prescribed_velocity[3 * n + i];
      const Real dv = vi - v_old;
      external_work += (m * dv - f * p.dt_avg) * 0.5 * (v_old + vi);
      if (!s.a.empty()) s.a[3 * n + i] = p.dt_avg > 0.0 ? dv / p.dt_avg : 0.0;
      s.v[3 * n + i] = vi;
      s.x[3 * n + i] += p.dt_new * vi;
    }
  }

  /// The elements' force on node n. A node the element pass loaded directly starts from its
  /// sum and has no stored corners; a gathered one starts from 0 and adds its stored corners in
  /// the CSR's order (fem::CornerSink). Reads node_force and the CSR views only.
  EJ_HD void elementForce(Index n, Real fn[3]) const {
    for (int i = 0; i < 3; ++i) fn[i] = s.node_force.empty() ? 0.0 : s.node_force[3 * n + i];
    if (!s.corner_offset.empty())  // (empty: no hexahedron system runs)
      for (Index k = s.corner_offset[n]; k < s.corner_offset[n + 1]; ++k) {
        const Real* fc = &s.corner_force[3 * s.corner[k]];
        fn[0] += fc[0];
        fn[1] += fc[1];
        fn[2] += fc[2];
      }
  }

  /// The dashpot force -C (v_old + v_new) / 2 (trapezoidal: stable for any C dt / m, where the
  /// explicit -C v_old diverges once C dt / m passes 2) on the axes the node is free along:
  /// (m I + dt C / 2) v_new = (m I - dt C / 2) v_old + dt f, with v_undamped the right-hand side
  /// over m less the damping (solved by Cramer's rule). Its work is external (the energy leaving
  /// through the boundary).
  EJ_HD void damp(Index n, Real m, std::uint8_t code, Real v[3]) const {
    const Real* c = &s.damper[6 * n];
    Real C[3][3] = {{c[0], c[3], c[5]}, {c[3], c[1], c[4]}, {c[5], c[4], c[2]}};
    for (int i = 0; i < 3; ++i)
      if (code & ((kFixX | kPrescribeX) << i))
        for (int j = 0; j < 3; ++j) C[i][j] = C[j][i] = 0.0;
    const Real* u = &s.v[3 * n];
    const Real h = 0.5 * p.dt_avg / m;
    Real A[3][3], b[3];
    for (int i = 0; i < 3; ++i) {
      b[i] = v[i] - h * (C[i][0] * u[0] + C[i][1] * u[1] + C[i][2] * u[2]);
      for (int j = 0; j < 3; ++j) A[i][j] = (i == j ? 1.0 : 0.0) + h * C[i][j];
    }
    const Real det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    for (int k = 0; k < 3; ++k) {
      Real M[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M[i][j] = j == k ? b[i] : A[i][j];
      v[k] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
              M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
              M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) /
             det;
    }
  }
};

}  // namespace ejecta::update
