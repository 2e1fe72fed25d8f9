/// \file
/// Mesh quality per part: element count, shortest and longest edge, smallest scaled Jacobian
/// (det[e1 e2 e3] / (|e1||e2||e3|) over the eight corners: 1 for a cube, <= 0 inverted).
#pragma once

#include <vector>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

struct PartQuality {
  Index elements = 0;
  Real min_edge = 0, max_edge = 0;
  Real min_scaled_jacobian = 0;
};

/// Scaled Jacobian at corner `c` (0..7) of element e.
Real scaledJacobian(const Mesh& mesh, Index e, int c);
std::vector<PartQuality> meshQuality(const Mesh& mesh, std::size_t parts);

}  // namespace ejecta::scene
