/// \file
/// How contacts follow a changing model: master surfaces rebuilt when elements erode or
/// convert, particle slaves handed on by converting parts, slave lists rebuilt after births.
#include <algorithm>
#include <array>
#include <map>

#include "core/contact/contact_system.hpp"
#include "core/contact/surfaces.hpp"
#include "core/scene/symmetry.hpp"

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
  Real t_born = 0.0;
  for (Index p : convertingSlaveParts(s, def)) {
    if (std::find(def.particle_parts.begin(), def.particle_parts.end(), p) ==
        def.particle_parts.end())
      def.particle_parts.push_back(p);
    const Real q = static_cast<Real>(s.parts[p].conversion.nq);
    for (Index e = 0; e < s.mesh.elementCount(); ++e) {
      if (s.mesh.part[e] != p) continue;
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
  c.master_nodes.assign(c.seg.data(), c.seg.data() + c.seg.size());
  std::sort(c.master_nodes.begin(), c.master_nodes.end());
  c.master_nodes.erase(std::unique(c.master_nodes.begin(), c.master_nodes.end()),
                       c.master_nodes.end());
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
    std::vector<Index> now = scene::facesOffSymmetryPlanes(
        planes_, outerFaces(hexes, nodes.position().data(), c.def.surface),
        nodes.position().data());
    if (c.def.surface_normal)
      now = facesFacing(now, nodes.position().data(), *c.def.surface_normal);
    const Index n_old = c.seg.size() / 4, n_new = static_cast<Index>(now.size() / 4);
    std::map<Key, Index> old_index;
    for (Index g = 0; g < n_old; ++g) old_index.emplace(keyOf(&c.seg[4 * g]), g);
    std::vector<Index> new_of_old(static_cast<std::size_t>(n_old), -1);
    Array<Index> seg("ejecta::contact::segments", 4 * n_new);
    for (Index g = 0; g < n_new; ++g) {
      const auto it = old_index.find(keyOf(&now[4 * g]));
      const Index* src = it != old_index.end() ? &c.seg[4 * it->second] : &now[4 * g];
      if (it != old_index.end()) new_of_old[it->second] = g;
      for (int k = 0; k < 4; ++k) seg[4 * g + k] = src[k];
    }
    const bool same = n_new == n_old && std::all_of(new_of_old.begin(), new_of_old.end(),
                                                    [](Index g) { return g >= 0; });
    if (same) continue;
    c.seg = std::move(seg);
    setMasterNodes(c);
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      for (Index q = 0; q < sd.ids.size(); ++q) {
        const Index g = sd.seg[q];
        if (g < 0) continue;
        sd.seg[q] = new_of_old[g];
        if (sd.seg[q] < 0) sd.stiffness[q] = 0.0;  // its face eroded: a new touch-down
      }
    }
    stale_ = true;
  }
}

void ContactSystem::particlesChanged(const ParticleState& particles,
                                     const std::vector<Index>& order, Index old_count) {
  if (particle_slaves_) {
    Array<Real> f("ejecta::contact::particle_force", 3 * particles.size());
    for (Index i = 0; i < particles.size(); ++i)
      if (order[i] < old_count)
        for (int a = 0; a < 3; ++a) f[3 * i + a] = particle_force_[3 * order[i] + a];
    particle_force_ = std::move(f);
  }
  for (Contact& c : contacts_)
    for (int k = 0; k < c.n_sides; ++k) {
      Side& sd = c.sides[k];
      if (!sd.particles) continue;
      std::vector<Index> slot_of_old(static_cast<std::size_t>(old_count), -1);
      for (Index q = 0; q < sd.ids.size(); ++q) slot_of_old[sd.ids[q]] = q;
      Side fresh;
      fillParticleSide(fresh, c.def, particles);
      sizeSlaveRecords(fresh);
      const Index n = fresh.ids.size();
      for (Index q = 0; q < n; ++q) {
        const Index i = fresh.ids[q];
        const Index old = order[i] < old_count ? slot_of_old[order[i]] : -1;
        if (old < 0) continue;  // newborn, or not a slave before
        fresh.seg[q] = sd.seg[old];
        fresh.penetration[q] = sd.penetration[old];
        fresh.stiffness[q] = sd.stiffness[old];
        for (int a = 0; a < 3; ++a) fresh.force[3 * q + a] = sd.force[3 * old + a];
        for (int a = 0; a < 2; ++a) fresh.coord[2 * q + a] = sd.coord[2 * old + a];
      }
      sd = std::move(fresh);
    }
  stale_ = true;  // new candidate lists (and x_build) at the next pass
  probes_.invalidate();
}

}  // namespace ejecta::contact
