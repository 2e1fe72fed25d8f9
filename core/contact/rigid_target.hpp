/// \file
/// Rigid targets under contact: fixed, free, guided along an axis, on a spring to ground. The
/// body carries the mass (its nodes none) and moves its nodes with it.
#pragma once

#include <vector>

#include "core/fields/node_state.hpp"

namespace ejecta::contact {

/// A rigid body under contact: translation only (rotation is not modelled).
struct RigidTarget {
  Index part = 0;
  bool free = false;
  int axis = -1;
  Real mass = 0, spring_k = 0, spring_c = 0;
  bool held[3] = {false, false, false};  ///< normal to a symmetry plane: no motion
  Real V[3] = {0, 0, 0}, D[3] = {0, 0, 0}, F[3] = {0, 0, 0};
  std::vector<Index> nodes;
};

/// Central-difference step of the free bodies under contact force F, gravity and their spring
/// (before the nodes move): v over dt_avg, displacement and nodes over dt. Returns the work of
/// gravity and the springs.
Real advanceTargets(std::vector<RigidTarget>& targets, NodeState& nodes, Real dt_avg, Real dt,
                    const Real gravity[3]);

/// Kinetic energy of the free bodies (their nodes carry no mass).
Real targetKinetic(const std::vector<RigidTarget>& targets);

}  // namespace ejecta::contact
