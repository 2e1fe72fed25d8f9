/// \file
/// Hexahedron state, structure of arrays, contiguous by material group (DESIGN.md §4).
#pragma once

#include <cstdint>
#include <vector>

#include "backends/array.hpp"
#include "backends/execution.hpp"
#include "core/fields/field_accessors.hpp"

namespace ejecta {

/// A contiguous run of elements with one part (and so one material): one dispatch each.
struct HexGroup {
  Range range;
  Index part = 0;
};

/// Element fields. Tensors are entity-major (6 components of element e at 6e..6e+5).
/// The hourglass forces are allocated only when some part has hourglass control, the strain only
/// when output asks for it, and history only as wide as the widest material needs.
class HexState {
 public:
  void resize(Index n_owned, Index n_ghost, int history_stride, bool hourglass_state,
              bool track_strain) {
    n_owned_ = n_owned;
    n_ghost_ = n_ghost;
    history_stride_ = history_stride;
    const Index n = n_owned + n_ghost;
    connectivity_ = Array<Index>("ejecta::hex::connectivity", 8 * n);
    part_ = Array<Index>("ejecta::hex::part", n);
    status_ = Array<std::uint8_t>("ejecta::hex::status", n);
    stress_ = Array<Real>("ejecta::hex::stress", 6 * n);
    strain_ = Array<Real>("ejecta::hex::strain", track_strain ? 6 * n : 0);
    plastic_strain_ = Array<Real>("ejecta::hex::plastic_strain", n);
    energy_ = Array<Real>("ejecta::hex::specific_internal_energy", n);
    density_ = Array<Real>("ejecta::hex::density", n);
    volume_ = Array<Real>("ejecta::hex::volume", n);
    volume0_ = Array<Real>("ejecta::hex::initial_volume", n);
    mass_ = Array<Real>("ejecta::hex::mass", n);
    hourglass_ = Array<Real>("ejecta::hex::hourglass_force", hourglass_state ? 12 * n : 0);
    bulk_viscosity_ = Array<Real>("ejecta::hex::bulk_viscosity", n);
    history_ = Array<Real>("ejecta::hex::history", history_stride * n);
    global_id_ = Array<GlobalId>("ejecta::hex::global_id", n);
    for (Index i = 0; i < n; ++i) global_id_[i] = i;
  }

  Index size() const { return n_owned_ + n_ghost_; }
  Index ownedCount() const { return n_owned_; }
  Range owned() const { return Range{0, n_owned_}; }
  int historyStride() const { return history_stride_; }

  /// Restart archive of the state (see core/io/checkpoint.hpp).
  template <class Ar>
  void archive(Ar& ar) {
    ar("hexes/status", status_), ar("hexes/stress", stress_), ar("hexes/strain", strain_);
    ar("hexes/plastic_strain", plastic_strain_), ar("hexes/energy", energy_);
    ar("hexes/density", density_), ar("hexes/volume", volume_), ar("hexes/mass", mass_);
    ar("hexes/hourglass", hourglass_), ar("hexes/bulk_viscosity", bulk_viscosity_);
    ar("hexes/history", history_);
  }

  std::vector<HexGroup>& groups() { return groups_; }
  const std::vector<HexGroup>& groups() const { return groups_; }

  EJECTA_FIELD(connectivity, connectivity_, Index)
  EJECTA_FIELD(part, part_, Index)
  EJECTA_FIELD(status, status_, std::uint8_t)
  EJECTA_FIELD(stress, stress_, Real)
  EJECTA_FIELD(strain, strain_, Real)
  EJECTA_FIELD(plasticStrain, plastic_strain_, Real)
  EJECTA_FIELD(energy, energy_, Real)
  EJECTA_FIELD(density, density_, Real)
  EJECTA_FIELD(volume, volume_, Real)
  EJECTA_FIELD(initialVolume, volume0_, Real)
  EJECTA_FIELD(mass, mass_, Real)
  EJECTA_FIELD(hourglass, hourglass_, Real)
  EJECTA_FIELD(bulkViscosity, bulk_viscosity_, Real)
  EJECTA_FIELD(history, history_, Real)
  EJECTA_FIELD(globalId, global_id_, GlobalId)

  std::size_t bytes() const {
    return connectivity_.bytes() + part_.bytes() + status_.bytes() + stress_.bytes() +
           strain_.bytes() + plastic_strain_.bytes() + energy_.bytes() + density_.bytes() +
           volume_.bytes() + volume0_.bytes() + mass_.bytes() + hourglass_.bytes() +
           bulk_viscosity_.bytes() + history_.bytes() + global_id_.bytes();
  }

 private:
  Index n_owned_ = 0, n_ghost_ = 0;
  int history_stride_ = 0;
  std::vector<HexGroup> groups_;
  Array<Index> connectivity_, part_;
  Array<std::uint8_t> status_;
  Array<Real> stress_, strain_, plastic_strain_, energy_, density_, volume_, volume0_, mass_;
  Array<Real> hourglass_, bulk_viscosity_, history_;
  Array<GlobalId> global_id_;
};

}  // namespace ejecta
