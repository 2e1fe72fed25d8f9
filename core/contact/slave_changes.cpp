/// \file
/// How contacts follow a changing model: master surfaces rebuilt when elements erode or
/// convert, particle slaves handed on by converting parts, slave lists rebuilt after births.
#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>
#include <string>

#include "core/contact/contact_system.hpp"
#include "core/contact/surfaces.hpp"
#include "core/scene/symmetry.hpp"
#include "kernels/contact/force_gather.hpp"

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

void ContactSystem::indexGather(Contact& c, Index node_count) {
  const auto master = hostRead(c.master_nodes);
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

void ContactSystem::elementsEroded(const HexState& hexes, const NodeState& nodes) {
  using Key = std::array<Index, 4>;
  auto keyOf = [](const Index* q) {
    Key k{q[0], q[1], q[2], q[3]};
    std::sort(k.begin(), k.end());
    return k;
  };
  for (Contact& c : contacts_) {
    if (c.target >= 0) continue;  // rigid surfaces do not erode
    const auto x = hostRead(nodes.position());
    std::vector<Index> now = scene::facesOffSymmetryPlanes(
        planes_, outerFaces(hexes, x.data(), c.def.surface, body(c.def)), x.data());
    if (c.def.surface_normal) now = facesFacing(now, x.data(), *c.def.surface_normal);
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
    if (same) continue;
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
}

template <class OldSlot>
void ContactSystem::carrySlaveRecords(const Side& from, Side& to, OldSlot old_slot) {
  const auto ids = hostRead(to.ids);
  const auto seg = hostRead(from.seg);
  const auto pen = hostRead(from.penetration), stiff = hostRead(from.stiffness);
  const auto force = hostRead(from.force), coord = hostRead(from.coord);
  auto to_seg = hostEdit(to.seg);
  auto to_pen = hostEdit(to.penetration), to_stiff = hostEdit(to.stiffness);
  auto to_force = hostEdit(to.force), to_coord = hostEdit(to.coord);
  constexpr Index K = kContactSlots;
  for (Index q = 0; q < to.ids.size(); ++q) {
    const Index old = old_slot(ids[q]);
    if (old < 0) continue;  // newborn, or not a slave before
    for (Index j = 0; j < K; ++j) {
      to_stiff[K * q + j] = stiff[K * old + j];
      to_seg[K * q + j] = seg[K * old + j];
      to_pen[K * q + j] = pen[K * old + j];
      for (int a = 0; a < 3; ++a) to_force[3 * (K * q + j) + a] = force[3 * (K * old + j) + a];
      for (int a = 0; a < 2; ++a) to_coord[2 * (K * q + j) + a] = coord[2 * (K * old + j) + a];
    }
  }
}

void ContactSystem::particlesChanged(const ParticleState& particles,
                                     const std::vector<Index>& order, Index old_count) {
  if (particle_slaves_) {
    Array<Real> fresh("ejecta::contact::particle_force", 3 * particles.size());
    {
      auto f = hostEdit(fresh);
      const auto old = hostRead(particle_force_);
      for (Index i = 0; i < particles.size(); ++i)
        if (order[i] < old_count)
          for (int a = 0; a < 3; ++a) f[3 * i + a] = old[3 * order[i] + a];
    }
    particle_force_ = std::move(fresh);
  }
  for (Contact& c : contacts_)
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      if (!sd.particles) continue;
      std::vector<Index> slot_of_old(static_cast<std::size_t>(old_count), -1);
      {
        const auto ids = hostRead(sd.ids);
        for (Index q = 0; q < sd.ids.size(); ++q) slot_of_old[ids[q]] = q;
      }
      Side fresh;
      fillParticleSide(fresh, c.def, particles);
      sizeSlaveRecords(fresh);
      carrySlaveRecords(sd, fresh, [&](Index i) {
        return order[i] < old_count ? slot_of_old[order[i]] : Index(-1);
      });
      sd = std::move(fresh);
    }
  stale_ = true;  // new candidate lists (and x_build) at the next pass
  probes_.invalidate();
}

}  // namespace ejecta::contact
