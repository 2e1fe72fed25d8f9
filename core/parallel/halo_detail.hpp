/// \file
/// Small pieces the halo files share (core/parallel/ only): wall time since a point, index
/// ranges, and which particle fields travel in each exchange.
#pragma once

#include <chrono>
#include <numeric>
#include <string_view>
#include <vector>

#include "core/fields/particle_state.hpp"
#include "core/sph/particle_links.hpp"

namespace ejecta::parallel::detail {

/// Seconds of wall time since t0.
inline double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// begin, begin + 1, ..., end - 1.
inline std::vector<Index> range(Index begin, Index end) {
  std::vector<Index> v(static_cast<std::size_t>(end - begin));
  std::iota(v.begin(), v.end(), begin);
  return v;
}

/// Whether field `name` travels in a refresh of `which` (null: every field, a new ghost's or
/// a migrant's).
inline bool travels(std::string_view name, const sph::ParticleLinks::Fields* which) {
  using F = sph::ParticleLinks::Fields;
  if (!which) return true;
  if (*which == F::Motion) return name == "x" || name == "v" || name == "energy";
  if (*which == F::Status) return name == "status";
  if (*which == F::Ride)
    return name == "x" || name == "v" || name == "density" || name == "volume" ||
           name == "energy" || name == "stress" || name == "plastic_strain" ||
           name == "sound_speed" || name == "h";
  return name == "grad_v" || name == "correction" || name == "summed_density";
}

/// Values per particle of the fields that travel in `which` (null: every field).
inline int strideOf(const ParticleState& P, const sph::ParticleLinks::Fields* which) {
  int n = 0;
  P.forEachField([&](const char* name, const auto&, int stride) {
    if (travels(name, which)) n += stride;
  });
  return n;
}

}  // namespace ejecta::parallel::detail
