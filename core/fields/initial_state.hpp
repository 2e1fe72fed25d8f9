/// \file
/// Scene -> State at t = 0: entity arrays sized and filled from the mesh and particles, initial
/// energies, temperatures and lighting times, and masses. This file is the one owner of mass:
/// element and lumped nodal masses, and the rule for free rigid targets (their nodes carry no
/// mass; their elements carry the body's, for matsum).
#pragma once

#include <utility>
#include <vector>

#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta {

/// Sums over the whole model, for a rank of a distributed run whose scene is its piece: every
/// rank's (global id, value) pairs added in global-id order, the one-rank order, on every rank
/// (core/parallel/halo.hpp).
class ModelSums {
 public:
  virtual ~ModelSums() = default;
  virtual Real inIdOrder(const std::vector<std::pair<GlobalId, Real>>& mine) const = 0;
};

/// Fills `s` from the scene. Returns the mass (kg) of each [[target]] body, in scene order.
/// sums: a rank's (a target's mass is the model's), or null (the scene is the model). Throws
/// io::DeckError for an element with non-positive initial volume. `distributed`: a state of a
/// run over ranks (a rank's or rank 0's model), whose layout keeps what the halos carry.
std::vector<Real> initializeState(const scene::Scene& scene, State& s,
                                  const ModelSums* sums = nullptr, bool distributed = false);

}  // namespace ejecta
