/// \file
/// The initial smoothing length rule (DESIGN.md §5.3): h0 = CSLH x the part's largest initial
/// particle spacing (LS-DYNA takes the largest nearest-neighbour distance). Shared by the
/// scene's particles and, later, particles born by conversion.
#pragma once

#include <algorithm>
#include <vector>

#include "backends/types.hpp"

namespace ejecta::sph {

inline Real initialSmoothingLength(Real cslh, Real part_spacing_max) {
  return cslh * part_spacing_max;
}

/// Largest initial spacing per part (0 for parts without particles).
inline std::vector<Real> partSpacingMax(const std::vector<Real>& spacing,
                                        const std::vector<Index>& part, std::size_t parts) {
  std::vector<Real> s(parts, 0.0);
  for (std::size_t i = 0; i < part.size(); ++i)
    s[static_cast<std::size_t>(part[i])] =
        std::max(s[static_cast<std::size_t>(part[i])], spacing[i]);
  return s;
}

}  // namespace ejecta::sph
