/// \file
/// Nodal step of the central-difference scheme: gather corner forces through the node->corner
/// CSR (deterministic, no atomics), add contact forces and gravity, apply constraints, update v
/// and x.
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
  View<const Index> corner_offset;  ///< CSR offsets, nnodes + 1
  View<const Index> corner;         ///< corner ids e*8 + I, sorted by element per node
  View<const Real> corner_force;    ///< 24 per element
  View<const Real> mass;
  View<const std::uint8_t> boundary;
  View<const Real> prescribed_velocity;  ///< 3 per node where a prescribed bit is set
  View<const Real> contact_force;        ///< 3 per node; empty without node contact
  View<const Real> coupling_force;       ///< 3 per node: bonded particles' SPH forces, or empty
  View<const Real> load;                 ///< 3 per node: applied point loads; empty without
  View<Real> x, v, a;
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
    Real fn[3] = {0.0, 0.0, 0.0};
    for (Index k = s.corner_offset[n]; k < s.corner_offset[n + 1]; ++k) {
      const Real* fc = &s.corner_force[3 * s.corner[k]];
      fn[0] += fc[0];
      fn[1] += fc[1];
      fn[2] += fc[2];
    }
    if (!s.contact_force.empty())
      for (int i = 0; i < 3; ++i) fn[i] += s.contact_force[3 * n + i];
    if (!s.coupling_force.empty())
      for (int i = 0; i < 3; ++i) fn[i] += s.coupling_force[3 * n + i];
    for (int i = 0; i < 3; ++i) {
      const Real f = fn[i];
      const Real f_load = s.load.empty() ? 0.0 : s.load[3 * n + i];
      const Real v_old = s.v[3 * n + i];
      Real v_new = v_old + p.dt_avg * ((f + f_load) / m + p.gravity[i]);
      if (code & (kFixX << i)) v_new = 0.0;
      if (code & (kPrescribeX << i)) v_new = s.prescribed_velocity[3 * n + i];
      const Real dv = v_new - v_old;
      external_work += (m * dv - f * p.dt_avg) * 0.5 * (v_old + v_new);
      s.a[3 * n + i] = p.dt_avg > 0.0 ? dv / p.dt_avg : 0.0;
      s.v[3 * n + i] = v_new;
      s.x[3 * n + i] += p.dt_new * v_new;
    }
  }
};

}  // namespace ejecta::update
