/// \file
/// SPH particle state, structure of arrays (DESIGN.md §4), contiguous by part so that a part's
/// material dispatches once. Allocated only when a scene has particles.
#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

#include "backends/array.hpp"
#include "backends/execution.hpp"
#include "core/fields/field_accessors.hpp"

namespace ejecta {

/// Particle status codes.
enum ParticleStatus : std::uint8_t { kParticleActive = 0, kParticleBonded = 1, kParticleDead = 2 };

struct ParticleGroup {
  Range range;
  Index part = 0;
};

/// Vectors and tensors are entity-major (3 or 6 or 9 components of particle i contiguous).
/// The velocity gradient L (9, row-major L_ab = dv_a/dx_b) is the rate pass's output; the
/// artificial stress R (6) exists only when a part uses it.
class ParticleState {
 public:
  void resize(Index n, int history_stride, bool artificial_stress) {
    n_ = n;
    history_stride_ = history_stride;
    x_ = Array<Real>("ejecta::sph::position", 3 * n);
    v_ = Array<Real>("ejecta::sph::velocity", 3 * n);
    a_ = Array<Real>("ejecta::sph::acceleration", 3 * n);
    mass_ = Array<Real>("ejecta::sph::mass", n);
    density_ = Array<Real>("ejecta::sph::density", n);
    volume_ = Array<Real>("ejecta::sph::volume", n);
    h_ = Array<Real>("ejecta::sph::smoothing_length", n);
    h0_ = Array<Real>("ejecta::sph::initial_smoothing_length", n);
    spacing_ = Array<Real>("ejecta::sph::initial_spacing", n);
    energy_ = Array<Real>("ejecta::sph::specific_internal_energy", n);
    heating_ = Array<Real>("ejecta::sph::viscous_heating_rate", n);
    stress_ = Array<Real>("ejecta::sph::stress", 6 * n);
    plastic_strain_ = Array<Real>("ejecta::sph::plastic_strain", n);
    grad_v_ = Array<Real>("ejecta::sph::velocity_gradient", 9 * n);
    sound_speed_ = Array<Real>("ejecta::sph::sound_speed", n);
    art_stress_ = Array<Real>("ejecta::sph::artificial_stress", artificial_stress ? 6 * n : 0);
    part_ = Array<Index>("ejecta::sph::part", n);
    status_ = Array<std::uint8_t>("ejecta::sph::status", n);
    fixed_ = Array<std::uint8_t>("ejecta::sph::fixed_axes", n);
    parent_ = Array<Index>("ejecta::sph::parent_element", n, Index(-1));
    xi_ = Array<Real>("ejecta::sph::parent_natural_coordinates", 3 * n);
    history_ = Array<Real>("ejecta::sph::history", history_stride * n);
    global_id_ = Array<GlobalId>("ejecta::sph::global_id", n);
    for (Index i = 0; i < n; ++i) global_id_[i] = i;
  }

  Index size() const { return n_; }
  Range all() const { return Range{0, n_}; }
  int historyStride() const { return history_stride_; }
  std::vector<ParticleGroup>& groups() { return groups_; }
  const std::vector<ParticleGroup>& groups() const { return groups_; }

  /// Calls f(name, array, components per particle) for every per-particle array.
  template <class F>
  void forEachArray(F&& f) {
    f("x", x_, 3), f("v", v_, 3), f("a", a_, 3), f("mass", mass_, 1), f("density", density_, 1);
    f("volume", volume_, 1);
    f("h", h_, 1), f("h0", h0_, 1), f("spacing", spacing_, 1), f("energy", energy_, 1);
    f("heating", heating_, 1), f("stress", stress_, 6), f("plastic_strain", plastic_strain_, 1);
    f("grad_v", grad_v_, 9), f("sound_speed", sound_speed_, 1), f("art_stress", art_stress_, 6);
    f("part", part_, 1), f("status", status_, 1), f("fixed", fixed_, 1), f("parent", parent_, 1);
    f("xi", xi_, 3), f("history", history_, history_stride_), f("global_id", global_id_, 1);
  }

  /// Reorders every per-particle array: new particle k is old particle order[k]. Groups must
  /// stay contiguous (the caller keeps the order stable within each part).
  void permute(const std::vector<Index>& order) {
    forEachArray([&](const char*, auto& arr, int stride) {
      if (arr.size() == 0) return;
      std::vector<std::decay_t<decltype(arr[0])>> copy(arr.data(), arr.data() + arr.size());
      for (Index k = 0; k < n_; ++k)
        for (int c = 0; c < stride; ++c) arr[stride * k + c] = copy[stride * order[k] + c];
    });
  }

  /// Restart archive of the state (see core/io/checkpoint.hpp).
  template <class Ar>
  void archive(Ar& ar) {
    forEachArray(
        [&](const char* name, auto& arr, int) { ar(std::string("particles/") + name, arr); });
  }

  EJECTA_FIELD(position, x_, Real)
  EJECTA_FIELD(velocity, v_, Real)
  EJECTA_FIELD(acceleration, a_, Real)
  EJECTA_FIELD(mass, mass_, Real)
  EJECTA_FIELD(density, density_, Real)
  EJECTA_FIELD(volume, volume_, Real)  ///< m / rho, kept by the material pass
  EJECTA_FIELD(smoothingLength, h_, Real)
  EJECTA_FIELD(initialSmoothingLength, h0_, Real)
  EJECTA_FIELD(spacing, spacing_, Real)
  EJECTA_FIELD(energy, energy_, Real)
  EJECTA_FIELD(heating, heating_, Real)
  EJECTA_FIELD(stress, stress_, Real)
  EJECTA_FIELD(plasticStrain, plastic_strain_, Real)
  EJECTA_FIELD(velocityGradient, grad_v_, Real)
  EJECTA_FIELD(soundSpeed, sound_speed_, Real)
  EJECTA_FIELD(artificialStress, art_stress_, Real)
  EJECTA_FIELD(part, part_, Index)
  EJECTA_FIELD(status, status_, std::uint8_t)
  EJECTA_FIELD(fixedAxes, fixed_, std::uint8_t)
  EJECTA_FIELD(parent, parent_, Index)
  EJECTA_FIELD(naturalCoordinates, xi_, Real)
  EJECTA_FIELD(history, history_, Real)
  EJECTA_FIELD(globalId, global_id_, GlobalId)

  std::size_t bytes() const {
    return x_.bytes() + v_.bytes() + a_.bytes() + mass_.bytes() + density_.bytes() + volume_.bytes() + h_.bytes() +
           h0_.bytes() + spacing_.bytes() + energy_.bytes() + heating_.bytes() + stress_.bytes() +
           plastic_strain_.bytes() + grad_v_.bytes() + sound_speed_.bytes() + art_stress_.bytes() +
           part_.bytes() + status_.bytes() + fixed_.bytes() + parent_.bytes() + xi_.bytes() +
           history_.bytes() + global_id_.bytes();
  }

 private:
  Index n_ = 0;
  int history_stride_ = 0;
  std::vector<ParticleGroup> groups_;
  Array<Real> x_, v_, a_, mass_, density_, volume_, h_, h0_, spacing_, energy_, heating_, stress_;
  Array<Real> plastic_strain_, grad_v_, sound_speed_, art_stress_, xi_, history_;
  Array<Index> part_, parent_;
  Array<std::uint8_t> status_, fixed_;
  Array<GlobalId> global_id_;
};

}  // namespace ejecta
