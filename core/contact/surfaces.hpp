/// \file
/// Contact surfaces from the mesh: the outer quad faces of a part, and their mean size.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/fields/hex_state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::contact {

/// The hexahedra a surface is taken from: connectivity (8 per element), part per element (null:
/// every element is the part's), optional status (elements whose status is not alive are left
/// out; null: all alive) and the node positions that orient the faces.
struct HexMeshView {
  const Index* conn = nullptr;
  const Index* part = nullptr;
  const std::uint8_t* status = nullptr;
  /// Optional per-element flag: only elements with a non-zero flag form the body (null: all).
  const std::uint8_t* body = nullptr;
  Index elements = 0;
  const Real* x = nullptr;
  /// Optional per-node global id: the faces are ordered by their sorted global ids (a rank's
  /// piece then lists them in the one-rank order; null: by the node indices).
  const GlobalId* node_id = nullptr;
};

/// Faces of a hexahedron by local corner (any orientation: users orient them).
inline constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

/// The area-weighted normal (twice the area) of the quad a b c d: the cross product of its
/// diagonals (c - a) x (d - b).
inline void quadNormal(const Real* a, const Real* b, const Real* c, const Real* d, Real n[3]) {
  const Real d1[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const Real d2[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
  n[0] = d1[1] * d2[2] - d1[2] * d2[1];
  n[1] = d1[2] * d2[0] - d1[0] * d2[2];
  n[2] = d1[0] * d2[1] - d1[1] * d2[0];
}

/// Outer faces of a part's hexahedra (faces no other element of the part shares), 4 node ids
/// each, ordered so that the bilinear normal points out of the element; faces in the order of
/// their sorted node ids, or global ids with mesh.node_id (the same for any element order).
std::vector<Index> outerFaces(const HexMeshView& mesh, Index part);
std::vector<Index> outerFaces(const scene::Mesh& mesh, Index part,
                              const std::uint8_t* body = nullptr);
/// The same over the alive elements of the state at the current node positions.
std::vector<Index> outerFaces(const HexState& hexes, const Real* x, Index part,
                              const std::uint8_t* body = nullptr);

/// Drops from `seg` (4 node ids each) the faces that an element of another part than `part`
/// also has: an interface between two conforming parts (a charge in its bed) is inside the
/// domain, not on its boundary.
std::vector<Index> facesOnDomainBoundary(const scene::Mesh& mesh, Index part,
                                         const std::vector<Index>& seg);

/// Keeps the faces (4 node ids each) whose outward normal at positions x lies within 45 degrees
/// of the unit vector n.
std::vector<Index> facesFacing(const std::vector<Index>& seg, const Real* x,
                               const std::array<Real, 3>& n);

/// The master faces of contact `def` on the scene's mesh (4 node ids each): the outer faces of
/// its surface part (with faces = "plain", of the elements `plain` flags), less those on a
/// symmetry plane, and with surface_normal those facing it.
std::vector<Index> masterFaces(const scene::Scene& s, const scene::ContactDef& def,
                               const std::uint8_t* plain);

/// Whether the master faces of contact `def` can change during the run: a deformable surface
/// whose elements erode, or convert to SPH (a "plain" surface of a converting part does not:
/// its elements never convert).
bool surfaceChanges(const scene::Scene& s, const scene::ContactDef& def);

/// Mean face size: the diagonal / sqrt 2 averaged over the faces (4 node ids each).
Real meanFaceSize(const scene::Mesh& mesh, const std::vector<Index>& seg);

}  // namespace ejecta::contact
