/// \file
/// Contact surfaces from the mesh: outer faces of a part, their mean size.
#include "core/contact/surfaces.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "core/scene/symmetry.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::contact {

std::vector<Index> outerFaces(const HexMeshView& mesh, Index part) {
  std::map<std::array<GlobalId, 4>, std::pair<int, std::array<Index, 5>>> faces;
  for (Index e = 0; e < mesh.elements; ++e) {
    if ((mesh.part && mesh.part[e] != part) || (mesh.status && mesh.status[e] != fem::kAlive) ||
        (mesh.body && !mesh.body[e]))
      continue;
    for (const auto& f : kHexFaces) {
      const Index* q = &mesh.conn[8 * e];
      std::array<Index, 5> val{q[f[0]], q[f[1]], q[f[2]], q[f[3]], e};
      std::array<GlobalId, 4> key;
      for (int k = 0; k < 4; ++k) key[k] = mesh.node_id ? mesh.node_id[val[k]] : val[k];
      std::sort(key.begin(), key.end());
      auto [it, fresh] = faces.try_emplace(key, 1, val);
      if (!fresh) ++it->second.first;
    }
  }
  std::vector<Index> seg;
  const Real* x = mesh.x;
  for (const auto& [key, cv] : faces) {
    if (cv.first != 1) continue;
    std::array<Index, 5> q = cv.second;
    // Outward: the face normal (diagonal cross product) points away from the centroid.
    Real fc[3] = {0, 0, 0}, ec[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) fc[a] += 0.25 * x[3 * q[k] + a];
    for (int k = 0; k < 8; ++k)
      for (int a = 0; a < 3; ++a) ec[a] += 0.125 * x[3 * mesh.conn[8 * q[4] + k] + a];
    Real n[3];
    quadNormal(&x[3 * q[0]], &x[3 * q[1]], &x[3 * q[2]], &x[3 * q[3]], n);
    const Real out = n[0] * (fc[0] - ec[0]) + n[1] * (fc[1] - ec[1]) + n[2] * (fc[2] - ec[2]);
    if (out < 0.0) std::swap(q[1], q[3]);
    for (int k = 0; k < 4; ++k) seg.push_back(q[k]);
  }
  return seg;
}

std::vector<Index> outerFaces(const scene::Mesh& mesh, Index part, const std::uint8_t* body) {
  return outerFaces(HexMeshView{mesh.conn.data(), mesh.part.data(), nullptr, body,
                                mesh.elementCount(), mesh.x.data()},
                    part);
}

std::vector<Index> outerFaces(const HexState& hexes, const Real* x, Index part,
                              const std::uint8_t* body) {
  const auto conn = hostRead(hexes.connectivity());
  const auto part_of = hostRead(hexes.part());
  const auto status = hostRead(hexes.status());
  return outerFaces(HexMeshView{conn.data(), part_of.data(), status.data(), body, hexes.size(), x},
                    part);
}

std::vector<Index> facesOnDomainBoundary(const scene::Mesh& mesh, Index part,
                                         const std::vector<Index>& seg) {
  std::set<std::array<Index, 4>> foreign;
  for (Index e = 0; e < mesh.elementCount(); ++e) {
    if (mesh.part[e] == part) continue;
    for (const auto& f : kHexFaces) {
      std::array<Index, 4> key;
      for (int k = 0; k < 4; ++k) key[k] = mesh.conn[8 * e + f[k]];
      std::sort(key.begin(), key.end());
      foreign.insert(key);
    }
  }
  std::vector<Index> kept;
  for (std::size_t f = 0; f + 3 < seg.size(); f += 4) {
    std::array<Index, 4> key{seg[f], seg[f + 1], seg[f + 2], seg[f + 3]};
    std::sort(key.begin(), key.end());
    if (!foreign.count(key)) kept.insert(kept.end(), seg.begin() + f, seg.begin() + f + 4);
  }
  return kept;
}

std::vector<Index> facesFacing(const std::vector<Index>& seg, const Real* x,
                               const std::array<Real, 3>& n) {
  std::vector<Index> kept;
  for (std::size_t g = 0; g < seg.size() / 4; ++g) {
    const Index* q = &seg[4 * g];
    Real f[3];
    quadNormal(&x[3 * q[0]], &x[3 * q[1]], &x[3 * q[2]], &x[3 * q[3]], f);
    const Real len = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (len > 0.0 && (f[0] * n[0] + f[1] * n[1] + f[2] * n[2]) >= std::sqrt(0.5) * len)
      kept.insert(kept.end(), q, q + 4);
  }
  return kept;
}

/// Mean face size: the diagonal / sqrt 2 averaged over the faces (4 node ids each).
Real meanFaceSize(const scene::Mesh& mesh, const std::vector<Index>& seg) {
  const std::size_t n = seg.size() / 4;
  Real size = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    const Real* a = &mesh.x[3 * static_cast<std::size_t>(seg[4 * g])];
    const Real* b = &mesh.x[3 * static_cast<std::size_t>(seg[4 * g + 2])];
    size += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                      (a[2] - b[2]) * (a[2] - b[2])) /
            std::sqrt(2.0);
  }
  return n > 0 ? size / static_cast<Real>(n) : 0.0;
}

bool surfaceChanges(const scene::Scene& s, const scene::ContactDef& def) {
  const scene::Part& p = s.parts[def.surface];
  if (s.materials[p.material].isRigid()) return false;
  return p.erode_on_failure || p.erosion.on ||
         (p.conversion.on && def.faces != scene::ContactFaces::Plain);
}

std::vector<Index> masterFaces(const scene::Scene& s, const scene::ContactDef& def,
                               const std::uint8_t* plain) {
  const std::uint8_t* body = def.faces == scene::ContactFaces::Plain ? plain : nullptr;
  std::vector<Index> seg = scene::facesOffSymmetryPlanes(
      s.symmetry, outerFaces(s.mesh, def.surface, body), s.mesh.x.data());
  if (def.surface_normal) seg = facesFacing(seg, s.mesh.x.data(), *def.surface_normal);
  return seg;
}

}  // namespace ejecta::contact
