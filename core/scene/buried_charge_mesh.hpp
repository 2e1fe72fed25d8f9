/// \file
/// Meshes of the buried-charge problem, all conforming hexahedra: the hemispherical "butterfly"
/// soil mesh with a cubic core of uniform cubes around the charge, the charge as a conforming
/// cylinder inside the core, and a V-plate target. Soil zones for conversion by distance from
/// the charge. Coordinates: soil surface at z = 0, soil below, charge axis the z axis.
#pragma once

#include <array>
#include <optional>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

struct ButterflySpec {
  Index soil_part = 0;
  std::optional<Index> charge_part;  ///< none: soil only
  Real core_size = 0.01;             ///< edge of the core's cubes (m)
  Real core_half_width = 0.2;        ///< core spans [-w, w]^2 in x, y
  Real core_depth = 0.2;             ///< and [-d, 0] in z
  bool cylinder = false;             ///< a cylindrical bed (box-like test beds) instead
  Real radius = 1.0;                 ///< hemisphere (or bed) radius R
  Real depth = 0.0;                  ///< cylindrical bed: depth of its floor
  Real max_size = 0.1;               ///< radial element size reached at R
  Real charge_diameter = 0.1, charge_height = 0.05;
  Real depth_of_burial = 0.05;  ///< from the soil surface to the top of the charge
};

/// Appends the soil hemisphere (and charge) to the mesh; nodes shared within the block.
/// Returns the number of soil elements. Throws std::invalid_argument with a message naming the
/// offending key when the geometry does not fit (core inside R, charge inside the core, burial
/// and height multiples of the core size).
Index appendButterfly(Mesh& mesh, const ButterflySpec& spec);

struct VPlateSpec {
  Real span = 0.5;    ///< width across the V (m), measured horizontally
  Real length = 0.5;  ///< along the ridge (y)
  Real thickness = 0.01;
  Real angle_deg = 120;  ///< included angle between the two arms (180 = flat)
  Real standoff = 0.3;   ///< height of the apex (lowest point) above the soil surface
  Index cells_across = 20, cells_along = 20, cells_through = 2;
};

/// V-shaped plate, apex down along the y axis at x = 0, z = standoff (mid-surface through the
/// apex line at the lower face). Conforming across the ridge.
void appendVPlate(Mesh& mesh, const VPlateSpec& spec, Index part);

}  // namespace ejecta::scene
