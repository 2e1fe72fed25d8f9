/// \file
/// Scalar and index types shared by every layer (DESIGN.md §4).
#pragma once

#include <cstdint>

namespace ejecta {

using Real = double;            ///< all physics in double precision, SI units
using Index = std::int32_t;     ///< local entity index (per rank)
using GlobalId = std::int64_t;  ///< global id, stable across ranks and restarts

}  // namespace ejecta
