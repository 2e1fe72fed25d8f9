/// \file
/// Reads the [[gauge]] tables into a Scene (after the meshes and parts), locating a gauge's
/// point in the undeformed mesh.
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

void readGauges(io::DeckTable& root, Scene& s);

/// Natural coordinates xi of point p in the trilinear hexahedron with nodes X (Newton from the
/// centre); false when the solve does not converge (p far outside, or a degenerate element).
bool hex8NaturalCoordinates(const Real X[8][3], const Real p[3], Real xi[3]);

/// The first element of the mesh (in its order; only part `only` unless it is -1) whose
/// undeformed volume holds p, faces and edges included, with p's natural coordinates in it;
/// -1 when none does.
Index locatePoint(const Mesh& m, const Real p[3], Index only, Real xi[3]);

}  // namespace ejecta::scene
