/// \file
/// Scene -> State at t = 0: entity arrays sized and filled from the mesh and particles, initial
/// energies, temperatures and lighting times, and masses. This file is the one owner of mass:
/// element and lumped nodal masses, and the rule for free rigid targets (their nodes carry no
/// mass; their elements carry the body's, for matsum).
#pragma once

#include <vector>

#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta {

/// Fills `s` from the scene. Returns the mass (kg) of each [[target]] body, in scene order.
/// Throws io::DeckError for an element with non-positive initial volume.
std::vector<Real> initializeState(const scene::Scene& scene, State& s);

}  // namespace ejecta
