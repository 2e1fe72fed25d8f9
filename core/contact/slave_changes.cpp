/// \file
/// How contacts follow a changing model: master surfaces rebuilt when elements erode or
/// convert, particle slaves handed on by converting parts, slave lists rebuilt after births.
#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "core/contact/contact_system.hpp"
#include "core/contact/surfaces.hpp"
#include "core/scene/element_roles.hpp"
#include "core/scene/symmetry.hpp"
#include "kernels/contact/force_gather.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::contact {

namespace {

/// Converting parts whose nodes are among the contact's node-set slaves: their particles will
/// be particle slaves of the contact (an element that converts hands its slave role on).
std::vector<Index> convertingSlaveParts(const scene::Scene& s, const scene::ContactDef& def) {
  std::vector<char> slave(static_cast<std::size_t>(s.mesh.nodeCount()), 0);
  for (Index ns : def.node_sets)
    for (Index n : s.node_sets[ns].nodes) slave[n] = 1;
  std::vector<Index> parts;
  for (Index e = 0; e < s.mesh.elementCount(); ++e) {
    const Index p = s.mesh.part[e];
    if (!s.parts[p].conversion.on || std::find(parts.begin(), parts.end(), p) != parts.end())
      continue;
    for (int k = 0; k < 8; ++k)
      if (slave[s.mesh.conn[8 * e + k]]) {
        parts.push_back(p);
        break;
      }
  }
  return parts;
}

}  // namespace

Real ContactSystem::adoptConvertingParts(const scene::Scene& s, scene::ContactDef& def) {
  for (Index p : convertingSlaveParts(s, def))
    if (std::find(def.particle_parts.begin(), def.particle_parts.end(), p) ==
        def.particle_parts.end())
      def.particle_parts.push_back(p);
  // The thickest particle any element of these parts can give birth to. Only elements that
  // convert count: a tagged bed's plain elements never do, and at the rim of a 10 m bed they
  // are 2 m long (the full-scale deck's search reach was 2.75 m, every slave a candidate of
  // every plate face).
  const std::vector<scene::ElementRole> roles = scene::elementRoles(s);
  Real t_born = 0.0;
  for (Index p : def.particle_parts) {
    if (!s.parts[p].conversion.on) continue;
    const Real q = static_cast<Real>(s.parts[p].conversion.nq);
    for (Index e = 0; e < s.mesh.elementCount(); ++e) {
      const scene::ElementRole r = roles[static_cast<std::size_t>(e)];
      if (s.mesh.part[e] != p ||
          (r != scene::ElementRole::Uncoupled && r != scene::ElementRole::Adaptable))
        continue;
      Real lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
      for (int k = 0; k < 8; ++k)
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], s.mesh.x[3 * s.mesh.conn[8 * e + k] + a]);
          hi[a] = std::max(hi[a], s.mesh.x[3 * s.mesh.conn[8 * e + k] + a]);
        }
      t_born = std::max(t_born, def.particle_thickness *
                                    std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) / q);
    }
  }
  return t_born;
}

void ContactSystem::setMasterNodes(Contact& c) {
  const auto seg = hostRead(c.seg);
  std::vector<Index> nodes(seg.begin(), seg.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  assignFromHost<Index>(c.master_nodes, nodes);
  // Faces per master node (counting sort by node: increasing segment within a node).
  auto slot = [&](Index n) {
    return static_cast<Index>(std::lower_bound(nodes.begin(), nodes.end(), n) - nodes.begin());
  };
  std::vector<Index> offset(nodes.size() + 1, 0), face(seg.size());
  for (Index k = 0; k < seg.size(); ++k) ++offset[slot(seg[k]) + 1];
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    if (offset[m + 1] > kMaxNodeFaces)
      throw std::runtime_error(
          "contact '" + c.def.name + "': master node " + std::to_string(nodes[m]) + " lies on " +
          std::to_string(offset[m + 1]) + " faces (at most " + std::to_string(kMaxNodeFaces) + ")");
    offset[m + 1] += offset[m];
  }
  std::vector<Index> fill(offset.begin(), offset.end() - 1);
  for (Index k = 0; k < seg.size(); ++k) face[fill[slot(seg[k])]++] = k;
  assignFromHost<Index>(c.face_offset, offset);
  assignFromHost<Index>(c.face, face);
  c.gather_indexed = false;
}

void ContactSystem::indexGather(Contact& c, const NodeState& nodes) const {
  const auto master = hostRead(c.master_nodes);
  const Index node_count = nodes.size();
  // Master nodes ascend in local index: the owned ones (below the owned count) come first.
  c.owned_masters = static_cast<Index>(
      std::lower_bound(master.begin(), master.end(), nodes.ownedCount()) - master.begin());
  if (links_) {
    const auto seg = hostRead(c.seg);
    c.seg_ranks.assign(static_cast<std::size_t>(seg.size()), -1);
    for (Index g = 0; g < seg.size() / 4; ++g) {
      int* r = &c.seg_ranks[static_cast<std::size_t>(4 * g)];
      int k = 0;
      for (int v = 0; v < 4; ++v) {
        const int owner = links_->nodeOwner(seg[4 * g + v]);
        if (owner != links_->rank() && std::find(r, r + k, owner) == r + k) r[k++] = owner;
      }
    }
  }
  for (int k = 0; k < c.n_sides; ++k) {
    Side& sd = c.sides[k];
    if (sd.particles) continue;  // particles are never master nodes
    std::vector<Index> slave_of(static_cast<std::size_t>(node_count), -1);
    const auto ids = hostRead(sd.ids);
    for (Index q = 0; q < ids.size(); ++q) slave_of[ids[q]] = q;
    sd.self_slot.resize(master.size());
    sd.on_master.resize(ids.size());
    auto self = hostEdit(sd.self_slot);
    auto on = hostEdit(sd.on_master);
    std::fill(on.begin(), on.end(), std::uint8_t(0));
    for (Index m = 0; m < master.size(); ++m) {
      self[m] = slave_of[master[m]];
      if (self[m] >= 0) on[self[m]] = 1;
    }
  }
  c.gather_indexed = true;
}

void ContactSystem::setKeys(Side& sd, const ParticleState& particles) const {
  const auto ids = hostRead(sd.ids);
  sd.key.resize(ids.size());
  auto key = hostEdit(sd.key);
  if (sd.particles) {
    const auto gid = hostRead(particles.globalId());
    for (Index q = 0; q < ids.size(); ++q) key[q] = gid[ids[q]];
  } else {
    for (Index q = 0; q < ids.size(); ++q) key[q] = links_ ? links_->nodeId(ids[q]) : ids[q];
  }
  sd.slot_key = Array<GlobalId>("ejecta::contact::slot_key");  // from the keys, next pass
}

std::vector<Index> ContactSystem::keptFaces(const Contact& c, std::vector<Index> faces,
                                            const Real* x) const {
  faces = scene::facesOffSymmetryPlanes(planes_, faces, x);
  if (c.def.surface_normal) faces = facesFacing(faces, x, *c.def.surface_normal);
  return faces;
}

void ContactSystem::elementsEroded(const HexState& hexes, const NodeState& nodes) {
  if (links_) return surfacesOnRanks(hexes, nodes);
  const auto status = hostRead(hexes.status());
  for (Contact& c : contacts_) {
    if (c.target >= 0) continue;  // rigid surfaces do not erode
    // As on ranks, a surface is taken anew only when one of its own elements left it (a plate
    // whose bed converts keeps its faces).
    if (!noteSurface(c.model, status.data())) continue;
    const auto x = hostRead(nodes.position());
    replaceSegments(
        c, keptFaces(c, outerFaces(hexes, x.data(), c.def.surface, body(c.def)), x.data()));
  }
}

void ContactSystem::watchSurface(Contact& c, const scene::Mesh& mesh) const {
  // Its segments were just taken from the scene's mesh, every element alive.
  const std::uint8_t* in = body(c.def);
  ModelSurface& m = c.model;
  for (Index e = 0; e < mesh.elementCount(); ++e)
    if (mesh.part[e] == c.def.surface && (!in || in[e])) m.elements.push_back(e);
  m.alive.assign(m.elements.size(), 1);
}

bool ContactSystem::noteSurface(ModelSurface& m, const std::uint8_t* status) {
  bool changed = false;
  for (std::size_t k = 0; k < m.elements.size(); ++k) {
    const std::uint8_t now = status[m.elements[k]] == fem::kAlive;
    changed |= now != m.alive[k];
    m.alive[k] = now;
  }
  return changed;
}

void ContactSystem::surfacesRestored(const HexState& hexes) {
  if (links_) return;  // (ranks: restoredOnRanks)
  const auto status = hostRead(hexes.status());
  for (Contact& c : contacts_) noteSurface(c.model, status.data());
}

void ContactSystem::surfacesOnRanks(const HexState& hexes, const NodeState& nodes) {
  // This rank's owned elements that left a changing surface since the last call, as pairs
  // (contact, place in its model surface).
  std::vector<Real> gone;
  {
    const auto gid = hostRead(hexes.globalId());
    const auto status = hostRead(hexes.status());
    for (std::size_t i = 0; i < contacts_.size(); ++i) {
      ModelSurface& m = contacts_[i].model;
      if (m.ids.empty()) continue;
      if (!m.owned_found) {
        for (Index e = 0; e < hexes.ownedCount(); ++e)
          if (const auto it = std::lower_bound(m.ids.begin(), m.ids.end(), gid[e]);
              it != m.ids.end() && *it == gid[e])
            m.owned.emplace_back(e, static_cast<Index>(it - m.ids.begin()));
        m.owned_found = true;
      }
      for (const auto& [e, k] : m.owned)
        if (status[e] != fem::kAlive && m.status[k] == fem::kAlive)
          gone.insert(gone.end(), {static_cast<Real>(i), static_cast<Real>(k)});
    }
  }
  Real any = gone.empty() ? 0.0 : 1.0;
  links_->maxInPlace(&any, 1);
  if (!(any > 0.0)) return;
  const std::vector<Real> all = links_->allGather(gone);
  std::vector<char> changed(contacts_.size(), 0);
  for (std::size_t at = 0; at + 1 < all.size(); at += 2) {
    const std::size_t i = static_cast<std::size_t>(all[at]);
    contacts_[i].model.status[static_cast<std::size_t>(all[at + 1])] = fem::kEroded;
    changed[i] = 1;
  }
  const auto x = hostRead(nodes.position());
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    if (!changed[i]) continue;
    Contact& c = contacts_[i];
    const ModelSurface& m = c.model;
    const HexMeshView view{
        m.conn.data(), nullptr,          m.status.data(), nullptr, static_cast<Index>(m.ids.size()),
        x.data(),      links_->nodeIds()};
    replaceSegments(c, keptFaces(c, outerFaces(view, c.def.surface), x.data()));
  }
}

void ContactSystem::replaceSegments(Contact& c, const std::vector<Index>& now) {
  using Key = std::array<Index, 4>;
  auto keyOf = [](const Index* q) {
    Key k{q[0], q[1], q[2], q[3]};
    std::sort(k.begin(), k.end());
    return k;
  };
  const Index n_old = c.seg.size() / 4, n_new = static_cast<Index>(now.size() / 4);
  std::vector<Index> seg(now.size());
  std::vector<Index> new_of_old(static_cast<std::size_t>(n_old), -1);
  {
    const auto old_seg = hostRead(c.seg);
    std::map<Key, Index> old_index;
    for (Index g = 0; g < n_old; ++g) old_index.emplace(keyOf(&old_seg[4 * g]), g);
    for (Index g = 0; g < n_new; ++g) {
      const auto it = old_index.find(keyOf(&now[4 * g]));
      const Index* src = it != old_index.end() ? &old_seg[4 * it->second] : &now[4 * g];
      if (it != old_index.end()) new_of_old[it->second] = g;
      for (int k = 0; k < 4; ++k) seg[4 * g + k] = src[k];
    }
  }
  const bool same = n_new == n_old && std::all_of(new_of_old.begin(), new_of_old.end(),
                                                  [](Index g) { return g >= 0; });
  if (same) return;
  assignFromHost<Index>(c.seg, seg);
  setMasterNodes(c);
  for (int k = 0; k < c.n_sides; ++k) {
    Side& sd = c.sides[k];
    auto slave_seg = hostEdit(sd.seg);
    auto stiffness = hostEdit(sd.stiffness);
    for (Index q = 0; q < sd.ids.size(); ++q) {
      // The springs whose faces stay, renumbered and kept in order from the first slot; one
      // whose face eroded is gone (a new touch-down).
      Index* slot = &slave_seg[kContactSlots * q];
      Real* held_k = &stiffness[kContactSlots * q];
      if (slot[0] < 0) continue;  // no spring (or punched through)
      int kept = 0;
      for (int j = 0; j < kContactSlots; ++j)
        if (slot[j] >= 0 && new_of_old[slot[j]] >= 0)
          slot[kept] = new_of_old[slot[j]], held_k[kept] = held_k[j], ++kept;
      for (int j = kept; j < kContactSlots; ++j) slot[j] = -1, held_k[j] = 0.0;
    }
  }
  stale_ = true;
}

namespace {

/// Values a slot's held spring takes in a flat record: segment, force (3), natural coordinates
/// (2), penetration, stiffness.
constexpr int kSlotValues = 9;

}  // namespace

void ContactSystem::particlesChanged(const ParticleState& particles) {
  constexpr Index K = kContactSlots;
  std::size_t side_at = 0;  // this side's records in a passenger's
  for (Contact& c : contacts_)
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      if (!sd.particles) continue;
      std::unordered_map<GlobalId, Index> old_slot;
      {
        const auto key = hostRead(sd.key);
        old_slot.reserve(static_cast<std::size_t>(key.size()));
        for (Index q = 0; q < key.size(); ++q) old_slot.emplace(key[q], q);
      }
      Side fresh;
      fillParticleSide(fresh, c.def, particles);
      sizeSlaveRecords(fresh);
      {
        const auto key = hostRead(fresh.key);
        const auto seg = hostRead(sd.seg);
        const auto pen = hostRead(sd.penetration);
        const auto stiff = hostRead(sd.stiffness), force = hostRead(sd.force);
        const auto coord = hostRead(sd.coord), rest = hostRead(sd.rest);
        auto to_seg = hostEdit(fresh.seg);
        auto to_pen = hostEdit(fresh.penetration);
        auto to_stiff = hostEdit(fresh.stiffness), to_force = hostEdit(fresh.force);
        auto to_coord = hostEdit(fresh.coord), to_rest = hostEdit(fresh.rest);
        for (Index q = 0; q < fresh.ids.size(); ++q) {
          Index* s_seg = &to_seg[K * q];
          Real *s_pen = &to_pen[K * q], *s_stiff = &to_stiff[K * q];
          Real *s_force = &to_force[3 * K * q], *s_coord = &to_coord[2 * K * q];
          Real* s_rest = &to_rest[K * q];
          if (const auto it = old_slot.find(key[q]); it != old_slot.end()) {
            const Index old = it->second;
            for (Index j = 0; j < K; ++j) {
              s_seg[j] = seg[K * old + j], s_pen[j] = pen[K * old + j];
              s_stiff[j] = stiff[K * old + j], s_rest[j] = rest[K * old + j];
              for (int a = 0; a < 3; ++a) s_force[3 * j + a] = force[3 * (K * old + j) + a];
              for (int a = 0; a < 2; ++a) s_coord[2 * j + a] = coord[2 * (K * old + j) + a];
            }
          } else if (const auto at = arrived_at_.find(key[q]); at != arrived_at_.end()) {
            const Real* r = &arrived_[at->second + side_at];
            for (Index j = 0; j < K; ++j, r += kSlotValues) {
              s_seg[j] = static_cast<Index>(r[0]);
              for (int a = 0; a < 3; ++a) s_force[3 * j + a] = r[1 + a];
              for (int a = 0; a < 2; ++a) s_coord[2 * j + a] = r[4 + a];
              s_pen[j] = r[6], s_stiff[j] = r[7], s_rest[j] = r[8];
            }
          }  // else newborn, or not a slave before
        }
      }
      sd = std::move(fresh);
      side_at += static_cast<std::size_t>(K * kSlotValues);
    }
  arrived_at_.clear();
  arrived_.clear();
  stale_ = true;  // new candidate lists (and x_build) at the next pass
  probes_.invalidate();
}

int ContactSystem::passengerStride() const {
  int sides = 0;
  for (const Contact& c : contacts_)
    for (int k = 0; k < c.n_sides; ++k) sides += c.sides[k].particles ? 1 : 0;
  return sides * static_cast<int>(kContactSlots) * kSlotValues;
}

void ContactSystem::packPassengers(const std::vector<Index>& ids, std::vector<Real>& out) const {
  constexpr Index K = kContactSlots;
  const std::size_t stride = static_cast<std::size_t>(passengerStride());
  const std::size_t first = out.size();
  out.resize(first + stride * ids.size(), 0.0);
  std::size_t side_at = 0;
  for (const Contact& c : contacts_)
    for (int k = 0; k < c.n_sides; ++k) {
      const Side& sd = c.sides[k];
      if (!sd.particles) continue;
      const auto sid = hostRead(sd.ids);
      std::unordered_map<Index, Index> slot_of;
      for (Index q = 0; q < sid.size(); ++q) slot_of.emplace(sid[q], q);
      const auto seg = hostRead(sd.seg);
      const auto pen = hostRead(sd.penetration);
      const auto stiff = hostRead(sd.stiffness), force = hostRead(sd.force);
      const auto coord = hostRead(sd.coord), rest = hostRead(sd.rest);
      for (std::size_t i = 0; i < ids.size(); ++i) {
        Real* r = &out[first + stride * i + side_at];
        const auto it = slot_of.find(ids[i]);
        for (Index j = 0; j < K; ++j, r += kSlotValues) {
          if (it == slot_of.end()) {
            r[0] = -1.0;  // not a slave of this side: no spring
            continue;
          }
          const Index e = K * it->second + j;
          r[0] = static_cast<Real>(seg[e]);
          for (int a = 0; a < 3; ++a) r[1 + a] = force[3 * e + a];
          for (int a = 0; a < 2; ++a) r[4 + a] = coord[2 * e + a];
          r[6] = pen[e], r[7] = stiff[e], r[8] = rest[e];
        }
      }
      side_at += static_cast<std::size_t>(K * kSlotValues);
    }
}

void ContactSystem::passengersArrived(const std::vector<GlobalId>& gids,
                                      const std::vector<Real>& in) {
  const std::size_t stride = static_cast<std::size_t>(passengerStride());
  for (std::size_t i = 0; i < gids.size(); ++i) {
    arrived_at_[gids[i]] = arrived_.size();
    arrived_.insert(arrived_.end(), in.begin() + static_cast<std::ptrdiff_t>(stride * i),
                    in.begin() + static_cast<std::ptrdiff_t>(stride * (i + 1)));
  }
}

}  // namespace ejecta::contact
