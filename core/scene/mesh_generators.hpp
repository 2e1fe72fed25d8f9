/// \file
/// Structured hexahedral mesh generators: box and cylinder (O-grid).
#pragma once

#include <array>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

struct BoxSpec {
  std::array<Real, 3> min{0, 0, 0}, max{1, 1, 1};
  std::array<Index, 3> cells{1, 1, 1};
};

/// O-grid cylinder: a square core of 2*radial/2... see mesh_generators.cpp for the layout.
struct CylinderSpec {
  Real radius = 1, length = 1;
  int axis = 2;                         ///< 0 x, 1 y, 2 z
  std::array<Real, 3> origin{0, 0, 0};  ///< centre of the base face
  Index radial = 4, axial = 4;
  Real inner_radius = 0;  ///< > 0: an annulus (polar grid) instead of the O-grid
};

/// Appends a block to the mesh with the given part; nodes are not merged with other blocks.
void appendBox(Mesh& mesh, const BoxSpec& spec, Index part);
void appendCylinder(Mesh& mesh, const CylinderSpec& spec, Index part);
/// Annulus (inner_radius > 0): `radial` cells across the wall, as many around as keeps the
/// mid-wall cells square, `axial` along the axis.
void appendAnnulus(Mesh& mesh, const CylinderSpec& spec, Index part);

}  // namespace ejecta::scene
