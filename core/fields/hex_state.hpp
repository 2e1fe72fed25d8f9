/// \file
/// Hexahedron state, structure of arrays, contiguous by material group (DESIGN.md §4).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "backends/array.hpp"
#include "backends/execution.hpp"
#include "core/fields/field_accessors.hpp"
#include "core/fields/field_registry.hpp"

namespace ejecta {

/// A contiguous run of elements with one part (and so one material): one dispatch each.
struct HexGroup {
  Range range;
  Index part = 0;
};

/// What a scene's elements carry beyond the always-present fields.
struct HexLayout {
  int history_stride = 0;        ///< history values per element (the widest material's)
  bool hourglass_state = false;  ///< some part has hourglass control (12 forces per element)
  bool track_strain = false;     ///< output asks for the strain tensor
  bool sound_speed = false;      ///< bonded particles read their parent's sound speed
  bool stable_step = false;      ///< a minimum-step conversion or erosion trigger reads it
};

/// Element fields. Tensors are entity-major (6 components of element e at 6e..6e+5).
/// The hourglass forces are allocated only when some part has hourglass control, the strain only
/// when output asks for it, and history only as wide as the widest material needs.
class HexState : public fields::FieldSet<HexState> {
  friend class fields::FieldSet<HexState>;

 public:
  /// Sized for n_owned + n_ghost elements with the given layout; new elements are zero with
  /// global ids continuing.
  void resize(Index n_owned, Index n_ghost, const HexLayout& layout) {
    const Index old = size();
    layout_ = layout;
    n_owned_ = n_owned;
    n_ghost_ = n_ghost;
    fields::resizeFields(*this, size(), false);
    auto id = hostEdit(global_id_);
    for (Index i = old; i < size(); ++i) id[i] = i;
  }

  Index size() const { return n_owned_ + n_ghost_; }
  Index ownedCount() const { return n_owned_; }
  Index ghostCount() const { return n_ghost_; }
  Range owned() const { return Range{0, n_owned_}; }
  int historyStride() const { return layout_.history_stride; }
  const HexLayout& layout() const { return layout_; }
  /// The local index of element `gid` from the ids `ids` (hostRead(globalId()): owned ones
  /// ascending, then ghosts ascending), or -1 when this state does not hold it.
  Index localIndex(const ReadMirror<GlobalId>& ids, GlobalId gid) const {
    const GlobalId *begin = ids.data(), *mid = begin + n_owned_, *end = begin + size();
    const GlobalId* at = std::lower_bound(begin, mid, gid);
    if (at == mid || *at != gid) at = std::lower_bound(mid, end, gid);
    return at != end && *at == gid ? static_cast<Index>(at - begin) : -1;
  }

  std::vector<HexGroup>& groups() { return groups_; }
  const std::vector<HexGroup>& groups() const { return groups_; }
  /// Groups from the part array (owned elements sorted by part, then ghosts sorted by part: no
  /// group spans both, so a sum over owned groups counts each element once across ranks).
  void rebuildGroups() { groups_ = fields::groupsByPart<HexGroup>(part_, size(), n_owned_); }
  /// Whether group g holds owned elements (a rank's ghost groups come after its owned ones).
  bool ownedGroup(std::size_t g) const { return groups_[g].range.begin < n_owned_; }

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
  EJECTA_FIELD(soundSpeed, sound_speed_, Real)
  EJECTA_FIELD(stableStep, stable_step_, Real)
  EJECTA_FIELD(history, history_, Real)
  EJECTA_FIELD(globalId, global_id_, GlobalId)

  /// Restart archive of the state (see core/io/checkpoint.hpp).
  template <class Ar>
  void archive(Ar& ar) {
    fields::archiveFields(*this, ar, "hexes/");
  }

 private:
  template <class Self, class F>
  static void fieldList(Self& s, F& f) {
    const HexLayout& l = s.layout_;
    f("connectivity", s.connectivity_, 8), f("part", s.part_, 1), f("status", s.status_, 1);
    f("stress", s.stress_, 6), f("strain", s.strain_, l.track_strain ? 6 : 0);
    f("plastic_strain", s.plastic_strain_, 1), f("energy", s.energy_, 1);
    f("density", s.density_, 1), f("volume", s.volume_, 1), f("initial_volume", s.volume0_, 1);
    f("mass", s.mass_, 1), f("hourglass", s.hourglass_, l.hourglass_state ? 12 : 0);
    f("bulk_viscosity", s.bulk_viscosity_, 1),
        f("sound_speed", s.sound_speed_, l.sound_speed ? 1 : 0);
    f("stable_step", s.stable_step_, l.stable_step ? 1 : 0);
    f("history", s.history_, l.history_stride);
    f("global_id", s.global_id_, 1);
  }

  Index n_owned_ = 0, n_ghost_ = 0;
  HexLayout layout_;
  std::vector<HexGroup> groups_;
  Array<Index> connectivity_{"ejecta::hex::connectivity"}, part_{"ejecta::hex::part"};
  Array<std::uint8_t> status_{"ejecta::hex::status"};
  Array<Real> stress_{"ejecta::hex::stress"}, strain_{"ejecta::hex::strain"};
  Array<Real> plastic_strain_{"ejecta::hex::plastic_strain"};
  Array<Real> energy_{"ejecta::hex::specific_internal_energy"}, density_{"ejecta::hex::density"};
  Array<Real> volume_{"ejecta::hex::volume"}, volume0_{"ejecta::hex::initial_volume"};
  Array<Real> mass_{"ejecta::hex::mass"}, hourglass_{"ejecta::hex::hourglass_force"};
  Array<Real> bulk_viscosity_{"ejecta::hex::bulk_viscosity"}, history_{"ejecta::hex::history"};
  Array<Real> sound_speed_{"ejecta::hex::sound_speed"}, stable_step_{"ejecta::hex::stable_step"};
  Array<GlobalId> global_id_{"ejecta::hex::global_id"};
};

}  // namespace ejecta
