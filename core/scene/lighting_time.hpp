/// \file
/// Lighting time of an explosive point: the earliest arrival, at detonation velocity D, of the
/// detonations that apply to its part (DESIGN.md §5.2, programmed burn).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Infinity when no detonation applies. A plane detonation lights at the distance ahead of its
/// plane along the normal (0 behind it), a point one at the distance from the point.
inline Real lightingTime(const Scene& s, const Real* c, Index part, Real D) {
  Real t_light = std::numeric_limits<Real>::infinity();
  for (const auto& det : s.detonations) {
    if (det.part && *det.part != part) continue;
    Real r[3], dist = 0.0;
    for (int i = 0; i < 3; ++i) r[i] = c[i] - det.point[i];
    if (det.plane)
      dist = std::max(0.0, r[0] * det.normal[0] + r[1] * det.normal[1] + r[2] * det.normal[2]);
    else
      dist = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    t_light = std::min(t_light, det.time + dist / D);
  }
  return t_light;
}

}  // namespace ejecta::scene
