/// \file
/// Central-difference step of the nodes: the one gather of every nodal force source (corner
/// forces of the hexahedron system, contact node forces, point loads, gravity), constraints
/// (fixed, prescribed velocity), non-reflecting dashpots and v, x. Owns the constraint values,
/// the point loads and the dashpots.
#pragma once

#include "backends/array.hpp"
#include "core/fem/hex_system.hpp"
#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::fem {

template <class Exec>
class NodeIntegrator {
 public:
  /// Initial velocities (translation + rotation), boundary codes and their values, rigid-fixed
  /// parts held, constraints applied to the initial velocity; point loads summed per node.
  void setup(const scene::Scene& s, State& st);
  /// v^{n+1/2}, x^{n+1} from the corner forces, contact_force and coupling_force (the bonded
  /// particles' reactions; each 3 per node, or empty); returns the work of the external forces
  /// over the step.
  Real integrate(State& st, const CornerForces& corners, View<const Real> contact_force,
                 View<const Real> coupling_force, Real dt_avg, Real dt_new) const;

 private:
  void applyInitialVelocities(const scene::Scene& s, NodeState& nodes);
  void setupDampers(const scene::Scene& s, const NodeState& nodes);

  Real gravity_[3] = {0, 0, 0};
  Array<Real> prescribed_velocity_{"ejecta::nodes::prescribed_velocity"};
  Array<Real> load_{"ejecta::nodes::point_load"};
  Array<Real> damper_{"ejecta::nodes::non_reflecting_dashpot"};  ///< 6 per node, or empty
};

}  // namespace ejecta::fem
