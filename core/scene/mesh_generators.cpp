/// \file
/// Box and O-grid cylinder generators. Elements come out in structured (locality) order.
#include "core/scene/mesh_generators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ejecta::scene {

namespace {

/// The ni x nj x nk hexahedra of a structured block whose node (i, j, k) is id(i, j, k), in
/// i-fastest order, corners in the box order.
template <class Id>
void appendStructuredHexes(Mesh& mesh, Index ni, Index nj, Index nk, const Id& id, Index part) {
  for (Index k = 0; k < nk; ++k)
    for (Index j = 0; j < nj; ++j)
      for (Index i = 0; i < ni; ++i) {
        const Index c[8] = {
            id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
            id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        mesh.conn.insert(mesh.conn.end(), c, c + 8);
        mesh.part.push_back(part);
      }
}

}  // namespace

void appendBox(Mesh& mesh, const BoxSpec& s, Index part) {
  const Index base = mesh.nodeCount();
  const Index nx = s.cells[0], ny = s.cells[1], nz = s.cells[2];
  for (Index k = 0; k <= nz; ++k)
    for (Index j = 0; j <= ny; ++j)
      for (Index i = 0; i <= nx; ++i) {
        const Index ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          mesh.x.push_back(s.min[a] + (s.max[a] - s.min[a]) * Real(ijk[a]) / Real(s.cells[a]));
      }
  auto id = [&](Index i, Index j, Index k) { return base + i + (nx + 1) * (j + (ny + 1) * k); };
  appendStructuredHexes(mesh, nx, ny, nz, id, part);
}

// Layout per axial level: a square core of (2k+1)^2 nodes, k = max(1, radial/2), half-width
// a = R k / radial, then (radial - k) rings of 8k nodes blending the core perimeter to the
// circle, with equal angles on the circle. Node and element order: level by level, core first.
void appendCylinder(Mesh& mesh, const CylinderSpec& s, Index part) {
  const Index base = mesh.nodeCount();
  const Index k = s.radial / 2 > 0 ? s.radial / 2 : 1;
  const Index rings = s.radial - k;
  const Index side = 2 * k + 1;
  const Index per_perimeter = 8 * k;
  const Index per_level = side * side + rings * per_perimeter;
  const Real a = s.radius * Real(k) / Real(s.radial);

  auto coreId = [&](Index i, Index j) { return i + side * j; };
  // Perimeter index b -> core grid node, counter-clockwise from the corner (a, -a).
  auto perimeterNode = [&](Index b, Index& i, Index& j) {
    const Index n = 2 * k;
    if (b < n) {
      i = n;
      j = b;
    } else if (b < 2 * n) {
      i = n - (b - n);
      j = n;
    } else if (b < 3 * n) {
      i = 0;
      j = n - (b - 2 * n);
    } else {
      i = b - 3 * n;
      j = 0;
    }
  };
  auto emit = [&](Real u, Real v, Real w) {
    Real p[3];
    if (s.axis == 2) {
      p[0] = u;
      p[1] = v;
      p[2] = w;
    }  // (x, y, z) = (u, v, w)
    else if (s.axis == 0) {
      p[0] = w;
      p[1] = u;
      p[2] = v;
    }  // cyclic: keeps orientation
    else {
      p[0] = v;
      p[1] = w;
      p[2] = u;
    }
    for (int c = 0; c < 3; ++c) mesh.x.push_back(s.origin[c] + p[c]);
  };

  for (Index l = 0; l <= s.axial; ++l) {
    const Real w = s.length * Real(l) / Real(s.axial);
    for (Index j = 0; j < side; ++j)
      for (Index i = 0; i < side; ++i)
        emit(-a + a * Real(i) / Real(k), -a + a * Real(j) / Real(k), w);
    for (Index r = 1; r <= rings; ++r) {
      const Real f = Real(r) / Real(rings);
      for (Index b = 0; b < per_perimeter; ++b) {
        Index i = 0, j = 0;
        perimeterNode(b, i, j);
        const Real us = -a + a * Real(i) / Real(k), vs = -a + a * Real(j) / Real(k);
        const Real theta =
            -0.25 * std::numbers::pi + 2.0 * std::numbers::pi * Real(b) / Real(per_perimeter);
        const Real uc = s.radius * std::cos(theta), vc = s.radius * std::sin(theta);
        emit(us + f * (uc - us), vs + f * (vc - vs), w);
      }
    }
  }

  auto ringId = [&](Index r, Index b) {  // r = 0 is the core perimeter
    b %= per_perimeter;
    if (r == 0) {
      Index i = 0, j = 0;
      perimeterNode(b, i, j);
      return coreId(i, j);
    }
    return side * side + (r - 1) * per_perimeter + b;
  };
  for (Index l = 0; l < s.axial; ++l) {
    const Index lo = base + l * per_level, hi = lo + per_level;
    auto push = [&](const Index q[4]) {
      for (int c = 0; c < 4; ++c) mesh.conn.push_back(lo + q[c]);
      for (int c = 0; c < 4; ++c) mesh.conn.push_back(hi + q[c]);
      mesh.part.push_back(part);
    };
    for (Index j = 0; j < 2 * k; ++j)
      for (Index i = 0; i < 2 * k; ++i) {
        const Index q[4] = {coreId(i, j), coreId(i + 1, j), coreId(i + 1, j + 1), coreId(i, j + 1)};
        push(q);
      }
    for (Index r = 0; r < rings; ++r)
      for (Index b = 0; b < per_perimeter; ++b) {
        const Index q[4] = {ringId(r, b), ringId(r + 1, b), ringId(r + 1, b + 1), ringId(r, b + 1)};
        push(q);
      }
  }
}

void appendAnnulus(Mesh& mesh, const CylinderSpec& s, Index part) {
  const Index base = mesh.nodeCount();
  const Index nr = s.radial, nz = s.axial;
  const Real dr = (s.radius - s.inner_radius) / Real(nr);
  const Real r_mid = 0.5 * (s.radius + s.inner_radius);
  const Index nt =
      std::max<Index>(8, static_cast<Index>(std::lround(2.0 * std::numbers::pi * r_mid / dr)));
  // Axis frame: a is the axis, (b, c) the section, right-handed.
  const int a = s.axis, b = (s.axis + 1) % 3, c = (s.axis + 2) % 3;
  for (Index k = 0; k <= nz; ++k)
    for (Index j = 0; j < nt; ++j)
      for (Index i = 0; i <= nr; ++i) {
        const Real r = s.inner_radius + dr * Real(i);
        const Real t = 2.0 * std::numbers::pi * Real(j) / Real(nt);
        Real x[3];
        x[a] = s.origin[a] + s.length * Real(k) / Real(nz);
        x[b] = s.origin[b] + r * std::cos(t);
        x[c] = s.origin[c] + r * std::sin(t);
        mesh.x.insert(mesh.x.end(), x, x + 3);
      }
  auto id = [&](Index i, Index j, Index k) { return base + i + (nr + 1) * ((j % nt) + nt * k); };
  // Counter-clockwise in the section (radial, then tangential) for a positive volume.
  appendStructuredHexes(mesh, nr, nt, nz, id, part);
}

}  // namespace ejecta::scene
