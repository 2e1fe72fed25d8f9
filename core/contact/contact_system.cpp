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
#include "core/scene/symmetry.hpp"
#include "kernels/contact/force_gather.hpp"

namespace ejecta::contact {

namespace {

/// Nodal force arrays are allocated on first use (3 per node).
void needNodeForces(Array<Real>& node_force, Index nodes) {
  if (node_force.size() == 0) node_force = Array<Real>("ejecta::contact::node_force", 3 * nodes);
}

}  // namespace

void ContactSystem::setup(const scene::Scene& s, const NodeState& nodes,
                          const ParticleState& particles, const std::vector<Real>& target_mass) {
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
  for (const scene::ContactDef& def : s.contacts) addContact(s, def, nodes, particles);
  ties_.setup(s);
  if (ties_.size() > 0) needNodeForces(node_force_, nodes.size());
  probes_.setup(s, particles);
}

Real ContactSystem::fillParticleSide(Side& sd, const scene::ContactDef& def,
                                     const ParticleState& particles) {
  sd.particles = true;
  std::vector<Index> ids;
  const auto status = hostRead(particles.status());
  for (const ParticleGroup& g : particles.groups())
    if (std::find(def.particle_parts.begin(), def.particle_parts.end(), g.part) !=
        def.particle_parts.end())
      for (Index i = g.range.begin; i < g.range.end; ++i)
        if (status[i] != kParticleBonded) ids.push_back(i);  // bonded: their nodes
  assignFromHost<Index>(sd.ids, ids);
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
  sd.seg.resize(sd.ids.size(), -1);
  sd.force.resize(3 * sd.ids.size(), 0.0);
  sd.coord.resize(2 * sd.ids.size(), 0.0);
  sd.penetration.resize(sd.ids.size(), 0.0);
  sd.stiffness.resize(sd.ids.size(), 0.0);
}

void ContactSystem::addContact(const scene::Scene& s, const scene::ContactDef& def_in,
                               const NodeState& nodes, const ParticleState& particles) {
  scene::ContactDef def = def_in;
  const Real t_born = adoptConvertingParts(s, def);
  Contact c;
  c.def = def;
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
  std::vector<Index> seg =
      scene::facesOffSymmetryPlanes(s.symmetry, outerFaces(s.mesh, def.surface), s.mesh.x.data());
  if (def.surface_normal) seg = facesFacing(seg, s.mesh.x.data(), *def.surface_normal);
  if (seg.empty())
    throw io::DeckError(s.deck_path + ":1:1: error: contact '" + def.name + "': no face of part '" +
                        s.parts[def.surface].name +
                        "' faces along surface_normal (within 45 degrees)");
  assignFromHost<Index>(c.seg, seg);
  setMasterNodes(c);
  // Slaves: FEM nodes of the node sets (union), particles of the parts.
  Real t_max = 0.0;
  if (!def.node_sets.empty()) {
    std::vector<Index> ids;
    for (Index ns : def.node_sets)
      ids.insert(ids.end(), s.node_sets[ns].nodes.begin(), s.node_sets[ns].nodes.end());
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    Side& sd = c.sides[c.n_sides++];
    assignFromHost<Index>(sd.ids, ids);
    sd.thickness =
        Array<Real>("ejecta::contact::slave_thickness", sd.ids.size(), def.node_thickness);
    t_max = std::max(t_max, def.node_thickness);
    needNodeForces(node_force_, nodes.size());
  }
  if (!def.particle_parts.empty()) {
    t_max = std::max({t_max, t_born, fillParticleSide(c.sides[c.n_sides++], def, particles)});
    particle_slaves_ = true;
    if (particle_force_.size() == 0)
      particle_force_ = Array<Real>("ejecta::contact::particle_force", 3 * particles.size());
  }
  for (int k = 0; k < c.n_sides; ++k) sizeSlaveRecords(c.sides[k]);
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

namespace {

/// Box of every segment, inflated by the reach and at least by half the segment's size (a
/// slave stays a candidate down to the depth at which it is dropped,
/// kernels/contact/penalty.hpp); lo, hi: the boxes' bounds; returns the largest box extent.
Real segmentBoxes(const Array<Index>& seg_array, const Array<Real>& x_array, Real reach,
                  Array<Real>& box_array, Real lo[3], Real hi[3]) {
  const Index nseg = seg_array.size() / 4;
  const auto seg = hostRead(seg_array);
  const auto x = hostRead(x_array);
  box_array.resize(6 * nseg);
  auto box = hostEdit(box_array);
  Real cell = 0.0;
  for (int a = 0; a < 3; ++a) lo[a] = 1e300, hi[a] = -1e300;
  for (Index g = 0; g < nseg; ++g) {
    Real* b = &box[6 * g];
    for (int a = 0; a < 3; ++a) {
      b[a] = 1e300;
      b[3 + a] = -1e300;
    }
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) {
        const Real v = x[3 * seg[4 * g + k] + a];
        b[a] = std::min(b[a], v);
        b[3 + a] = std::max(b[3 + a], v);
      }
    const Real pad = std::max(reach, 0.5 * std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]}));
    for (int a = 0; a < 3; ++a) {
      b[a] -= pad;
      b[3 + a] += pad;
      lo[a] = std::min(lo[a], b[a]);
      hi[a] = std::max(hi[a], b[3 + a]);
      cell = std::max(cell, b[3 + a] - b[a]);
    }
  }
  return cell;
}

}  // namespace

void ContactSystem::binSegments(Contact& c, const Real lo[3], const Real hi[3], Real cell) {
  // Cells as large as the largest inflated box: a segment touches at most 8. Enlarged while
  // the grid would hold more than 4 cells per segment.
  const Index nseg = c.seg.size() / 4;
  auto cellsFor = [&](Real h) {
    double n = 1.0;
    for (int a = 0; a < 3; ++a) n *= std::floor((hi[a] - lo[a]) / h) + 1.0;
    return n;
  };
  while (cellsFor(cell) > 4.0 * double(nseg) + 64.0) cell *= 1.5;
  SegmentGrid& G = c.grid;
  G.cell = cell;
  Index ncell = 1;
  for (int a = 0; a < 3; ++a) {
    G.origin[a] = lo[a];
    G.dims[a] = static_cast<Index>(std::floor((hi[a] - lo[a]) / cell)) + 1;
    ncell *= G.dims[a];
  }
  const auto box = hostRead(c.box);
  // f(cell) for every cell segment g's box touches.
  auto forCells = [&](Index g, auto&& f) {
    Index r0[3], r1[3];
    const Real* b = &box[6 * g];
    for (int a = 0; a < 3; ++a) {
      r0[a] = std::clamp(static_cast<Index>(std::floor((b[a] - lo[a]) / cell)), Index(0),
                         G.dims[a] - 1);
      r1[a] = std::clamp(static_cast<Index>(std::floor((b[3 + a] - lo[a]) / cell)), Index(0),
                         G.dims[a] - 1);
    }
    for (Index k = r0[2]; k <= r1[2]; ++k)
      for (Index j = r0[1]; j <= r1[1]; ++j)
        for (Index i = r0[0]; i <= r1[0]; ++i) f((k * G.dims[1] + j) * G.dims[0] + i);
  };
  std::vector<Index> start(static_cast<std::size_t>(ncell) + 1, 0);
  for (Index g = 0; g < nseg; ++g) forCells(g, [&](Index q) { ++start[q + 1]; });
  for (Index q = 0; q < ncell; ++q) start[q + 1] += start[q];
  std::vector<Index> items(static_cast<std::size_t>(start[ncell]));
  std::vector<Index> fill(start.begin(), start.begin() + ncell);
  for (Index g = 0; g < nseg; ++g) forCells(g, [&](Index q) { items[fill[q]++] = g; });
  assignFromHost<Index>(c.grid_start, start);
  assignFromHost<Index>(c.grid_items, items);
  G.start = c.grid_start.cview();
  G.items = c.grid_items.cview();
}

template <class Exec>
void ContactSystem::findCandidates(const Contact& c, Side& sd, const NodeState& nodes,
                                   const ParticleState& particles) {
  const Index n = sd.ids.size();
  SurfaceView m;
  m.seg = c.seg.cview();
  m.x = nodes.position().cview();
  m.box = c.box.cview();
  CandidateQuery cq{c.grid, m, slaveViews(sd, nodes, particles)};
  sd.count.resize(n);
  sd.offset.resize(n + 1);
  parallel_for<Exec>("ejecta::contact::count_candidates", Range{0, n},
                     CountCandidates{cq, sd.count.view()});
  const auto count = sd.count.cview();
  const auto offset = sd.offset.view();
  const Index total = parallel_scan<Exec, Index>("ejecta::contact::candidate_offsets", Range{0, n},
                                                 [=](Index q, Index& acc, bool final) {
                                                   if (final) offset[q] = acc;
                                                   acc += count[q];
                                                 });
  hostEdit(sd.offset)[n] = total;
  if (sd.list.size() < total) sd.list.resize(total);
  parallel_for<Exec>("ejecta::contact::fill_candidates", Range{0, n},
                     FillCandidates{cq, sd.offset.cview(), sd.list.view()});
  sd.x_build.resize(3 * n);
  recordPositions<Exec>(sd.particles ? particles.position() : nodes.position(), sd.ids, sd.x_build);
}

template <class Exec>
void ContactSystem::search(Contact& c, const NodeState& nodes, const ParticleState& particles) {
  Real lo[3], hi[3];
  const Real cell = segmentBoxes(c.seg, nodes.position(), c.reach, c.box, lo, hi);
  binSegments(c, lo, hi, cell);
  for (int k = 0; k < c.n_sides; ++k) findCandidates<Exec>(c, c.sides[k], nodes, particles);
  c.master_x_build.resize(3 * c.master_nodes.size());
  recordPositions<Exec>(nodes.position(), c.master_nodes, c.master_x_build);
  ++c.builds;
}

template <class Exec>
void ContactSystem::recordPositions(const Array<Real>& x_array, const Array<Index>& ids_array,
                                    Array<Real>& x_build) {
  const auto x = x_array.cview();
  const auto ids = ids_array.cview();
  const auto xb = x_build.view();
  parallel_for<Exec>("ejecta::contact::positions_at_build", Range{0, ids.size()}, [=](Index q) {
    for (int a = 0; a < 3; ++a) xb[3 * q + a] = x[3 * ids[q] + a];
  });
}

template <class Exec>
bool ContactSystem::stale(const Contact& c, const NodeState& nodes,
                          const ParticleState& particles) const {
  auto maxMove = [](const Array<Real>& x_build, View<const Real> x, View<const Index> ids) {
    const auto xb = x_build.cview();
    Real worst = 0.0;
    parallel_reduce<Exec>(
        "ejecta::contact::staleness", Range{0, ids.size()},
        [=](Index q, Real& m) {
          Real d2 = 0.0;
          for (int a = 0; a < 3; ++a) {
            const Real d = x[3 * ids[q] + a] - xb[3 * q + a];
            d2 += d * d;
          }
          if (d2 > m) m = d2;
        },
        Max<Real>(worst));
    return std::sqrt(worst);
  };
  const Real master = maxMove(c.master_x_build, nodes.position().cview(), c.master_nodes.cview());
  for (int k = 0; k < c.n_sides; ++k) {
    const Side& sd = c.sides[k];
    const auto x = sd.particles ? particles.position().cview() : nodes.position().cview();
    if (maxMove(sd.x_build, x, sd.ids.cview()) + master >= c.skin) return true;
  }
  return false;
}

template <class Exec>
Real ContactSystem::update(const NodeState& nodes, const ParticleState& particles, Real dt_est) {
  if (node_force_.size() > 0) node_force_.fill(0.0);
  if (particle_force_.size() > 0) particle_force_.fill(0.0);
  for (RigidTarget& t : targets_) t.F[0] = t.F[1] = t.F[2] = 0.0;
  limiting_.clear();
  Real dt_limit = std::numeric_limits<Real>::infinity();
  for (Contact& c : contacts_) {
    for (int a = 0; a < 3; ++a) c.force[a] = 0.0;
    c.active = 0;
    if (c.seg.size() == 0) {  // every face eroded: nothing to touch
      for (int k = 0; k < c.n_sides; ++k) c.sides[k].seg.fill(-1);
      continue;
    }
    if (stale_ || stale<Exec>(c, nodes, particles)) search<Exec>(c, nodes, particles);
    if (!c.gather_indexed) indexGather(c, nodes.size());
    SurfaceView m;
    m.seg = c.seg.cview();
    m.x = nodes.position().cview();
    m.v = nodes.velocity().cview();
    m.mass = nodes.mass().cview();
    m.box = c.box.cview();
    PenaltyParams p{};
    p.dt = dt_est;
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
                     sd.stiffness.view()};
      ValLoc<Real> best{std::numeric_limits<Real>::max(), -1};
      parallel_reduce<Exec>("ejecta::contact::penalty", Range{0, sd.ids.size()}, f,
                            MinLoc<Real>(best));
      if (best.loc >= 0 && best.val < dt_limit) {
        dt_limit = best.val;
        const Index slave = hostRead(sd.ids)[best.loc];
        limiting_ = std::string(sd.particles ? "particle " : "node ") +
                    std::to_string(sd.particles ? hostRead(particles.globalId())[slave] : slave) +
                    " in contact '" + c.def.name + "'";
      }
      applyForces<Exec>(c, sd, target);
    }
  }
  ties_.addForces(nodes, dt_est, node_force_, dt_limit, limiting_);
  stale_ = false;
  return dt_limit;
}

template <class Exec>
void ContactSystem::applyForces(Contact& c, Side& sd, RigidTarget* target) {
  const Index n = sd.ids.size();
  PassTotals t;
  parallel_reduce<Exec>("ejecta::contact::pass_totals", Range{0, n},
                        SumPassTotals{sd.seg.cview(), sd.force.cview(), sd.penetration.cview()},
                        PassTotalsReducer{t});
  c.active += t.active;
  c.punched += t.punched;
  c.max_penetration = std::max(c.max_penetration, t.max_penetration);
  for (int a = 0; a < 3; ++a) c.force[a] -= t.force[a];
  if (target)
    for (int a = 0; a < 3; ++a) target->F[a] -= t.force[a];
  const bool gather = !target && c.master_nodes.size() > 0;
  parallel_for<Exec>(
      "ejecta::contact::slave_forces", Range{0, n},
      ApplySlaveForces{sd.ids.cview(), sd.seg.cview(),
                       gather && !sd.particles ? sd.on_master.cview() : View<const std::uint8_t>{},
                       sd.force.cview(),
                       sd.particles ? particle_force_.view() : node_force_.view()});
  if (!gather) return;
  // Slaves by segment: count, scan, fill, sort each bucket.
  const Index nseg = c.seg.size() / 4;
  sd.bucket_offset.resize(nseg + 1);
  sd.bucket_cursor.resize(nseg);
  sd.bucket_cursor.fill(0);
  parallel_for<Exec>("ejecta::contact::count_by_segment", Range{0, n},
                     CountSlavesBySegment{sd.seg.cview(), sd.bucket_cursor.view()});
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
  parallel_for<Exec>(
      "ejecta::contact::fill_by_segment", Range{0, n},
      FillSlavesBySegment{sd.seg.cview(), sd.bucket_cursor.view(), sd.bucket.view()});
  parallel_for<Exec>("ejecta::contact::sort_buckets", Range{0, nseg},
                     SortBucket{sd.bucket_offset.cview(), sd.bucket.view()});
  parallel_for<Exec>(
      "ejecta::contact::gather_master_forces", Range{0, c.master_nodes.size()},
      GatherMasterForces{c.master_nodes.cview(), c.face_offset.cview(), c.face.cview(),
                         sd.bucket_offset.cview(), sd.bucket.cview(),
                         sd.particles ? View<const Index>{} : sd.self_slot.cview(), sd.seg.cview(),
                         sd.force.cview(), sd.coord.cview(), node_force_.view()});
}

template <class Exec>
Real ContactSystem::power(const NodeState& nodes, const ParticleState& particles) const {
  Real p = 0.0;
  if (node_force_.size() > 0) {
    const auto f = node_force_.cview();
    const auto v = nodes.velocity().cview();
    parallel_reduce<Exec>(
        "ejecta::contact::node_power", Range{0, f.size()},
        [=](Index i, Real& s) { s += f[i] * v[i]; }, Sum<Real>(p));
  }
  if (particle_force_.size() > 0) {
    const auto f = particle_force_.cview();
    const auto v = particles.velocity().cview();
    Real pp = 0.0;
    parallel_reduce<Exec>(
        "ejecta::contact::particle_power", Range{0, f.size()},
        [=](Index i, Real& s) { s += f[i] * v[i]; }, Sum<Real>(pp));
    p += pp;
  }
  for (const RigidTarget& t : targets_) p += t.F[0] * t.V[0] + t.F[1] * t.V[1] + t.F[2] * t.V[2];
  return p;
}

template <class Exec>
Real ContactSystem::beginStep(NodeState& nodes, const ParticleState& particles, Real dt_avg,
                              Real dt, const Real gravity[3]) {
  for (Contact& c : contacts_)
    for (int a = 0; a < 3; ++a) c.impulse[a] += c.force[a] * dt_avg;
  power_old_ = power<Exec>(nodes, particles);
  return advanceTargets(targets_, nodes, dt_avg, dt, gravity);
}

template <class Exec>
void ContactSystem::endStep(const NodeState& nodes, const ParticleState& particles, Real dt_avg) {
  if (contacts_.empty()) return;
  // The contact forces of the pass did work F . (v^{n-1/2} + v^{n+1/2}) / 2 dt_avg on every
  // entity they act on; what the entities gained the contact springs and dampers lost.
  energy_ -= 0.5 * (power_old_ + power<Exec>(nodes, particles)) * dt_avg;
}

void ContactSystem::clearForces() {
  if (node_force_.size() > 0) node_force_.fill(0.0);
  if (particle_force_.size() > 0) particle_force_.fill(0.0);
  for (RigidTarget& t : targets_) t.F[0] = t.F[1] = t.F[2] = 0.0;
  for (Contact& c : contacts_) {
    for (int a = 0; a < 3; ++a) c.force[a] = 0.0;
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
      if (c.target >= 0) {
        r.velocity[a] = targets_[c.target].V[a];
        r.displacement[a] = targets_[c.target].D[a];
      }
    }
    r.active = c.active;
    r.max_penetration = c.max_penetration;
    r.builds = c.builds;
    r.punched = c.punched;
    out.push_back(r);
  }
  return out;
}

#define EJECTA_CONTACT_INSTANTIATE(Exec)                                                     \
  template Real ContactSystem::update<Exec>(const NodeState&, const ParticleState&, Real);   \
  template Real ContactSystem::beginStep<Exec>(NodeState&, const ParticleState&, Real, Real, \
                                               const Real[3]);                               \
  template void ContactSystem::endStep<Exec>(const NodeState&, const ParticleState&, Real);
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_CONTACT_INSTANTIATE)

}  // namespace ejecta::contact
