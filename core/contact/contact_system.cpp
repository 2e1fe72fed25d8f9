/// \file
/// Penalty contact on the host: set-up, search upkeep, deterministic force application, rigid
/// targets and contact energy.
#include "core/contact/contact_system.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "backends/parallel.hpp"
#include "core/contact/surfaces.hpp"
#include "core/io/deck.hpp"
#include "core/scene/element_roles.hpp"
#include "core/scene/symmetry.hpp"
#include "kernels/contact/force_gather.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::contact {

namespace {

/// Nodal force arrays are allocated on first use (3 per node).
void needNodeForces(Array<Real>& node_force, Index nodes) {
  if (node_force.size() == 0) node_force = Array<Real>("ejecta::contact::node_force", 3 * nodes);
}

}  // namespace

void ContactSystem::setup(const scene::Scene& s, const NodeState& nodes,
                          const ParticleState& particles, const std::vector<Real>& target_mass,
                          ContactLinks* links, sph::ParticleLinks* particle_links) {
  links_ = links;
  // Rigid targets: every rigid part a contact names as its surface is one (fixed unless a
  // [[target]] frees it).
  for (std::size_t k = 0; k < s.targets.size(); ++k) {
    const scene::Target& g = s.targets[k];
    RigidTarget t;
    t.part = g.part;
    t.free = g.free;
    t.axis = g.axis;
    t.spring_k = g.spring_k;
    t.spring_c = g.spring_c;
    t.nodes = scene::partNodes(s.mesh, g.part);
    t.mass = target_mass[k];  // the body's mass: core/fields/initial_state.cpp
    for (const scene::SymmetryPlane& p : s.symmetry) t.held[p.axis] = true;
    targets_.push_back(std::move(t));
  }
  planes_ = s.symmetry;
  for (const scene::ContactDef& def : s.contacts)
    if (def.faces == scene::ContactFaces::Plain && plain_.empty()) plain_ = scene::plainElements(s);
  for (const scene::ContactDef& def : s.contacts) addContact(s, def, nodes, particles);
  ties_.setup(s);
  if (ties_.size() > 0) needNodeForces(node_force_, nodes.size());
  probes_.setup(s, particles, links);
  // Migrating particle slaves take their held springs along.
  if (particle_links && particle_slaves_) particle_links->carryPassengers(this);
}

Real ContactSystem::fillParticleSide(Side& sd, const scene::ContactDef& def,
                                     const ParticleState& particles) const {
  sd.particles = true;
  std::vector<Index> ids;
  const auto status = hostRead(particles.status());
  const Index owned = particles.ownedCount();  // a rank's ghosts are their owners' slaves
  for (const ParticleGroup& g : particles.groups())
    if (std::find(def.particle_parts.begin(), def.particle_parts.end(), g.part) !=
        def.particle_parts.end())
      for (Index i = g.range.begin; i < std::min(g.range.end, owned); ++i)
        if (status[i] != kParticleBonded) ids.push_back(i);  // bonded: their nodes
  assignFromHost<Index>(sd.ids, ids);
  setKeys(sd, particles);
  sd.thickness.resize(sd.ids.size());
  const auto spacing = hostRead(particles.spacing());
  auto thickness = hostEdit(sd.thickness);
  Real t_max = 0.0;
  for (Index k = 0; k < sd.ids.size(); ++k) {
    thickness[k] = def.particle_thickness * spacing[ids[k]];
    t_max = std::max(t_max, thickness[k]);
  }
  return t_max;
}

void ContactSystem::sizeSlaveRecords(Side& sd) {
  const Index slots = kContactSlots * sd.ids.size();
  sd.seg.resize(slots, -1);
  sd.force.resize(3 * slots, 0.0);
  sd.coord.resize(2 * slots, 0.0);
  sd.penetration.resize(slots, 0.0);
  sd.stiffness.resize(slots, 0.0);
  sd.rest.resize(slots, 0.0);
}

void ContactSystem::addContact(const scene::Scene& s, const scene::ContactDef& def_in,
                               const NodeState& nodes, const ParticleState& particles) {
  scene::ContactDef def = def_in;
  // (a rank's scene has them from the whole model already: its mesh is only its piece)
  const Real t_born = def.born_thickness >= 0.0 ? def.born_thickness : adoptConvertingParts(s, def);
  Contact c;
  c.def = def;
  if (!def.model_hexes.empty()) {  // a rank's changing surface (D-77)
    ModelSurface& m = c.model;
    m.conn = def.model_hexes, m.ids = def.model_hex_ids;
    m.status.assign(m.ids.size(), fem::kAlive);
    c.def.model_hexes.clear(), c.def.model_hex_ids.clear();
  }
  if (s.materials[s.parts[def.surface].material].isRigid()) {
    for (std::size_t t = 0; t < targets_.size() && c.target < 0; ++t)
      if (targets_[t].part == def.surface) c.target = static_cast<int>(t);
    if (c.target < 0) {  // a rigid surface without [[target]]: fixed
      RigidTarget t;
      t.part = def.surface;
      targets_.push_back(std::move(t));
      c.target = static_cast<int>(targets_.size()) - 1;
    }
  }
  std::vector<Index> seg = def.segments.empty() ? masterFaces(s, def, body(def)) : def.segments;
  c.def.segments.clear();
  if (seg.empty())
    throw io::DeckError(s.deck_path + ":1:1: error: contact '" + def.name + "': no face of part '" +
                        s.parts[def.surface].name +
                        "' faces along surface_normal (within 45 degrees)");
  assignFromHost<Index>(c.seg, seg);
  setMasterNodes(c);
  if (!links_ && c.target < 0) watchSurface(c, s.mesh);
  // Slaves: FEM nodes of the node sets (union), particles of the parts.
  Real t_max = 0.0;
  if (!def.node_sets.empty()) {
    std::vector<Index> ids;
    for (Index ns : def.node_sets)
      ids.insert(ids.end(), s.node_sets[ns].nodes.begin(), s.node_sets[ns].nodes.end());
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    // A rank's slaves are its owned nodes (the first ones, ascending in global id as in index).
    ids.erase(std::lower_bound(ids.begin(), ids.end(), nodes.ownedCount()), ids.end());
    Side& sd = c.sides[c.n_sides++];
    assignFromHost<Index>(sd.ids, ids);
    setKeys(sd, particles);
    sd.thickness =
        Array<Real>("ejecta::contact::slave_thickness", sd.ids.size(), def.node_thickness);
    t_max = std::max(t_max, def.node_thickness);
    needNodeForces(node_force_, nodes.size());
  }
  if (!def.particle_parts.empty()) {
    t_max = std::max({t_max, t_born, fillParticleSide(c.sides[c.n_sides++], def, particles)});
    particle_slaves_ = true;
  }
  for (int k = 0; k < c.n_sides; ++k) sizeSlaveRecords(c.sides[k]);
  if (links_) links_->maxInPlace(&t_max, 1);  // the model's: every rank's reach and skin alike
  if (c.target < 0) needNodeForces(node_force_, nodes.size());  // nodal reactions
  // Skin: the given one, else twice the largest thickness or a quarter of the mean segment
  // size, whichever is larger.
  const Real size = meanFaceSize(s.mesh, seg);
  c.skin = def.skin > 0.0 ? def.skin : std::max(2.0 * t_max, 0.25 * size);
  c.reach = t_max + c.skin;
  contacts_.push_back(std::move(c));
}

SlaveViews ContactSystem::slaveViews(const Side& sd, const NodeState& nodes,
                                     const ParticleState& particles) const {
  SlaveViews v;
  v.ids = sd.ids.cview();
  v.thickness = sd.thickness.cview();
  if (sd.particles) {
    v.x = particles.position().cview();
    v.v = particles.velocity().cview();
    v.mass = particles.mass().cview();
  } else {
    v.x = nodes.position().cview();
    v.v = nodes.velocity().cview();
    v.mass = nodes.mass().cview();
  }
  return v;
}

template <class Exec>
Real ContactSystem::update(NodeState& nodes, ParticleState& particles, Real dt_est, Real dt_last) {
  if (node_force_.size() > 0) node_force_.fill(0.0);
  if (particle_slaves_) particles.contactForce().fill(0.0);
  for (RigidTarget& t : targets_) t.F[0] = t.F[1] = t.F[2] = 0.0;
  limiting_ = {};
  Real dt_limit = std::numeric_limits<Real>::infinity();
  // Which contacts search anew: on ranks from the model's largest motions (each rank's slaves
  // and owned master nodes), then the faces near each rank's slaves are chosen.
  std::vector<Real> redo(contacts_.size(), 0.0);
  if (links_) {
    std::vector<Real> moves(3 * contacts_.size(), 0.0);
    if (!stale_)
      for (std::size_t i = 0; i < contacts_.size(); ++i)
        if (contacts_[i].seg.size() > 0)
          motions<Exec>(contacts_[i], nodes, particles, &moves[3 * i]);
    redo = searchesOnRanks(std::move(moves), nodes, particles);
  } else {
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      const Contact& c = contacts_[i];
      if (c.seg.size() > 0 && (stale_ || stale<Exec>(c, nodes, particles))) redo[i] = 1.0;
    }
  }
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    Contact& c = contacts_[i];
    for (int a = 0; a < 3; ++a) c.force[a] = c.moment[a] = 0.0;
    c.active = 0;
    if (c.seg.size() == 0) {  // every face eroded: nothing to touch
      for (int k = 0; k < c.n_sides; ++k) c.sides[k].seg.fill(-1);
      continue;
    }
    if (redo[i] > 0.0) search<Exec>(c, nodes, particles);
    if (!c.gather_indexed) indexGather(c, nodes);
    SurfaceView m;
    m.seg = c.seg.cview();
    m.x = nodes.position().cview();
    m.v = nodes.velocity().cview();
    m.mass = nodes.mass().cview();
    m.box = c.box.cview();
    PenaltyParams p{};
    p.dt = dt_est;
    p.dt_last = dt_last;
    p.scale = c.def.stiffness_scale;
    p.zeta = c.def.damping / 100.0;
    p.mu_s = c.def.mu_s;
    p.mu_d = c.def.mu_d;
    p.decay = c.def.decay;
    p.dt_factor = c.def.dt_factor;
    p.rigid_master = c.target >= 0 ? 1 : 0;
    RigidTarget* target = c.target >= 0 ? &targets_[c.target] : nullptr;
    // Against a rigid body the master velocity is the body's (its nodes are moved, not
    // integrated).
    if (target)
      for (int a = 0; a < 3; ++a) p.master_v[a] = target->V[a];
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      PenaltyForce f{m,
                     slaveViews(sd, nodes, particles),
                     sd.offset.cview(),
                     sd.count.cview(),
                     sd.list.cview(),
                     p,
                     sd.seg.view(),
                     sd.force.view(),
                     sd.coord.view(),
                     sd.penetration.view(),
                     sd.stiffness.view(),
                     sd.rest.view()};
      ValLoc<Real> best{std::numeric_limits<Real>::max(), -1};
      // In the search's runs (sd.cut): the same bits for any cut, MinLoc is exact in any
      // grouping.
      if (sd.cut.empty() || sd.cut.back() != sd.ids.size())
        sd.cut = forceCuts(sd, static_cast<Index>(Exec::concurrency()));
      parallel_reduce_cut<Exec>("ejecta::contact::penalty", sd.cut, f, MinLoc<Real>(best));
      if (best.loc >= 0 && best.val < dt_limit) {
        dt_limit = best.val;
        const Index slave = hostRead(sd.ids)[best.loc];
        limiting_ = {c.def.name, sd.particles,
                     sd.particles ? hostRead(particles.globalId())[slave] : slave};
      }
      applyForces<Exec>(c, sd, target, nodes.position().cview(),
                        sd.particles ? particles.contactForce().view() : View<Real>{});
    }
  }
  if (links_) {  // the smallest over the ranks (the limiting slave's rank keeps its name)
    Real m = -dt_limit;
    links_->maxInPlace(&m, 1);
    if (-m < dt_limit) limiting_ = {};
    dt_limit = -m;
  }
  ties_.addForces(nodes, dt_est, node_force_, dt_limit, limiting_);
  stale_ = false;
  return dt_limit;
}

template <class Exec>
void ContactSystem::applyForces(Contact& c, Side& sd, RigidTarget* target, View<const Real> x_node,
                                View<Real> particle_force) {
  const Index n = sd.ids.size();
  PassTotals t;
  parallel_reduce<Exec>(
      "ejecta::contact::pass_totals", Range{0, n},
      SumPassTotals{sd.seg.cview(),
                    c.seg.cview(),
                    sd.force.cview(),
                    sd.penetration.cview(),
                    sd.coord.cview(),
                    x_node,
                    {c.def.moment_point[0], c.def.moment_point[1], c.def.moment_point[2]},
                    kContactSlots},
      PassTotalsReducer{t});
  c.active += t.active;
  c.punched += t.punched;
  c.max_penetration = std::max(c.max_penetration, t.max_penetration);
  for (int a = 0; a < 3; ++a) c.force[a] -= t.force[a], c.moment[a] -= t.moment[a];
  // The slots in gather order (slots x the slave's global id + slot).
  constexpr Index K = kContactSlots;
  if (sd.slot_key.size() != K * n) {
    sd.slot_key.resize(K * n);
    const auto key = sd.key.cview();
    const auto slot_key = sd.slot_key.view();
    parallel_for<Exec>("ejecta::contact::slot_keys", Range{0, K * n},
                       [=](Index e) { slot_key[e] = K * key[e / K] + e % K; });
  }
  if (target) {
    const std::array<Real, 3> f = rigidForce(sd);
    for (int a = 0; a < 3; ++a) target->F[a] -= f[a];
  }
  const bool gather = !target && c.master_nodes.size() > 0;
  parallel_for<Exec>(
      "ejecta::contact::slave_forces", Range{0, n},
      ApplySlaveForces{sd.ids.cview(), sd.seg.cview(),
                       gather && !sd.particles ? sd.on_master.cview() : View<const std::uint8_t>{},
                       sd.force.cview(), sd.particles ? particle_force : node_force_.view(),
                       kContactSlots});
  if (!gather) return;
  // On ranks the slots of other ranks' slaves on faces with a node this rank owns come after
  // this rank's own.
  Index n_slots = K * n;
  View<const Index> slot_seg = sd.seg.cview();
  View<const Real> slot_force = sd.force.cview(), slot_coord = sd.coord.cview();
  View<const GlobalId> slot_key = sd.slot_key.cview();
  if (links_ && links_->ranks() > 1) {
    n_slots = tradeSlots(c, sd);
    slot_seg = sd.all_seg.cview(), slot_force = sd.all_force.cview();
    slot_coord = sd.all_coord.cview(), slot_key = sd.all_key.cview();
  }
  // Slots by segment: count, scan, fill, sort each bucket.
  const Index nseg = c.seg.size() / 4;
  sd.bucket_offset.resize(nseg + 1);
  sd.bucket_cursor.resize(nseg);
  sd.bucket_cursor.fill(0);
  parallel_for<Exec>("ejecta::contact::count_by_segment", Range{0, n_slots},
                     CountSlavesBySegment{slot_seg, sd.bucket_cursor.view()});
  const auto count = sd.bucket_cursor.cview();
  const auto offset = sd.bucket_offset.view();
  const auto cursor = sd.bucket_cursor.view();
  const Index total = parallel_scan<Exec, Index>("ejecta::contact::bucket_offsets", Range{0, nseg},
                                                 [=](Index g, Index& acc, bool final) {
                                                   const Index k = count[g];
                                                   if (final) offset[g] = acc, cursor[g] = acc;
                                                   acc += k;
                                                 });
  hostEdit(sd.bucket_offset)[nseg] = total;
  if (sd.bucket.size() < total) sd.bucket.resize(total);
  parallel_for<Exec>("ejecta::contact::fill_by_segment", Range{0, n_slots},
                     FillSlavesBySegment{slot_seg, sd.bucket_cursor.view(), sd.bucket.view()});
  parallel_for<Exec>("ejecta::contact::sort_buckets", Range{0, nseg},
                     SortBucket{sd.bucket_offset.cview(), slot_key, sd.bucket.view()});
  parallel_for<Exec, kMinParallelHeavy>(
      "ejecta::contact::gather_master_forces", Range{0, c.owned_masters},
      GatherMasterForces{c.master_nodes.cview(), c.face_offset.cview(), c.face.cview(),
                         sd.bucket_offset.cview(), sd.bucket.cview(),
                         sd.particles ? View<const Index>{} : sd.self_slot.cview(), slot_seg,
                         slot_key, slot_force, slot_coord, node_force_.view(), kContactSlots});
}

std::array<Real, 3> ContactSystem::rigidForce(const Side& sd) const {
  // (key, force) of every touching slot, of every rank's slaves, added in key order: the body
  // moves the same on any rank count and thread count.
  std::vector<Real> rows;
  {
    const auto seg = hostRead(sd.seg);
    const auto key = hostRead(sd.slot_key);
    const auto force = hostRead(sd.force);
    for (Index e = 0; e < seg.size(); ++e)
      if (seg[e] >= 0)
        rows.insert(rows.end(),
                    {static_cast<Real>(key[e]), force[3 * e], force[3 * e + 1], force[3 * e + 2]});
  }
  if (links_) rows = links_->allGather(rows);
  std::vector<std::size_t> order(rows.size() / 4);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return rows[4 * a] < rows[4 * b]; });
  std::array<Real, 3> f{0.0, 0.0, 0.0};
  for (const std::size_t k : order)
    for (int a = 0; a < 3; ++a) f[a] += rows[4 * k + 1 + a];
  return f;
}

template <class Exec>
Real ContactSystem::power(const NodeState& nodes, const ParticleState& particles) const {
  Real p = 0.0;
  // Owned entities only: a rank's ghosts are their owners' to count.
  if (node_force_.size() > 0) {
    const auto f = node_force_.cview();
    const auto v = nodes.velocity().cview();
    parallel_reduce<Exec>(
        "ejecta::contact::node_power", Range{0, 3 * nodes.ownedCount()},
        [=](Index i, Real& s) { s += f[i] * v[i]; }, Sum<Real>(p));
  }
  if (particle_slaves_) {
    const auto f = particles.contactForce().cview();
    const auto v = particles.velocity().cview();
    Real pp = 0.0;
    parallel_reduce<Exec>(
        "ejecta::contact::particle_power", Range{0, 3 * particles.ownedCount()},
        [=](Index i, Real& s) { s += f[i] * v[i]; }, Sum<Real>(pp));
    p += pp;
  }
  // A rigid body's share once (every rank moves the same body): rank 0's.
  if (!links_ || links_->rank() == 0)
    for (const RigidTarget& t : targets_) p += t.F[0] * t.V[0] + t.F[1] * t.V[1] + t.F[2] * t.V[2];
  return p;
}

template <class Exec>
Real ContactSystem::contactPower(const Contact& c, const NodeState& nodes,
                                 const ParticleState& particles) const {
  Real p = 0.0;
  for (int k = 0; k < c.n_sides; ++k) {
    const Side& sd = c.sides[k];
    SidePower f{sd.ids.cview(),
                sd.seg.cview(),
                c.seg.cview(),
                sd.force.cview(),
                sd.coord.cview(),
                sd.particles ? particles.velocity().cview() : nodes.velocity().cview(),
                nodes.velocity().cview(),
                {0, 0, 0},
                c.target >= 0 ? 1 : 0,
                kContactSlots};
    if (c.target >= 0)
      for (int a = 0; a < 3; ++a) f.rigid_v[a] = targets_[c.target].V[a];
    Real ps = 0.0;
    parallel_reduce<Exec>("ejecta::contact::side_power", Range{0, sd.ids.size()}, f, Sum<Real>(ps));
    p += ps;
  }
  return p;
}

template <class Exec>
Real ContactSystem::beginStep(NodeState& nodes, const ParticleState& particles, Real dt_avg,
                              Real dt, const Real gravity[3]) {
  for (Contact& c : contacts_) {
    for (int a = 0; a < 3; ++a) c.impulse[a] += c.force[a] * dt_avg;
    c.power_old = contactPower<Exec>(c, nodes, particles);
  }
  power_old_ = power<Exec>(nodes, particles);
  const Real work = advanceTargets(targets_, nodes, dt_avg, dt, gravity);
  return !links_ || links_->rank() == 0 ? work : 0.0;  // the bodies' work once over the ranks
}

template <class Exec>
void ContactSystem::endStep(const NodeState& nodes, const ParticleState& particles, Real dt_avg) {
  if (contacts_.empty()) return;
  // The contact forces of the pass did work F . (v^{n-1/2} + v^{n+1/2}) / 2 dt_avg on every
  // entity they act on; what the entities gained the contact springs and dampers lost.
  energy_ -= 0.5 * (power_old_ + power<Exec>(nodes, particles)) * dt_avg;
  for (Contact& c : contacts_)
    c.energy -= 0.5 * (c.power_old + contactPower<Exec>(c, nodes, particles)) * dt_avg;
}

void ContactSystem::clearForces(ParticleState& particles) {
  if (node_force_.size() > 0) node_force_.fill(0.0);
  if (particle_slaves_) particles.contactForce().fill(0.0);
  for (RigidTarget& t : targets_) t.F[0] = t.F[1] = t.F[2] = 0.0;
  for (Contact& c : contacts_) {
    for (int a = 0; a < 3; ++a) c.force[a] = c.moment[a] = 0.0;
    c.active = 0;
  }
}

std::vector<ContactReport> ContactSystem::reports() const {
  std::vector<ContactReport> out;
  for (const Contact& c : contacts_) {
    ContactReport r;
    r.name = c.def.name;
    for (int a = 0; a < 3; ++a) {
      r.force[a] = c.force[a];
      r.impulse[a] = c.impulse[a];
      r.moment[a] = c.moment[a];
      if (c.target >= 0) {
        r.velocity[a] = targets_[c.target].V[a];
        r.displacement[a] = targets_[c.target].D[a];
      }
    }
    r.active = c.active;
    r.max_penetration = c.max_penetration;
    r.builds = c.builds;
    r.punched = c.punched;
    r.energy = c.energy;
    out.push_back(r);
  }
  return out;
}

#define EJECTA_CONTACT_INSTANTIATE(Exec)                                                     \
  template Real ContactSystem::update<Exec>(NodeState&, ParticleState&, Real, Real);         \
  template Real ContactSystem::beginStep<Exec>(NodeState&, const ParticleState&, Real, Real, \
                                               const Real[3]);                               \
  template void ContactSystem::endStep<Exec>(const NodeState&, const ParticleState&, Real);
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_CONTACT_INSTANTIATE)

}  // namespace ejecta::contact
