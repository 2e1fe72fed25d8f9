/// \file
/// What one rank's solver asks of the other ranks of a distributed run (core/parallel/): the
/// ghost nodes' motion from their owners after the nodes moved, and the step over every rank.
/// A one-rank run has none, and the solver skips both.
#pragma once

#include "core/contact/contact_links.hpp"
#include "core/driver/step_control.hpp"
#include "core/fields/initial_state.hpp"
#include "core/fields/state.hpp"
#include "core/sph/particle_links.hpp"

namespace ejecta::driver {

class RankLinks {
 public:
  virtual ~RankLinks() = default;
  /// Ghost nodes' positions and velocities from the ranks that own them.
  virtual void updateGhostNodes(NodeState& nodes) = 0;
  /// The same in two halves, so that work that reads no ghost node runs while the messages
  /// travel: begin sends the owned nodes' new motion; finish (a no-op when nothing is pending)
  /// stores what came in. Nothing may read a ghost node's position or velocity in between.
  virtual void beginGhostNodes(NodeState& nodes) = 0;
  virtual void finishGhostNodes(NodeState& nodes) = 0;
  /// Ghost nodes' lumped masses from their owners (set-up).
  virtual void updateGhostMasses(NodeState& nodes) = 0;
  /// The smallest of every rank's step limit (ties: the lowest global id), in place. A rank
  /// that does not hold the limiting entity gets kind Remote.
  virtual void reduceStep(StepLimit& limit, const State& st) = 0;
  /// The SPH particles' links (none: the run has no particles).
  virtual sph::ParticleLinks* particleLinks() { return nullptr; }
  /// Contact's links (none on one rank).
  virtual contact::ContactLinks* contactLinks() { return nullptr; }
  /// The set-up's sums over the model (a free target's mass).
  virtual const ModelSums* modelSums() const = 0;
};

}  // namespace ejecta::driver
