/// \file
/// Contact surfaces from the mesh: the outer quad faces of a part, and their mean size.
#pragma once

#include <vector>

#include "core/scene/scene.hpp"

namespace ejecta::contact {

/// Outer faces of a part's hexahedra (faces no other element of the part shares), 4 node ids
/// each, ordered so that the bilinear normal points out of the element.
std::vector<Index> outerFaces(const scene::Mesh& mesh, Index part);

/// Mean face size: the diagonal / sqrt 2 averaged over the faces (4 node ids each).
Real meanFaceSize(const scene::Mesh& mesh, const std::vector<Index>& seg);

}  // namespace ejecta::contact
