/// \file
/// Node-to-surface penalty contact (the LS-DYNA *CONTACT_AUTOMATIC_NODES_TO_SURFACE analogue
/// with SOFT = 1-like stiffness): slaves are points (FEM nodes, SPH particles, dead nodes) with a
/// contact thickness; masters are bilinear quad segments. Per slave: candidates from a bucket
/// grid (count -> scan -> fill), the closest segment, the penetration, and the force
///   F_n = k p + c dp/dt   (p = thickness - signed distance; applied while p > 0),
///   k = s m* / dt^2,  c = 2 zeta sqrt(k m*),  zeta = VDC / 100,
/// with m* the slave mass against a rigid master and the reduced mass against a deformable one.
/// F_n may turn negative while a strongly damped slave leaves the surface: that pull is what
/// takes the restitution to zero at critical damping (e = exp(-pi zeta / sqrt(1 - zeta^2))).
/// Each slave writes only its own record: results do not depend on the thread count.
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/parallel_types.hpp"
#include "backends/view.hpp"

namespace ejecta::contact {

/// Closest point of p on the bilinear quad X (corners counter-clockwise seen from outside):
/// natural coordinates, the point, the unit outward normal there, and the signed distance of p
/// along it. inside: the unclamped projection lies within the segment (with a 1 % margin so a
/// slave over a shared edge is caught by both neighbours).
struct QuadPoint {
  Real xi = 0, eta = 0;
  Real c[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  Real s = 0;
  Real size = 0;  ///< sqrt of the segment's area (from the Jacobian at the point)
  bool inside = false;
  bool clamped = false;  ///< the unclamped projection lies outside [-1, 1]^2
};

EJ_INLINE void quadShape(Real xi, Real eta, Real N[4]) {
  N[0] = 0.25 * (1 - xi) * (1 - eta);
  N[1] = 0.25 * (1 + xi) * (1 - eta);
  N[2] = 0.25 * (1 + xi) * (1 + eta);
  N[3] = 0.25 * (1 - xi) * (1 + eta);
}

EJ_INLINE QuadPoint closestPoint(const Real X[4][3], const Real p[3]) {
  QuadPoint q;
  Real xi = 0.0, eta = 0.0;
  Real tx[3], ty[3];
  // Gauss-Newton on |x(xi, eta) - p|^2; exact in one step for a parallelogram, a few steps
  // for a warped face (the loop stops once converged).
  for (int it = 0; it < 8; ++it) {
    Real N[4], x[3];
    quadShape(xi, eta, N);
    for (int a = 0; a < 3; ++a) {
      x[a] = N[0] * X[0][a] + N[1] * X[1][a] + N[2] * X[2][a] + N[3] * X[3][a];
      tx[a] = 0.25 * ((1 - eta) * (X[1][a] - X[0][a]) + (1 + eta) * (X[2][a] - X[3][a]));
      ty[a] = 0.25 * ((1 - xi) * (X[3][a] - X[0][a]) + (1 + xi) * (X[2][a] - X[1][a]));
    }
    const Real r[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
    const Real a11 = tx[0] * tx[0] + tx[1] * tx[1] + tx[2] * tx[2];
    const Real a22 = ty[0] * ty[0] + ty[1] * ty[1] + ty[2] * ty[2];
    const Real a12 = tx[0] * ty[0] + tx[1] * ty[1] + tx[2] * ty[2];
    const Real b1 = tx[0] * r[0] + tx[1] * r[1] + tx[2] * r[2];
    const Real b2 = ty[0] * r[0] + ty[1] * r[1] + ty[2] * r[2];
    const Real det = a11 * a22 - a12 * a12;
    if (!(det > 0.0)) return q;  // degenerate segment: never inside
    const Real dxi = (a22 * b1 - a12 * b2) / det, deta = (a11 * b2 - a12 * b1) / det;
    xi += dxi;
    eta += deta;
    if (std::fabs(dxi) + std::fabs(deta) < 1e-12) break;
  }
  constexpr Real kMargin = 1.01;
  q.inside = std::fabs(xi) <= kMargin && std::fabs(eta) <= kMargin;
  q.clamped = std::fabs(xi) > 1.0 || std::fabs(eta) > 1.0;
  q.xi = xi < -1.0 ? -1.0 : (xi > 1.0 ? 1.0 : xi);
  q.eta = eta < -1.0 ? -1.0 : (eta > 1.0 ? 1.0 : eta);
  Real N[4];
  quadShape(q.xi, q.eta, N);
  for (int a = 0; a < 3; ++a) {
    q.c[a] = N[0] * X[0][a] + N[1] * X[1][a] + N[2] * X[2][a] + N[3] * X[3][a];
    tx[a] = 0.25 * ((1 - q.eta) * (X[1][a] - X[0][a]) + (1 + q.eta) * (X[2][a] - X[3][a]));
    ty[a] = 0.25 * ((1 - q.xi) * (X[3][a] - X[0][a]) + (1 + q.xi) * (X[2][a] - X[1][a]));
  }
  Real n[3] = {tx[1] * ty[2] - tx[2] * ty[1], tx[2] * ty[0] - tx[0] * ty[2],
               tx[0] * ty[1] - tx[1] * ty[0]};
  const Real len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int a = 0; a < 3; ++a) q.n[a] = n[a] / len;
  q.size = 2.0 * std::sqrt(len);
  q.s = (p[0] - q.c[0]) * q.n[0] + (p[1] - q.c[1]) * q.n[1] + (p[2] - q.c[2]) * q.n[2];
  // At the closest point the offset p - c lies along the normal. Where it does not (the
  // iteration did not converge on a badly warped face, whose natural coordinates can still
  // land in range for a point far beside it), the point does not project onto the face: s
  // would be a distance along a normal the point is nowhere near.
  if (q.inside) {
    Real t2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Real d = p[a] - q.c[a] - q.s * q.n[a];
      t2 += d * d;
    }
    if (t2 > 0.0025 * q.size * q.size) q.inside = false;
  }
  return q;
}

/// Master surface: 4 node ids per segment into the master node arrays.
struct SurfaceView {
  View<const Index> seg;
  View<const Real> x, v;  ///< master node positions and velocities (3 per node)
  View<const Real> mass;  ///< master nodal masses (unused against a rigid master)
  View<const Real> box;   ///< per segment: min[3], max[3] at the last search, inflated
  EJ_INLINE void corners(Index s, Real X[4][3]) const {
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) X[k][a] = x[3 * seg[4 * s + k] + a];
  }
};

/// Uniform bucket grid of segments: each segment listed in every cell its inflated box touches.
struct SegmentGrid {
  Real origin[3];
  Real cell;
  Real inv_cell;  ///< 1 / cell
  Index dims[3];
  View<const Index> start, items;
  /// The cell coordinate of x along axis a (not clamped): the binning and the query both take
  /// this one monotone function, so a point inside a segment's box lies in one of its cells.
  EJ_INLINE Real coord(Real x, int a) const { return std::floor((x - origin[a]) * inv_cell); }
  EJ_INLINE Index cellOf(const Real* p) const {
    Index c[3];
    for (int a = 0; a < 3; ++a) {
      const Real f = coord(p[a], a);
      if (!(f >= 0.0) || f >= static_cast<Real>(dims[a])) return -1;
      c[a] = static_cast<Index>(f);
    }
    return (c[2] * dims[1] + c[1]) * dims[0] + c[0];
  }
};

/// Slaves of one kind: ids into the point arrays (node or particle indices).
struct SlaveViews {
  View<const Index> ids;
  View<const Real> x, v, mass;
  View<const Real> thickness;  ///< per slave (indexed like ids)
};

/// Candidate segments of slave k: those whose inflated box contains the slave.
struct CandidateQuery {
  SegmentGrid grid;
  SurfaceView m;
  SlaveViews s;
  template <class Visit>
  EJ_INLINE void forEach(Index k, Visit&& visit) const {
    const Real* p = &s.x[3 * s.ids[k]];
    const Index c = grid.cellOf(p);
    if (c < 0) return;
    for (Index t = grid.start[c]; t < grid.start[c + 1]; ++t) {
      const Index g = grid.items[t];
      const Real* b = &m.box[6 * g];
      if (p[0] >= b[0] && p[1] >= b[1] && p[2] >= b[2] && p[0] <= b[3] && p[1] <= b[4] &&
          p[2] <= b[5])
        visit(g);
    }
  }
};

struct CountCandidates {
  CandidateQuery q;
  View<Index> count;
  EJ_HD void operator()(Index k) const {
    Index n = 0;
    q.forEach(k, [&](Index) { ++n; });
    count[k] = n;
  }
};

struct FillCandidates {
  CandidateQuery q;
  View<const Index> offset;
  View<Index> list;
  EJ_HD void operator()(Index k) const {
    Index o = offset[k];
    q.forEach(k, [&](Index g) { list[o++] = g; });
  }
};

/// PenaltyForce::seg of a slave that was in contact at the last pass and is now deeper behind
/// that face than half a segment: it punched through (counted by the host).
inline constexpr Index kPunchedThrough = -2;

/// Contact springs one slave may hold at once, one per face, on faces that share no node with
/// a nearer one: the two walls of a crevice, a floor and an overhang's free edge, the faces of
/// a pocket. Records are kContactSlots per slave (slot j of slave k at kContactSlots k + j),
/// nearest first.
inline constexpr int kContactSlots = 3;

/// Where a slave meets one segment: the closest point of the segment itself, in its interior or
/// on its boundary (edges and corners), as natural coordinates; the signed distance d (interior:
/// along the normal, negative behind; boundary: |p - c|, from the front side only) and the unit
/// direction the force pushes the slave in. The distance is continuous as the slave crosses the
/// boundary of the segment's footprint: at the crossing the interior point is on the edge and
/// p - c is along the normal. Taking interior points only (with a margin) made it jump there,
/// for example when a slave slid in under an overhang's free edge close to the overhang's plane:
/// the spring appeared compressed to almost the full thickness, 90 J at once on the 2 mm land
/// mine bed (docs/theory/contact.md).
struct SegmentTouch {
  Index g = -1;
  Real d = 0, xi = 0, eta = 0, size = 0;
  Real n[3] = {0, 0, 1};
};

/// False when the slave is behind the segment's plane and beside it, or the segment is
/// degenerate. With edges false (a slave of zero thickness, which never penetrates a rounded
/// edge) the boundary is not used: the unclamped projection must lie within the segment's 1 %
/// margin and d = s at the clamped point, as before D-58. FEM nodes of conforming meshes sit
/// on the edges and corners of the faces they strike, where roundoff can put them just outside
/// both neighbours (an eroding impact's energy ratio went to 1.04 without the margin).
EJ_INLINE bool touchSegment(const Real X[4][3], const Real p[3], bool edges, SegmentTouch& t) {
  const QuadPoint q = closestPoint(X, p);
  if (!(q.size > 0.0)) return false;
  t.size = q.size;
  // Inside the outline, or (without edges) within the 1 % margin: s at the clamped point.
  if (q.inside && (!q.clamped || !edges)) {
    t.d = q.s, t.xi = q.xi, t.eta = q.eta;
    for (int a = 0; a < 3; ++a) t.n[a] = q.n[a];
    return true;
  }
  if (!edges) return false;
  // The nearest point of the four straight edges (a corner where the edge parameter clamps).
  Real best2 = -1.0, tau = 0.0;
  int edge = 0;
  for (int e = 0; e < 4; ++e) {
    const Real* A = X[e];
    const Real* B = X[(e + 1) % 4];
    Real ab[3], ap[3];
    for (int a = 0; a < 3; ++a) ab[a] = B[a] - A[a], ap[a] = p[a] - A[a];
    const Real L2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    Real u = L2 > 0.0 ? (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / L2 : 0.0;
    u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    Real r2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Real r = ap[a] - u * ab[a];
      r2 += r * r;
    }
    if (best2 < 0.0 || r2 < best2) best2 = r2, tau = u, edge = e;
  }
  const Real x2 = 2.0 * tau;
  t.xi = edge == 0 ? -1.0 + x2 : (edge == 1 ? 1.0 : (edge == 2 ? 1.0 - x2 : -1.0));
  t.eta = edge == 0 ? -1.0 : (edge == 1 ? -1.0 + x2 : (edge == 2 ? 1.0 : 1.0 - x2));
  Real r[3];
  const Real* A = X[edge];
  const Real* B = X[(edge + 1) % 4];
  for (int a = 0; a < 3; ++a) r[a] = p[a] - (A[a] + tau * (B[a] - A[a]));
  if (r[0] * q.n[0] + r[1] * q.n[1] + r[2] * q.n[2] < 0.0) return false;  // behind, beside
  const Real len = std::sqrt(best2);
  t.d = len;
  for (int a = 0; a < 3; ++a) t.n[a] = len > 0.0 ? r[a] / len : q.n[a];
  return true;
}

struct PenaltyParams {
  Real dt;           ///< the step the force will act over (stiffness k = s m* / dt^2)
  Real dt_last;      ///< the step that brought the state here (x^{n-1} = x^n - v^{n-1/2} dt_last)
  Real scale;        ///< s
  Real zeta;         ///< damping, fraction of critical
  Real mu_s, mu_d;   ///< Coulomb friction: static, dynamic
  Real decay;        ///< exponential decay coefficient (s/m): mu = mu_d + (mu_s-mu_d) e^{-dc v}
  Real dt_factor;    ///< step limit beta t / (|v_n| (1 + 1/sqrt(s))); 0: no limit
  int rigid_master;  ///< 1: the master is a rigid body (m* = slave mass)
  Real master_v[3];  ///< the rigid body's velocity (rigid_master only)
};

/// Per slave: up to kContactSlots springs, each with the force on the slave, the segment and
/// natural coordinates that take the reaction (seg < 0: slot unused), the penetration and its
/// held stiffness; and the step limit the slave asks for. A spring's stiffness is set when it
/// touches down and held until it leaves, also while it moves on to a face that shares a node
/// with its last one: a spring that softened while the step grew back during the rebound would
/// return less energy than it stored (restitution 0.64 instead of 1 in a bounce at 100 m/s).
///
/// Faces: the candidates' touches sorted by |d| (ties: candidate order); a face that shares a
/// node with a nearer chosen one is the same surface and is passed over (a slave over the edge
/// between two faces of a flat or gently folded surface has one spring, which moves from face
/// to face with a continuous penetration); one that shares none gets its own spring. With a
/// single spring on the nearest face, a slave squeezed in a crevice switched walls whenever the
/// other wall became nearer, and each switch found the spring more compressed than anything
/// had compressed it (71 J at one switch on the 2 mm land mine bed). A spring on a face that
/// neither held one at the last pass nor shares a node with one that did is a touch-down: no
/// deeper than touchDownDepth (so from in front, for a slave with a thickness) and approaching.
/// Without that, a slave held on one side of a thin sliver got a second spring from the far
/// side's face, which it lay a millimetre behind (580 J at once).
struct PenaltyForce {
  SurfaceView m;
  SlaveViews s;
  View<const Index> offset, count, list;
  PenaltyParams p;
  View<Index> seg;         ///< kContactSlots per slave
  View<Real> force;        ///< 3 per slot
  View<Real> coord;        ///< 2 per slot: xi, eta
  View<Real> penetration;  ///< per slot (the last pass's: a spring's move compares with it)
  View<Real> stiffness;    ///< per slot: the held stiffness (0: no spring)
  View<Real> rest;         ///< per slot: the spring's rest depth (the penetration it pushes from)

  static constexpr int kNearest = 8;  ///< touches kept per slave, nearest first

  /// The deepest penetration a spring may touch down with (see the candidate loop).
  EJ_INLINE Real touchDownDepth(Real size, Real t) const {
    const Real quarter = 0.25 * size;
    return p.dt_factor > 0.0 && t > 0.0 && t < quarter ? t : quarter;
  }

  /// The penetration slave k had in face g at the last pass, from the positions one step back
  /// (x - v dt_last, slave and master nodes alike); 0 where it was not in front of the face
  /// then. A new spring pushes from there: what the slave came in by during the last step is
  /// what compressed it. Without that, a slave that lay within its thickness of a face with no
  /// spring (it had been moving away, or came round the face's edge) touched down with the whole
  /// depth as a compressed spring it never compressed (a soil particle of the 1.6 mm land mine
  /// bed, 0.86 of its thickness in at once: 790 J from nowhere, a quarter of the model's energy).
  /// The initial state (dt_last = 0) has no step behind it: a slave placed within its
  /// thickness is pushed out from its whole depth, as before.
  EJ_INLINE Real restDepth(Index g, Index k, Real t, Real pen) const {
    if (!(p.dt_last > 0.0)) return 0.0;
    Real X[4][3], x[3];
    previousGeometry(g, k, X, x);
    SegmentTouch q;
    // Behind the face's plane and beside it a step ago (the slave came round its edge): no
    // compression came from in front, so the spring starts relaxed.
    if (!touchSegment(X, x, t > 0.0, q)) return pen;
    const Real before = t - q.d;
    return before > 0.0 ? (before < pen ? before : pen) : 0.0;
  }

  /// Face g's corners and slave k's position one step back: x - v dt_last (a rigid master's
  /// nodes by the body's velocity).
  EJ_INLINE void previousGeometry(Index g, Index k, Real X[4][3], Real x[3]) const {
    for (int c = 0; c < 4; ++c) {
      const Index node = m.seg[4 * g + c];
      for (int a = 0; a < 3; ++a)
        X[c][a] =
            m.x[3 * node + a] - (p.rigid_master ? p.master_v[a] : m.v[3 * node + a]) * p.dt_last;
    }
    const Index id = s.ids[k];
    for (int a = 0; a < 3; ++a) x[a] = s.x[3 * id + a] - s.v[3 * id + a] * p.dt_last;
  }

  /// The rest depth of a spring that moves on to face q from a neighbour (they share a node).
  /// The spring measures the least distance over the surface's faces (rounded edges), which
  /// changes only with the motion while the faces it is taken over are the ones it could take:
  /// q a step ago (slave and face moved back by v dt_last) was no deeper than the spring's
  /// penetration then (pen_was, on the old face), else the old face would not have held it. So
  /// where q finds that, the move changes nothing and the spring keeps its rest depth. Where q
  /// was deeper then, it had been passed over (a face a slave not in contact may not touch down
  /// on: deeper than its thickness), and the excess was never compressed by anything: the rest
  /// depth takes it up. A soil particle of the 1.6 mm land mine bed sat 0.01 mm behind a plain
  /// face for many steps with no spring (deeper than its 0.18 mm thickness); when it touched the
  /// neighbour's edge, the face took the spring over at 1.07 t and threw it out at 9 km/s
  /// (178 J at 83 us). Where q was not a touch at all a step ago (the slave was behind its plane
  /// and beside it: the face swung round it), the spring starts relaxed on it.
  EJ_INLINE Real movedRest(Index k, Real pen_was, Real rest_was, Real t,
                           const SegmentTouch& q) const {
    if (!(p.dt_last > 0.0)) return rest_was;
    Real X[4][3], x[3];
    previousGeometry(q.g, k, X, x);
    SegmentTouch before;
    if (!touchSegment(X, x, t > 0.0, before)) return t - q.d;
    const Real excess = (t - before.d) - pen_was;  // round-off between coplanar faces: none
    return excess > 1e-9 * q.size ? rest_was + excess : rest_was;
  }

  EJ_INLINE bool shareNode(Index g, Index h) const {
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (m.seg[4 * g + a] == m.seg[4 * h + b]) return true;
    return false;
  }

  EJ_HD void operator()(Index k, ValLoc<Real>& dt_min) const {
    const Index base = kContactSlots * k;
    Index old_seg[kContactSlots];
    Real old_k[kContactSlots], old_rest[kContactSlots], old_pen[kContactSlots];
    for (int j = 0; j < kContactSlots; ++j) {
      old_seg[j] = seg[base + j];
      old_k[j] = stiffness[base + j];
      old_rest[j] = rest[base + j];
      old_pen[j] = penetration[base + j];
      seg[base + j] = -1;
      penetration[base + j] = 0.0;
      stiffness[base + j] = 0.0;
      rest[base + j] = 0.0;
      for (int a = 0; a < 3; ++a) force[3 * (base + j) + a] = 0.0;
    }
    const bool held = old_k[0] > 0.0;
    const Index id = s.ids[k];
    // A massless slave (a node whose elements all converted to particles) carries nothing.
    if (!(s.mass[id] > 0.0)) return;
    const Real* xs = &s.x[3 * id];
    const Real t = s.thickness[k];
    SegmentTouch near[kNearest];
    int n_near = 0;
    for (Index c = offset[k]; c < offset[k] + count[k]; ++c) {
      const Index g = list[c];
      Real X[4][3];
      m.corners(g, X);
      SegmentTouch q;
      if (!touchSegment(X, xs, t > 0.0, q)) continue;
      q.g = g;
      // Deeper than half a segment behind the surface, the slave belongs to another face.
      if (q.d < -0.5 * q.size) continue;
      // A slave not in contact at the last pass touches down no deeper than the step limits
      // below let an approaching slave come: a quarter of the segment in one step and, with the
      // contact's step_limit beta on and a thickness t > 0, beta t < t (so from in front of
      // the face; a slave of zero thickness touches down just behind it). One found
      // deeper came round an edge of the surface (it lay beside the face, below its plane, and
      // slid under it); taking that face would load a spring it never compressed, which gives
      // energy from nowhere (a charge particle of the 2 mm land mine bed touched down 0.9 mm
      // behind a 4 mm face: 221 J at once; 0.18 mm behind another, 27 J).
      if (!held && t - q.d > touchDownDepth(q.size, t)) continue;
      const Real ad = std::fabs(q.d);
      int at = n_near;
      while (at > 0 && ad < std::fabs(near[at - 1].d)) --at;
      if (at >= kNearest) continue;
      for (int i = (n_near < kNearest ? n_near : kNearest - 1); i > at; --i) near[i] = near[i - 1];
      near[at] = q;
      if (n_near < kNearest) ++n_near;
    }
    if (n_near == 0) {
      if (old_seg[0] >= 0) {  // lost from contact: slid off an edge, or punched through?
        Real X[4][3];
        m.corners(old_seg[0], X);
        const QuadPoint q = closestPoint(X, xs);
        if (q.inside && q.s < -0.5 * q.size) seg[base] = kPunchedThrough;
      }
      return;
    }
    const Real ms = s.mass[id];
    const Real* vs = &s.v[3 * id];
    Index chosen[kContactSlots];
    bool taken[kContactSlots] = {};  // last pass's springs continued by a chosen face
    int n_chosen = 0, n_springs = 0;
    Real omega2 = 0.0;  // sum over the springs of k / m*
    for (int i = 0; i < n_near && n_chosen < kContactSlots; ++i) {
      const SegmentTouch& q = near[i];
      bool same = false;
      for (int c = 0; c < n_chosen && !same; ++c) same = shareNode(chosen[c], q.g);
      if (same) continue;
      // The spring this face continues: the same face's, else one on a face that shares a
      // node with it; each spring is continued by one face at most (the nearest).
      int from = -1;
      for (int j = 0; j < kContactSlots && from < 0; ++j)
        if (!taken[j] && old_k[j] > 0.0 && old_seg[j] == q.g) from = j;
      for (int j = 0; j < kContactSlots && from < 0; ++j)
        if (!taken[j] && old_k[j] > 0.0 && shareNode(old_seg[j], q.g)) from = j;
      if (from < 0 && held && t - q.d > touchDownDepth(q.size, t)) continue;
      const Real k_in = from >= 0 ? old_k[from] : 0.0;
      if (from >= 0) taken[from] = true;
      chosen[n_chosen++] = q.g;
      Real N[4];
      quadShape(q.xi, q.eta, N);
      Real vm[3] = {p.master_v[0], p.master_v[1], p.master_v[2]}, mm = 0.0;
      if (!p.rigid_master) {
        vm[0] = vm[1] = vm[2] = 0.0;
        for (int a = 0; a < 4; ++a) {
          const Index node = m.seg[4 * q.g + a];
          for (int d = 0; d < 3; ++d) vm[d] += N[a] * m.v[3 * node + d];
          mm += N[a] * m.mass[node];
        }
      }
      const Real vr[3] = {vs[0] - vm[0], vs[1] - vm[1], vs[2] - vm[2]};
      const Real vn = vr[0] * q.n[0] + vr[1] * q.n[1] + vr[2] * q.n[2];
      // The step limits below bind a slave that can reach its thickness within the coming step
      // (at most p.dt long): its gap d - t is under |v_n| p.dt. One further out cannot touch
      // in this step, and the next pass looks again. Limiting every approaching candidate
      // made the step, and so the results, depend on the search reach (a slave 2 m away
      // limited it when the skin was 2.5 m).
      const bool arriving = vn < 0.0 && q.d - t < -vn * p.dt;
      // Step limit while arriving: the penetration a slave reaches is at most
      // |v_n| dt (1 + 1/sqrt(s)), so dt <= beta t / (|v_n| (1 + 1/sqrt(s))) keeps it below
      // beta t.
      if (p.dt_factor > 0.0 && t > 0.0 && arriving) {
        const Real lim = p.dt_factor * t / (-vn * (1.0 + 1.0 / std::sqrt(p.scale)));
        if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
      }
      // Whatever the thickness: an arriving slave moves at most a quarter of a segment per
      // step, so from in front it cannot pass the depth at which it is dropped (half a segment)
      // within one step.
      if (arriving) {
        const Real lim = 0.25 * q.size / -vn;
        if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
      }
      const Real pen = t - q.d;
      if (!(pen > 0.0)) continue;
      // A spring touches down on an approaching slave only. One that moves away from a face it
      // had no spring on came through it from behind (out of the body it had got into): a
      // spring would throw it out with energy it never stored (a charge particle leaving the
      // plain soil at 440 m/s along the normal, 47 J).
      if (from < 0 && vn > 0.0) continue;
      // The rest depth: a touch-down's from the last step, a spring's own on its face, and on a
      // neighbour what that face had been passed over by; it follows a withdrawing slave down
      // (a spring never pulls it back in).
      Real rest0 = from < 0               ? restDepth(q.g, k, t, pen)
                   : old_seg[from] == q.g ? old_rest[from]
                                          : movedRest(k, old_pen[from], old_rest[from], t, q);
      if (rest0 > pen) rest0 = pen;
      const Real mstar = p.rigid_master ? ms : ms * mm / (ms + mm);
      const Real k_pen = k_in > 0.0 ? k_in : p.scale * mstar / (p.dt * p.dt);
      omega2 += k_pen / mstar;
      const Real c_damp = 2.0 * p.zeta * std::sqrt(k_pen * mstar);
      // Damping on the penetration rate at t^n, estimated from the half-step rate and this
      // force itself (trapezoidal): F = (k p - c v_n) / (1 + c dt / (2 m*)). The lagged
      // half-step rate alone over-damps the rebound's first steps (restitution 0.09 instead of
      // 0 at critical).
      const Real fn = (k_pen * (pen - rest0) - c_damp * vn) / (1.0 + 0.5 * c_damp * p.dt / mstar);
      Real f[3];
      for (int d = 0; d < 3; ++d) f[d] = fn * q.n[d];
      if (p.mu_s > 0.0 && fn > 0.0) {
        Real vt[3];
        for (int d = 0; d < 3; ++d) vt[d] = vr[d] - vn * q.n[d];
        const Real vt_len = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
        if (vt_len > 0.0) {
          const Real mu = p.mu_d + (p.mu_s - p.mu_d) * std::exp(-p.decay * vt_len);
          // Coulomb limit, or the force that stops the sliding within one step if smaller.
          const Real ft_stop = mstar * vt_len / p.dt;
          const Real ft = mu * fn < ft_stop ? mu * fn : ft_stop;
          for (int d = 0; d < 3; ++d) f[d] -= ft * vt[d] / vt_len;
        }
      }
      const Index slot = base + n_springs++;
      seg[slot] = q.g;
      coord[2 * slot] = q.xi;
      coord[2 * slot + 1] = q.eta;
      penetration[slot] = pen;
      stiffness[slot] = k_pen;
      rest[slot] = rest0;
      for (int d = 0; d < 3; ++d) force[3 * slot + d] = f[d];
    }
    if (n_springs == 0) return;
    // While held, the step stays at or below the touch-down step: omega dt <= sqrt(s), with
    // omega^2 at most the sum of k / m* over the springs.
    const Real lim = std::sqrt(p.scale / omega2);
    if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
  }
};

}  // namespace ejecta::contact
