/// \file
/// Host side of penalty contact: master segments from solid outer faces, slave sets, the
/// bucket search with a skin, the deterministic application of the forces, rigid targets
/// (fixed, free, guided, on a spring) and the per-contact force and impulse records.
#pragma once

#include <string>
#include <vector>

#include <array>
#include <unordered_map>

#include "backends/array.hpp"
#include "core/contact/contact_links.hpp"
#include "core/contact/cor_probe.hpp"
#include "core/contact/rigid_target.hpp"
#include "core/contact/tied_contact.hpp"
#include "core/diagnostics/contact_report.hpp"
#include "core/fields/hex_state.hpp"
#include "core/fields/node_state.hpp"
#include "core/fields/particle_state.hpp"
#include "core/scene/scene.hpp"
#include "core/sph/particle_links.hpp"
#include "kernels/contact/penalty.hpp"

namespace ejecta::contact {

using diagnostics::ContactReport;

/// On the ranks of a distributed run (links given, D-69) each rank's slaves are its owned nodes
/// and particles; every rank holds every master node; the springs on a face go to the owners of
/// its nodes, and every gather adds its shares in global slave order (slot key = slots x the
/// slave's global id + slot), which is the one-rank order: the state is the one-rank run's.
class ContactSystem final : public sph::ParticlePassengers {
 public:
  /// Segments, slaves and targets; target_mass: each [[target]] body's mass in scene order
  /// (masses are assigned in core/fields/initial_state.cpp, free bodies' nodes carry none).
  /// links, particle_links: a rank's of a distributed run (null: one rank).
  void setup(const scene::Scene& s, const NodeState& nodes, const ParticleState& particles,
             const std::vector<Real>& target_mass, ContactLinks* links = nullptr,
             sph::ParticleLinks* particle_links = nullptr);
  bool empty() const {
    return contacts_.empty() && ties_.size() == 0 && targets_.empty() && probes_.empty();
  }
  bool hasContacts() const { return !contacts_.empty() || ties_.size() > 0; }
  /// Adds to def the converting parts whose nodes are among its node-set slaves (their
  /// particles become particle slaves); returns the largest thickness the particles of its
  /// converting particle parts will have (spacing: the element's extent over nq).
  static Real adoptConvertingParts(const scene::Scene& s, scene::ContactDef& def);
  Index tiedNodes() const { return ties_.size(); }

  /// The next pass searches anew (the search benchmark; the candidate lists stay valid
  /// otherwise until a slave moves past the skin).
  void invalidate() { stale_ = true; }
  /// The particle population changed (births, then the stable sort by part; on ranks the
  /// migration of a list build) or the particles were re-sorted by cell: particle slave lists
  /// are rebuilt from the parts, each particle keeps its records (found by global id: among the
  /// old slaves, or among those that arrived with it from another rank), and a search follows.
  void particlesChanged(const ParticleState& particles);

  /// Migration (sph::ParticlePassengers): the held records of each particle side, by slot.
  int passengerStride() const override;
  void packPassengers(const std::vector<Index>& ids, std::vector<Real>& out) const override;
  void passengersArrived(const std::vector<GlobalId>& gids, const std::vector<Real>& in) override;

  /// Elements eroded (eroding contact): each deformable master surface is rebuilt from its
  /// part's alive elements, so eroded faces leave it and the faces they exposed join it (a face
  /// that stays keeps its node order); a slave whose segment left is released (new touch-down)
  /// and a search follows. Slaves are kept: nodes of eroded elements keep their mass and still
  /// strike the surfaces as point masses.
  /// On ranks (collective, every cycle while surfacesChange()): each rank's owned elements that
  /// left a changing surface go to every rank, which rebuilds the surface from the model's
  /// elements (ContactDef::model_hexes) in the one-rank order.
  void elementsEroded(const HexState& hexes, const NodeState& nodes);
  /// After a one-rank restart: the statuses the archived surfaces were taken at.
  void surfacesRestored(const HexState& hexes);
  /// On ranks: some contact's master surface can change (it erodes or converts).
  bool surfacesChange() const {
    for (const Contact& c : contacts_)
      if (!c.model.ids.empty()) return true;
    return false;
  }

  /// Forces at the current state for a step of at most dt_est (the stiffness uses it):
  /// search upkeep, penalty pass, application into this system's force arrays (node forces,
  /// particle forces, target forces), which the integrators gather.
  /// Returns the step limit contact asks for (infinity when none).
  /// On ranks (collective) a search first chooses the faces near each rank's slaves, whose
  /// nodes then travel every cycle (D-79).
  template <class Exec>
  Real update(NodeState& nodes, ParticleState& particles, Real dt_est, Real dt_last);
  /// On ranks, after a restart's contact and particle records are in (collective): the faces
  /// near the slaves and those of their held springs are chosen, their nodes brought.
  void restoredOnRanks(NodeState& nodes, const ParticleState& particles);

  /// Before the nodes move: impulses over dt_avg, contact power at v^{n-1/2}, rigid targets
  /// integrated (their nodes moved); returns the external work of gravity and springs on them.
  template <class Exec>
  Real beginStep(NodeState& nodes, const ParticleState& particles, Real dt_avg, Real dt,
                 const Real gravity[3]);
  /// After nodes and particles moved: contact work over the step into the contact energy.
  template <class Exec>
  void endStep(const NodeState& nodes, const ParticleState& particles, Real dt_avg);
  /// COR probes sample the mean normal velocity of their particles.
  void sampleProbes(const ParticleState& particles) { probes_.sample(particles); }

  /// Restart archive: candidate lists, per-slave records and held stiffnesses, rigid bodies,
  /// impulses, energy and the forces of the last pass. On ranks (collective) the file holds
  /// the one-rank layout: the writer lays the model's contacts out on rank 0 (the slaves by
  /// global id, the sums of the ranks' shares; no candidate lists: the reader searches anew,
  /// which gives the same springs), the one-rank archive writes them and the rank's own come
  /// back; the reader reads the model's and keeps its slaves' records (particles: after the
  /// SPH restore chose its share, in particlesChanged).
  template <class Ar>
  void archive(Ar& ar) {
    if (!links_) return archiveLayout(ar);
    std::vector<Contact> mine = std::move(contacts_);
    const Real energy = energy_, power_old = power_old_;
    const bool stale = stale_;
    contacts_ = modelContacts(mine, Ar::kReads);  // collective; shells when reading
    archiveLayout(ar);
    if constexpr (Ar::kReads) {
      adoptModel(mine);
    } else {
      energy_ = energy, power_old_ = power_old, stale_ = stale;
    }
    contacts_ = std::move(mine);
  }

  /// Node contact forces (3 per node; empty without FEM slaves or deformable masters).

  View<const Real> nodeForces() const { return node_force_.cview(); }
  /// Zeroes every force this system applies (a phase without contact).
  void clearForces(ParticleState& particles);
  Real energy() const { return energy_; }
  /// Kinetic energy of the free rigid targets (their nodes carry no mass; on ranks rank 0's,
  /// every rank moving the same bodies).
  Real targetKinetic() const {
    return !links_ || links_->rank() == 0 ? contact::targetKinetic(targets_) : 0.0;
  }
  /// Mass and momentum of free targets per part (for matsum), indexed by part.
  const std::vector<RigidTarget>& targets() const { return targets_; }
  std::vector<ContactReport> reports() const;
  const std::vector<CorProbeState>& probes() const { return probes_.list(); }
  /// Master segments of contact i (4 node ids each).
  View<const Index> segments(std::size_t i) const { return contacts_[i].seg.cview(); }
  /// Step-limiting slave of the last pass (id -1 when none).
  const LimitingSlave& limitingSlave() const { return limiting_; }

 private:
  struct Side {
    bool particles = false;
    Array<Index> ids{"ejecta::contact::slave_ids"};
    /// Per slave, its entity's global id; per slot, slots x that + slot: the gather's order.
    Array<GlobalId> key{"ejecta::contact::slave_key"};
    Array<GlobalId> slot_key{"ejecta::contact::slot_key"};
    Array<Real> thickness{"ejecta::contact::slave_thickness"};
    Array<Index> offset{"ejecta::contact::candidate_offset"};
    Array<Index> count{"ejecta::contact::candidate_count"};
    Array<Index> list{"ejecta::contact::candidate_list"};
    /// The force pass's runs, one per thread, cut by candidates at the search (weightedCuts).
    std::vector<Index> cut;
    Array<Index> seg{"ejecta::contact::slave_segment"};
    Array<Real> force{"ejecta::contact::slave_force"};
    Array<Real> coord{"ejecta::contact::slave_coord"};
    Array<Real> penetration{"ejecta::contact::slave_penetration"};
    Array<Real> stiffness{"ejecta::contact::slave_stiffness"};
    Array<Real> rest{"ejecta::contact::slave_rest_depth"};
    Array<Real> x_build{"ejecta::contact::slave_x_at_build"};
    // The force gather (kernels/contact/force_gather.hpp): slaves by segment, per pass; and
    // for an FEM side, each master node's slave index and which slaves are master nodes.
    Array<Index> bucket_offset{"ejecta::contact::bucket_offset"};
    Array<Index> bucket_cursor{"ejecta::contact::bucket_cursor"};
    Array<Index> bucket{"ejecta::contact::bucket"};
    Array<Index> self_slot{"ejecta::contact::master_self_slot"};
    Array<std::uint8_t> on_master{"ejecta::contact::slave_on_master"};
    // On ranks, the pass's slots of this rank's slaves, then those other ranks' slaves put on
    // faces with a node this rank owns (tradeSlots).
    Array<Index> all_seg{"ejecta::contact::traded_slot_segment"};
    Array<Real> all_force{"ejecta::contact::traded_slot_force"};
    Array<Real> all_coord{"ejecta::contact::traded_slot_coord"};
    Array<GlobalId> all_key{"ejecta::contact::traded_slot_key"};
  };
  /// On ranks, a master surface that changes: the model's elements it is made from (8 local
  /// nodes each, in increasing global id), their statuses as far as this rank has heard, and
  /// this rank's owned ones (local element, place).
  struct ModelSurface {
    std::vector<Index> conn;
    std::vector<GlobalId> ids;
    std::vector<std::uint8_t> status;
    std::vector<std::pair<Index, Index>> owned;
    bool owned_found = false;
    /// On one rank, a changing surface: the elements it is taken from (its part's, or its
    /// body's) and whether each was alive when its segments were last taken.
    std::vector<Index> elements;
    std::vector<std::uint8_t> alive;
  };
  struct Contact {
    scene::ContactDef def;
    ModelSurface model;
    Array<Index> seg{"ejecta::contact::segments"};
    Array<Real> box{"ejecta::contact::segment_box"};
    Array<Index> master_nodes{"ejecta::contact::master_nodes"};
    /// Per master node, its faces as 4 g + v (vertex v of segment g), in increasing g.
    Array<Index> face_offset{"ejecta::contact::master_face_offset"};
    Array<Index> face{"ejecta::contact::master_face"};
    bool gather_indexed = false;  ///< the sides' self_slot / on_master match the segments
    Index owned_masters = 0;      ///< master nodes this rank owns (the first ones; all on one)
    /// On ranks, per segment the other ranks owning one of its nodes (4 each, -1 padded).
    std::vector<int> seg_ranks;
    Array<Real> master_x_build{"ejecta::contact::master_x_at_build"};
    Array<Index> grid_start{"ejecta::contact::grid_start"}, grid_items{"ejecta::contact::grid"};
    /// On ranks, per segment: 1 when it is near this rank's slaves (its nodes travel; only
    /// these are searched); empty: every segment (one rank, rigid and changing surfaces).
    std::vector<std::uint8_t> near;
    SegmentGrid grid{};
    Real reach = 0, skin = 0;
    int target = -1;  ///< index into targets_ when the master is rigid (every rigid one is)
    Side sides[2];
    int n_sides = 0;
    Real force[3] = {0, 0, 0}, impulse[3] = {0, 0, 0};
    Real moment[3] = {0, 0, 0};  ///< of force, about def.moment_point
    Index active = 0, builds = 0;
    std::int64_t punched = 0;  ///< slaves that punched through (over the run)
    Real max_penetration = 0;
    Real energy = 0, power_old = 0;  ///< this contact's share of the contact energy
  };

  void addContact(const scene::Scene& s, const scene::ContactDef& def, const NodeState& nodes,
                  const ParticleState& particles);
  /// The archive in the one-rank layout of contacts_.
  template <class Ar>
  void archiveLayout(Ar& ar);
  /// On ranks: the model's contacts in the one-rank layout on rank 0 (collective: rows of
  /// every rank's slaves by global id, sums of their shares; energy_ and stale_ too), or for
  /// reading, empty shells of `mine` for the file to fill.
  std::vector<Contact> modelContacts(const std::vector<Contact>& mine, bool shells);
  /// On ranks, after reading the model's contacts into contacts_: each of `mine` takes its
  /// slaves' records and rank 0 the sums (the others none); particle slaves' records wait as
  /// arrivals for particlesChanged. A search follows.
  void adoptModel(std::vector<Contact>& mine);
  /// The elements whose outer faces make the contact's surface (null: all of its part's).
  const std::uint8_t* body(const scene::ContactDef& def) const {
    return def.faces == scene::ContactFaces::Plain ? plain_.data() : nullptr;
  }
  /// Every owned particle of the contact's parts as a slave, in index order; returns the largest
  /// slave thickness.
  Real fillParticleSide(Side& sd, const scene::ContactDef& def,
                        const ParticleState& particles) const;

  /// The surface's faces as the contact keeps them: off the symmetry planes and, with
  /// surface_normal, facing it (x: the current positions).
  std::vector<Index> keptFaces(const Contact& c, std::vector<Index> faces, const Real* x) const;
  /// On one rank: the elements a deformable surface is taken from, all alive (at set-up).
  void watchSurface(Contact& c, const scene::Mesh& mesh) const;
  /// Whether an element of surface `m` left it or came back since its alive flags were taken;
  /// takes them anew.
  static bool noteSurface(ModelSurface& m, const std::uint8_t* status);
  /// The contact's master faces become `now` (4 node ids each): a face that stays keeps its
  /// node order and its springs (renumbered), one that left releases them; a search follows.
  void replaceSegments(Contact& c, const std::vector<Index>& now);
  /// elementsEroded on ranks.
  void surfacesOnRanks(const HexState& hexes, const NodeState& nodes);
  /// The sorted, unique nodes of the contact's segments and the faces of each.
  static void setMasterNodes(Contact& c);
  /// The FEM sides' self_slot and on_master for the current segments, the owned master nodes
  /// and (on ranks) the segments' other owner ranks.
  void indexGather(Contact& c, const NodeState& nodes) const;
  /// Each slave's key from its entity: a node's global id, a particle's.
  void setKeys(Side& sd, const ParticleState& particles) const;
  /// On ranks: the side's touching slots to the owners of their faces' nodes and theirs from
  /// the others, into the side's all_* arrays (this rank's first); returns the slot count.
  Index tradeSlots(const Contact& c, Side& sd) const;
  /// The side's pass force on its slaves, summed in slot-key order over every rank's (what a
  /// rigid master takes, negated).
  std::array<Real, 3> rigidForce(const Side& sd) const;
  /// The pass's slave forces onto slaves and master nodes (the gather) and into the contact's
  /// totals and its rigid target's force.
  template <class Exec>
  void applyForces(Contact& c, Side& sd, RigidTarget* target, View<const Real> x_node,
                   View<Real> particle_force);
  /// Per-slave records sized for the side's slaves, as before the first pass.
  static void sizeSlaveRecords(Side& sd);
  template <class Exec>
  void search(Contact& c, const NodeState& nodes, const ParticleState& particles);
  /// The segment grid of the boxes (c.box) within [lo, hi], cells of about `cell`.
  static void binSegments(Contact& c, const Real lo[3], const Real hi[3], Real cell);
  /// The force pass's runs over a side's slaves, `parts` of about equal work (Side::cut).
  static std::vector<Index> forceCuts(const Side& sd, Index parts);
  /// The side's candidate segments per slave, and its slaves' positions at this build.
  template <class Exec>
  void findCandidates(const Contact& c, Side& sd, const NodeState& nodes,
                      const ParticleState& particles);
  /// x_build(q) = x(ids(q)), 3 per entry.
  template <class Exec>
  static void recordPositions(const Array<Real>& x, const Array<Index>& ids, Array<Real>& x_build);
  template <class Exec>
  bool stale(const Contact& c, const NodeState& nodes, const ParticleState& particles) const;
  /// The largest motion since the last search of the contact's master nodes (on ranks the
  /// owned ones) into moves[0] and of each side's slaves into moves[1 + k].
  template <class Exec>
  void motions(const Contact& c, const NodeState& nodes, const ParticleState& particles,
               Real* moves) const;
  /// On ranks (collective): which contacts search anew, from every rank's largest motions
  /// (moves: per contact, owned master nodes then each side's slaves, as motions() gives them)
  /// and staleness; the searching ones choose their near faces first.
  std::vector<Real> searchesOnRanks(std::vector<Real> moves, NodeState& nodes,
                                    const ParticleState& particles);
  /// On ranks (collective): for each contact flagged in `redo` whose surface is deformable and
  /// fixed, the segments near any rank's slaves, from their first node's owner (which holds
  /// all four current); with `springs`, also those of this rank's held springs. Then the nodes
  /// of every contact's near segments are wanted (ContactLinks::wantMasterNodes).
  void chooseFaces(const std::vector<Real>& redo, NodeState& nodes, const ParticleState& particles,
                   bool springs);
  SlaveViews slaveViews(const Side& s, const NodeState& nodes,
                        const ParticleState& particles) const;
  template <class Exec>
  Real power(const NodeState& nodes, const ParticleState& particles) const;
  /// Contact c's share of power(): its pass forces times the slaves' velocities relative to
  /// the master.
  template <class Exec>
  Real contactPower(const Contact& c, const NodeState& nodes, const ParticleState& particles) const;

  std::vector<Contact> contacts_;
  TiedContact ties_;
  std::vector<RigidTarget> targets_;
  std::vector<scene::SymmetryPlane> planes_;  ///< faces on them are not surface
  /// Per element, 1 for a plain element (set up only when a contact's faces are "plain").
  std::vector<std::uint8_t> plain_;
  CorProbes probes_;
  Array<Real> node_force_{"ejecta::contact::node_force"};
  Real energy_ = 0, power_old_ = 0;
  bool stale_ = true;
  bool particle_slaves_ = false;  ///< some contact has a particle side (now or after births)
  LimitingSlave limiting_;
  ContactLinks* links_ = nullptr;
  /// Records of particles that arrived from other ranks (passengersArrived), by global id:
  /// their offset in arrived_, until the next particlesChanged.
  std::unordered_map<GlobalId, std::size_t> arrived_at_;
  std::vector<Real> arrived_;
};

template <class Ar>
void ContactSystem::archiveLayout(Ar& ar) {
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    Contact& c = contacts_[i];
    const std::string p = "contact/" + std::to_string(i) + "/";
    ar(p + "segments", c.seg);  // erosion changes them
    setMasterNodes(c);
    ar(p + "master_x_build", c.master_x_build);
    for (int a = 0; a < 3; ++a) {
      ar.scalar(p + "force" + char('x' + a), c.force[a]);
      ar.scalar(p + "impulse" + char('x' + a), c.impulse[a]);
    }
    ar.scalar(p + "active", c.active), ar.scalar(p + "builds", c.builds);
    ar.scalar(p + "max_penetration", c.max_penetration);
    ar.scalar(p + "punched_through", c.punched);
    ar.scalar(p + "energy", c.energy), ar.scalar(p + "power_old", c.power_old);
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      const std::string q = p + "side" + std::to_string(k) + "/";
      // Slaves first (births change the particle side; the reader sizes every array from the
      // file); the candidate lists sized to them even before the first search.
      ar(q + "ids", sd.ids), ar(q + "key", sd.key);
      sd.slot_key = Array<GlobalId>("ejecta::contact::slot_key");  // from the keys, next pass
      const Index n = sd.ids.size();
      sd.count.resize(n), sd.offset.resize(n + 1);
      ar(q + "count", sd.count), ar(q + "offset", sd.offset);
      sd.list.resize(hostRead(sd.offset)[n]);
      ar(q + "list", sd.list), ar(q + "x_build", sd.x_build), ar(q + "thickness", sd.thickness);
      ar(q + "seg", sd.seg), ar(q + "force", sd.force), ar(q + "coord", sd.coord);
      ar(q + "penetration", sd.penetration), ar(q + "stiffness", sd.stiffness);
      ar(q + "rest", sd.rest);
    }
  }
  ties_.archive(ar);
  for (std::size_t i = 0; i < targets_.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const std::string p = "target/" + std::to_string(i) + "/";
      ar.scalar(p + "V" + char('x' + a), targets_[i].V[a]);
      ar.scalar(p + "D" + char('x' + a), targets_[i].D[a]);
      ar.scalar(p + "F" + char('x' + a), targets_[i].F[a]);
    }
  probes_.archive(ar);
  ar("contact/node_force", node_force_);  // the particles' are a particle field
  ar.scalar("contact/energy", energy_), ar.scalar("contact/power_old", power_old_);
  ar.scalar("contact/stale", stale_);
}

}  // namespace ejecta::contact
