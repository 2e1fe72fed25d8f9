/// \file
/// FEM -> SPH conversion (DESIGN.md 5.4; issue 15, first part): per part, an alive element
/// whose trigger fires (a failure time, a largest principal strain) turns into nq^3 free
/// particles at its sub-cell centres. The particles take the element's mass (split evenly), its
/// density, specific internal energy, stress, plastic strain and material history, and the
/// velocity interpolated from its nodes; the element retires (status converted, mass zero) and
/// its nodes lose their m/8 shares. Linear momentum is conserved to round-off (the sub-cell
/// centres average every shape function to 1/8); the kinetic energy the interpolation removes
/// is booked as conversion energy, per part and in the energy balance. Elements of adaptable and
/// transition zones (scene::ElementRole) carry bonded particles from t = 0 (kernels/sph/
/// bonded.hpp); an adaptable element converts by releasing them, a transition element never
/// converts. The new particles' h: CSLH x the undeformed spacing, or of the parent's current
/// volume, or (h = "auto") an ellipsoid stretched as the parent is (autoSmoothing).
#pragma once

#include <vector>

#include "core/fields/state.hpp"
#include "core/scene/element_roles.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::fem {

class Conversion {
 public:
  void setup(const scene::Scene& s, const State& st);
  /// At t = 0: the bonded particles of adaptable and transition elements (nq^3 each, at the
  /// sub-cell centres, status bonded, parent the element's global id), particles sorted by
  /// part again. A rank of a distributed run makes those of its owned elements (their ids:
  /// sph::ParticleLinks::shareBonded).
  void addBonded(State& st) const;
  /// After a restart: the per-node count of unconverted elements from the element status.
  void restore(const State& st) { countElements(st); }
  /// Some part converts.
  bool active() const { return active_; }

  /// Alive elements of converting parts whose trigger fires at the state's time, in index order.
  std::vector<Index> due(const State& st) const;
  /// Alive elements that can convert (uncoupled and adaptable roles), in index order: the
  /// all-SPH method converts them at t = 0.
  std::vector<Index> convertible(const State& st) const;
  /// Alive elements of eroding parts past a limit ([[part]] erosion), in index order.
  std::vector<Index> dueForErosion(const State& st) const;
  /// Some part erodes by a limit.
  bool erodes() const { return erodes_; }
  /// New particles the elements become (those without bonded particles), in all and each.
  Index particleCount(const State& st, const std::vector<Index>& elems) const;
  std::vector<Index> particlesPerElement(const State& st, const std::vector<Index>& elems) const;
  /// Fills the new particles of elems (those without bonded particles), in element order, over
  /// `born` of P (sub-cells x fastest); their `parent` is the element's global id. Adds the
  /// particles' kinetic energy per part for retire().
  void fill(const State& st, const std::vector<Index>& elems, ParticleState& P, Range born);
  /// Frees the (owned) bonded particles of elems, placed on the parent at this state: status
  /// born (then active), the parent's material history; `parent` keeps the element's id. Adds their
  /// kinetic energy per part for retire(). Returns how many.
  Index release(State& st, const std::vector<Index>& elems);
  /// Retires the elements (after fill): status converted, mass zero, their nodes' shares
  /// removed (a node left with no unconverted element has mass exactly zero and stops);
  /// books the kinetic energy of the shares less that of the particles (of owned elements: a
  /// rank's ghost elements retire for their nodes' sake). The caller zeroes the elements'
  /// corner forces.
  void retire(State& st, const std::vector<Index>& elems);

  /// Conversion energy per part (J): kinetic energy removed by conversion so far.
  const std::vector<Real>& energyByPart() const { return energy_; }
  /// Kinetic energy the new particles carried at birth, and internal energy the elements
  /// handed to them, per part (J, so far).
  const std::vector<Real>& handedKineticByPart() const { return handed_kinetic_; }
  const std::vector<Real>& handedInternalByPart() const { return handed_internal_; }
  std::int64_t convertedElements() const { return converted_; }

  template <class Ar>
  void archive(Ar& ar) {
    ar.vector("conversion/energy", energy_);
    ar.vector("conversion/handed_kinetic", handed_kinetic_);
    ar.vector("conversion/handed_internal", handed_internal_);
    ar.scalar("conversion/elements", converted_);
  }

 private:
  void countElements(const State& st);

  const scene::Scene* scene_ = nullptr;
  bool active_ = false, erodes_ = false;
  std::vector<scene::ElementRole> role_;                ///< per element
  std::vector<Index> node_elements_;                    ///< per node: elements not converted
  std::vector<Real> energy_;                            ///< per part
  std::vector<Real> handed_kinetic_, handed_internal_;  ///< per part
  std::vector<Real> particle_ke_;                       ///< per part, of the last fill
  std::int64_t converted_ = 0;
};

}  // namespace ejecta::fem
