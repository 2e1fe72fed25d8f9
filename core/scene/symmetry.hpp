/// \file
/// [[symmetry]]: symmetry planes, and the clipping of a full model's meshes and particles to
/// the modelled side.
#pragma once

#include <vector>

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Reads the [[symmetry]] tables and clips the mesh (elements on the far side go, nodes within
/// round-off of a plane are put on it) and the particles (those on the far side go). An element
/// across a plane, a particle on one, or a plane on a periodic axis is a deck error.
void readSymmetry(io::DeckTable& root, Scene& s);

/// The faces (4 node ids each) of `seg` that do not lie on a symmetry plane.
std::vector<Index> facesOffSymmetryPlanes(const std::vector<SymmetryPlane>& planes,
                                          const std::vector<Index>& seg, const Real* x);

}  // namespace ejecta::scene
