/// \file
/// [[symmetry]] planes: reading, and clipping the full model to the modelled side.
#include "core/scene/symmetry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/io/units.hpp"

namespace ejecta::scene {

namespace {

namespace d = units::dim;

/// Removes the elements on the far side of plane p and then the nodes no element uses; snaps
/// nodes within `tol` of the plane onto it. Throws (at the table) for an element across it.
void clipMesh(io::DeckTable& t, const SymmetryPlane& p, Real tol, Mesh& m, const Scene& s) {
  const Index ne = m.elementCount(), nn = m.nodeCount();
  const int a = p.axis;
  auto dist = [&](Index n) { return p.side * (m.x[3 * n + a] - p.at); };
  std::vector<char> keep(static_cast<std::size_t>(ne), 0);
  for (Index e = 0; e < ne; ++e) {
    Real lo = 1e300, hi = -1e300;
    for (int k = 0; k < 8; ++k) {
      const Real dn = dist(m.conn[8 * e + k]);
      lo = std::min(lo, dn);
      hi = std::max(hi, dn);
    }
    if (lo < -tol && hi > tol)
      t.errorHere("the plane " + std::string(1, char('x' + a)) + " = " + std::to_string(p.at) +
                  " m cuts element " + std::to_string(e) + " of part '" + s.parts[m.part[e]].name +
                  "': the mesh needs a node plane there");
    keep[static_cast<std::size_t>(e)] = hi > tol ? 1 : 0;
  }
  std::vector<Index> new_id(static_cast<std::size_t>(nn), -1);
  Mesh out;
  for (Index e = 0; e < ne; ++e) {
    if (!keep[static_cast<std::size_t>(e)]) continue;
    for (int k = 0; k < 8; ++k) {
      const Index n = m.conn[8 * e + k];
      if (new_id[static_cast<std::size_t>(n)] < 0) new_id[static_cast<std::size_t>(n)] = 0;
    }
    out.part.push_back(m.part[e]);
    if (!m.zone.empty()) out.zone.push_back(m.zone[static_cast<std::size_t>(e)]);
  }
  Index next = 0;
  for (Index n = 0; n < nn; ++n) {
    if (new_id[static_cast<std::size_t>(n)] < 0) continue;
    new_id[static_cast<std::size_t>(n)] = next++;
    for (int c = 0; c < 3; ++c) out.x.push_back(m.x[3 * n + c]);
    if (std::fabs(dist(n)) <= tol) out.x[3 * (next - 1) + a] = p.at;
  }
  for (Index e = 0; e < ne; ++e)
    if (keep[static_cast<std::size_t>(e)])
      for (int k = 0; k < 8; ++k)
        out.conn.push_back(new_id[static_cast<std::size_t>(m.conn[8 * e + k])]);
  m = std::move(out);
}

/// Removes the particles on the far side of plane p; a particle within `tol` of it is an error
/// (it would meet its own image at zero distance).
void clipParticles(io::DeckTable& t, const SymmetryPlane& p, Real tol, Particles& P) {
  std::vector<Index> kept;
  for (Index i = 0; i < P.size(); ++i) {
    const Real dn = p.side * (P.x[3 * i + p.axis] - p.at);
    if (std::fabs(dn) <= tol)
      t.errorHere("a particle of the [[particles]] lies on the plane " +
                  std::string(1, char('x' + p.axis)) + " = " + std::to_string(p.at) +
                  " m: shift the lattice by half a spacing");
    if (dn > 0.0) kept.push_back(i);
  }
  P = P.subset(kept);
}

/// True when the four nodes of a face lie on one symmetry plane (exactly: their normal
/// coordinate is the plane's and is held there).
bool faceOnSymmetryPlane(const std::vector<SymmetryPlane>& planes, const Real* x,
                         const Index* face) {
  for (const SymmetryPlane& p : planes) {
    bool on = true;
    for (int k = 0; k < 4; ++k) on &= x[3 * face[k] + p.axis] == p.at;
    if (on) return true;
  }
  return false;
}

}  // namespace

void readSymmetry(io::DeckTable& root, Scene& s) {
  // Round-off scale: 1e-9 of the model's extent.
  Real extent = 0.0;
  auto grow = [&](const std::vector<Real>& x) {
    for (int a = 0; a < 3; ++a) {
      Real lo = 1e300, hi = -1e300;
      for (std::size_t k = a; k < x.size(); k += 3)
        lo = std::min(lo, x[k]), hi = std::max(hi, x[k]);
      if (hi > lo) extent = std::max(extent, hi - lo);
    }
  };
  grow(s.mesh.x);
  grow(s.particles.x);
  const Real tol = 1e-9 * extent;
  for (auto& t : root.tableArray("symmetry")) {
    SymmetryPlane p;
    const std::string axis = t.choice("axis", {"x", "y", "z"});
    p.axis = axis[0] - 'x';
    p.at = t.quantity("at", d::Length, 0.0);
    p.side = t.choice("keep", {"+", "-"}, std::string("+")) == "+" ? 1.0 : -1.0;
    t.finish();
    for (const SymmetryPlane& q : s.symmetry)
      if (q.axis == p.axis) t.error("axis", "has a symmetry plane already (one per axis)");
    if (s.sph.periodic[p.axis]) t.error("axis", "is periodic ([sph] periodic): not both");
    clipMesh(t, p, tol, s.mesh, s);
    clipParticles(t, p, tol, s.particles);
    s.symmetry.push_back(p);
  }
}

std::vector<Index> facesOffSymmetryPlanes(const std::vector<SymmetryPlane>& planes,
                                          const std::vector<Index>& seg, const Real* x) {
  if (planes.empty()) return seg;
  std::vector<Index> kept;
  for (std::size_t f = 0; f + 3 < seg.size(); f += 4)
    if (!faceOnSymmetryPlane(planes, x, &seg[f])) kept.insert(kept.end(), &seg[f], &seg[f] + 4);
  return kept;
}

}  // namespace ejecta::scene
