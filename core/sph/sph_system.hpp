/// \file
/// The SPH system: neighbour upkeep (Verlet lists, periodic re-sorting), velocity gradient,
/// material per part, pair forces and the particles' CFL step. Its force array is the
/// particles' acceleration; the particle integrator gathers it with contact's.
#pragma once

#include <functional>
#include <vector>

#include "backends/array.hpp"
#include "core/driver/step_control.hpp"
#include "core/fields/state.hpp"
#include "core/scene/device_model.hpp"
#include "core/sph/neighbor_search.hpp"
#include "core/sph/particle_links.hpp"
#include "kernels/sph/sph_update.hpp"

namespace ejecta::sph {

/// Periodic axes of the scene's [sph] table.
Periodic scenePeriodic(const scene::Scene& s);
/// The scene's symmetry planes ([[symmetry]]) as the pair loops' mirrors.
Mirror sceneMirror(const scene::Scene& s);

template <class Exec>
class SphSystem {
 public:
  /// Per-part constants and models, the skin, the first neighbour lists. With `links` (a rank
  /// of a distributed run) the particles are distributed first, the owned ones listed, and the
  /// ghosts kept current from their owners (core/sph/particle_links.hpp).
  void setup(const scene::Scene& s, State& st, ParticleLinks* links = nullptr);
  /// Rebuilds the lists when particles moved past the skin, re-sorting the particles by cell
  /// every `reorder_interval` builds; true when the particles were permuted or, on ranks,
  /// redistributed (contact's slaves follow by global id).
  bool maintainNeighbors(State& st, Real dt);
  /// Velocity gradient, material, forces (into the particles' acceleration) at the state's
  /// time for the step dt just taken. Returns the smallest CFL step (kind None without one).
  /// Throws NumericalFailure for a particle with a non-finite state.
  driver::StepLimit computeForces(State& st, Real dt);
  /// Zero SPH accelerations and heating (a phase without SPH sums: particles fly ballistically
  /// and keep their internal energy), and the bonded particles' reactions.
  void clearForces(State& st) {
    st.particles.acceleration().fill(0.0);
    st.particles.heating().fill(0.0);
    coupling_force_.fill(0.0);
    parent_power_.fill(0.0);
  }

  /// Bonded particles (kernels/sph/bonded.hpp) onto their parents at the state's
  /// configuration, before the list upkeep and the force pass read them. Only those of awake
  /// parents (a bonded particle of theirs had a free neighbour at the last list build); none
  /// while there is no free particle. The others keep their place of the last build, and the
  /// list upkeep bounds their motion by their parents' nodes' (bondedMotion).
  void ride(State& st) { ride(st, false); }
  /// The bonded particles' SPH forces on the nodes (3 per node; empty without bonded
  /// particles), from the last force pass.
  View<const Real> couplingForce() const { return coupling_force_.cview(); }
  /// The parents' share of the pair work over the velocity step dt_avg: e += dt_avg P / m.
  void heatParents(State& st, Real dt_avg) const;
  /// The population changed (births, releases): per-part data stays, the lists are rebuilt
  /// (on ranks after the newborn migrated to their owners and the ghosts were chosen anew:
  /// collective; returns true then, the particles having moved).
  bool populationChanged(State& st);
  /// After a restart read the archived build: the same lists as the interrupted run's.
  void restore(State& st);

  const NeighborSearch& neighbors() const { return neighbors_; }
  template <class Ar>
  void archive(Ar& ar) {
    neighbors_.archive(ar);
    if (!has_bonding_) return;
    // Per node and per element (zero where none applies): a layout any rank count reads.
    if constexpr (!Ar::kReads) spreadBuild();
    ar("bonding/node_x_build", bond_node_x_build_);
    ar("bonding/volume_limit", elem_volume_limit_);
    restored_build_ = Ar::kReads;  // restore() takes the bonded rows from them
  }

 private:
  void buildNeighbors(State& st);
  /// [sph] dead: free particles above the height or with no neighbour at this build become
  /// dead (out of the grids and sums). True when some did.
  bool markDead(State& st);
  /// ride() then, on ranks, the ghost copies of bonded particles from their owners.
  void ride(State& st, bool all);
  /// The ride of this rank's bonded particles alone.
  void rideOwned(State& st, bool all);
  /// After a list build: which parents are awake, their nodes' positions and the volumes at
  /// which their bonded particles' h would have grown by a quarter skin.
  void markAwake(State& st, bool record_build);
  /// The pair passes' particle list and the reactions' node CSR over the bonded particles with
  /// a free neighbour (after a build).
  void indexPasses(State& st);
  /// True when a bonded particle may have come within reach of a free one since the build,
  /// given the free particles' own motion `free_motion`.
  bool bondedStale(const State& st, Real free_motion) const;
  /// The particles' h shapes where some part's h is ellipsoidal (the lists' ellipsoidal test),
  /// else null.
  static const Array<Real>* shapes(const ParticleState& P) {
    return P.layout().anisotropic_h ? &P.smoothingShape() : nullptr;
  }
  /// The node and element CSRs of the bonded particles (after any change of the population or
  /// order), and the free and bonded counts.
  void indexBonded(const State& st);
  /// The bonded elements' volume limits into a per-element array (elem_volume_limit_), for
  /// the archive; gatherBuild() takes them back after a restart's indexBonded().
  void spreadBuild();
  void gatherBuild();
  /// Reactions on the nodes and power to the parents from the bonded particles' SPH sums.
  void bondedReactions(const State& st);
  /// On ranks, at a build (collective): the rows of other ranks' bonded particles with a free
  /// neighbour on this rank's ghost elements (id, natural coordinates, mass).
  void indexRemoteRows(State& st);
  /// On ranks, each pass (collective): those rows' accelerations and the ghost elements'
  /// heating power from their owners.
  void receiveRemoteReactions(const State& st);
  /// Collective: the records of the owned elements other ranks want (head: per element, may
  /// be null; row: per bonded particle with a free neighbour), in wantedElements() order.
  std::vector<std::vector<Real>> ownedRowRecords(
      const State& st, const std::function<void(Index, std::vector<Real>&)>& head,
      const std::function<void(Index, std::vector<Real>&)>& row);
  SphViews views(State& st);
  [[noreturn]] void reportFailure(const State& st, Index i) const;

  const scene::Scene* scene_ = nullptr;
  ParticleLinks* links_ = nullptr;
  std::vector<scene::DeviceModel> models_;  ///< per part (indexed by part)
  Array<Real> part_params_{"ejecta::sph::part_params"};
  Array<Real> mid_volume_{"ejecta::sph::mid_volume"};
  Array<Real> mid_h_{"ejecta::sph::mid_smoothing_length"};
  bool conduction_ = false;      ///< some part has an artificial conductivity
  bool reconstruct_ = false;     ///< some part reconstructs its viscosity's velocities
  int uniform_kernel_ = -1;      ///< the particle parts' common kernel, -1 when they differ
  bool same_viscosity_ = false;  ///< the particle parts' alpha and beta are all the same
  std::vector<Index> part_memory_;
  Array<Real> bond_bounds_{"ejecta::sph::bond_bounds"};  ///< kBondStride per part
  Index bonded_count_ = 0, free_count_ = 0, dead_count_ = 0;
  bool has_bonding_ = false;  ///< the model starts with bonded particles (every rank alike)
  bool born_ = false;         ///< some particle is kParticleBorn (until the next force pass ends)
  Array<Index> node_bond_offset_{"ejecta::sph::node_bond_offset"};
  Array<Index> node_bond_{"ejecta::sph::node_bond_entry"};  ///< 8 j + I
  Array<Index> elem_bond_offset_{"ejecta::sph::element_bond_offset"};
  Array<Index> elem_bond_{"ejecta::sph::element_bond_particle"};
  Array<Index> pass_ids_{"ejecta::sph::pass_particles"};  ///< free + bonded with a neighbour
  /// The pair passes' cut into one run per thread (pairPassCuts), made at the first pass after
  /// each indexPasses (the lists and pass_ids_ change only there); pass_cut_all_: over every
  /// particle rather than pass_ids_.
  std::vector<Index> pass_cut_;
  bool pass_cut_all_ = false;
  /// With the fused gradient-material pass: the same per particle group (groupPassCuts).
  std::vector<std::vector<Index>> group_cut_;
  Array<Index> bond_elems_{"ejecta::sph::bonded_elements"};  ///< elements with bonded particles
  Array<Index> bond_nodes_{"ejecta::sph::bonded_nodes"};     ///< their nodes, ascending
  Array<std::uint8_t> awake_{"ejecta::sph::awake_parent"};   ///< per element
  /// The ride's runs over bond_elems_, one per thread, cut by the awake elements' particles
  /// (made at the first ride after markAwake).
  std::vector<Index> ride_cut_;
  Array<Real> bond_node_x_build_{"ejecta::sph::bonded_node_x_build"};  ///< 3 per node
  Array<Real> volume_limit_{"ejecta::sph::bonded_volume_limit"};       ///< per bonded element
  // The archive's per-element copy of volume_limit_ (transient).
  Array<Real> elem_volume_limit_{"ejecta::sph::archive_volume_limit"};
  bool restored_build_ = false;
  Index n_elements_ = 0;                                       ///< the state's (fixed)
  Array<Real> coupling_force_{"ejecta::sph::coupling_force"};  ///< 3 per node
  Array<Real> parent_power_{"ejecta::sph::parent_power"};      ///< W per element
  // On ranks (D-72): the ghost elements whose owners send their bonded rows, and the rows.
  Array<Index> wanted_elems_{"ejecta::sph::bonded_ghost_elements"};  ///< local, wantedElements()
  std::vector<GlobalId> remote_gid_;                                 ///< per row
  Array<Index> remote_elem_{"ejecta::sph::bonded_row_element"};      ///< per row: wanted index
  Array<Real> remote_xi_{"ejecta::sph::bonded_row_xi"};              ///< 3 per row
  Array<Real> remote_mass_{"ejecta::sph::bonded_row_mass"};
  Array<Real> remote_a_{"ejecta::sph::bonded_row_acceleration"};  ///< 3 per row
  Real skin_ = 0;
  Periodic periodic_{};
  Mirror mirror_{};
  NeighborSearch neighbors_;
};

/// The particles' central-difference step (see kernels/sph/sph_update.hpp SphIntegrate).
template <class Exec>
Real integrateParticles(State& st, View<const Real> contact_force, const Periodic& periodic,
                        const Mirror& mirror, const Real gravity[3], Real dt_avg, Real dt_new);

}  // namespace ejecta::sph
