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
  Index dims[3];
  View<const Index> start, items;
  EJ_INLINE Index cellOf(const Real* p) const {
    Index c[3];
    for (int a = 0; a < 3; ++a) {
      const Real f = std::floor((p[a] - origin[a]) / cell);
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

struct PenaltyParams {
  Real dt;           ///< the step the force will act over (stiffness k = s m* / dt^2)
  Real scale;        ///< s
  Real zeta;         ///< damping, fraction of critical
  Real mu_s, mu_d;   ///< Coulomb friction: static, dynamic
  Real decay;        ///< exponential decay coefficient (s/m): mu = mu_d + (mu_s-mu_d) e^{-dc v}
  Real dt_factor;    ///< step limit beta t / (|v_n| (1 + 1/sqrt(s))); 0: no limit
  int rigid_master;  ///< 1: the master is a rigid body (m* = slave mass)
  Real master_v[3];  ///< the rigid body's velocity (rigid_master only)
};

/// Per slave: the force on it, the segment and natural coordinates that take the reaction
/// (seg < 0: no contact), the penetration, and the step limit it asks for. The stiffness is set
/// when the slave touches down and held until it leaves: a spring that softened while the step
/// grew back during the rebound would return less energy than it stored (restitution 0.64
/// instead of 1 in a bounce at 100 m/s).
struct PenaltyForce {
  SurfaceView m;
  SlaveViews s;
  View<const Index> offset, count, list;
  PenaltyParams p;
  View<Index> seg;
  View<Real> force;  ///< 3 per slave
  View<Real> coord;  ///< 2 per slave: xi, eta
  View<Real> penetration;
  View<Real> stiffness;  ///< per slave: the held stiffness (0: not in contact)

  EJ_HD void operator()(Index k, ValLoc<Real>& dt_min) const {
    const Index seg_old = seg[k];
    seg[k] = -1;
    force[3 * k] = force[3 * k + 1] = force[3 * k + 2] = 0.0;
    penetration[k] = 0.0;
    const Real k_held = stiffness[k];
    stiffness[k] = 0.0;
    const Index id = s.ids[k];
    // A massless slave (a node whose elements all converted to particles) carries nothing.
    if (!(s.mass[id] > 0.0)) return;
    const Real* xs = &s.x[3 * id];
    const Real t = s.thickness[k];
    // Closest segment by |signed distance| among those the slave projects into (ties: lower
    // index, by the candidate order).
    QuadPoint best;
    Index best_seg = -1;
    for (Index c = offset[k]; c < offset[k] + count[k]; ++c) {
      const Index g = list[c];
      Real X[4][3];
      m.corners(g, X);
      const QuadPoint q = closestPoint(X, xs);
      // Deeper than half a segment behind the surface, the slave belongs to another face.
      if (!q.inside || q.s < -0.5 * q.size) continue;
      // A slave not in contact at the last pass touches down with a penetration of at most a
      // quarter of the segment: the step limits below let an approaching slave move no more
      // than that in one step. One found deeper came round a convex edge of the surface (it
      // lay beside the face, below its plane, and slid under it); taking that face would load
      // a spring it never compressed, which gives energy from nowhere.
      if (k_held <= 0.0 && t - q.s > 0.25 * q.size) continue;
      if (best_seg < 0 || std::fabs(q.s) < std::fabs(best.s)) {
        best = q;
        best_seg = g;
      }
    }
    if (best_seg < 0) {
      if (seg_old >= 0) {  // lost from contact: slid off an edge, or punched through?
        Real X[4][3];
        m.corners(seg_old, X);
        const QuadPoint q = closestPoint(X, xs);
        if (q.inside && q.s < -0.5 * q.size) seg[k] = kPunchedThrough;
      }
      return;
    }
    Real N[4];
    quadShape(best.xi, best.eta, N);
    Real vm[3] = {p.master_v[0], p.master_v[1], p.master_v[2]}, mm = 0.0;
    if (!p.rigid_master) {
      vm[0] = vm[1] = vm[2] = 0.0;
      for (int a = 0; a < 4; ++a) {
        const Index node = m.seg[4 * best_seg + a];
        for (int d = 0; d < 3; ++d) vm[d] += N[a] * m.v[3 * node + d];
        mm += N[a] * m.mass[node];
      }
    }
    const Real* vs = &s.v[3 * id];
    const Real vr[3] = {vs[0] - vm[0], vs[1] - vm[1], vs[2] - vm[2]};
    const Real vn = vr[0] * best.n[0] + vr[1] * best.n[1] + vr[2] * best.n[2];
    // Step limit while approaching within the search reach: the penetration a slave reaches is
    // at most |v_n| dt (1 + 1/sqrt(s)), so dt <= beta t / (|v_n| (1 + 1/sqrt(s))) keeps it below
    // beta t.
    if (p.dt_factor > 0.0 && t > 0.0 && vn < 0.0) {
      const Real lim = p.dt_factor * t / (-vn * (1.0 + 1.0 / std::sqrt(p.scale)));
      if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
    }
    // Whatever the thickness: an approaching slave moves at most a quarter of a segment per
    // step, so from in front it cannot pass the depth at which it is dropped (half a segment)
    // within one step.
    if (vn < 0.0) {
      const Real lim = 0.25 * best.size / -vn;
      if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
    }
    const Real pen = t - best.s;
    if (!(pen > 0.0)) return;
    const Real ms = s.mass[id];
    const Real mstar = p.rigid_master ? ms : ms * mm / (ms + mm);
    const Real k_pen = k_held > 0.0 ? k_held : p.scale * mstar / (p.dt * p.dt);
    stiffness[k] = k_pen;
    // While held, the step stays at or below the touch-down step (omega dt <= sqrt(s)).
    const Real lim = std::sqrt(p.scale * mstar / k_pen);
    if (lim < dt_min.val) dt_min = ValLoc<Real>{lim, k};
    const Real c_damp = 2.0 * p.zeta * std::sqrt(k_pen * mstar);
    // Damping on the penetration rate at t^n, estimated from the half-step rate and this force
    // itself (trapezoidal): F = (k p - c v_n) / (1 + c dt / (2 m*)). The lagged half-step rate
    // alone over-damps the rebound's first steps (restitution 0.09 instead of 0 at critical).
    const Real fn = (k_pen * pen - c_damp * vn) / (1.0 + 0.5 * c_damp * p.dt / mstar);
    Real f[3];
    for (int d = 0; d < 3; ++d) f[d] = fn * best.n[d];
    if (p.mu_s > 0.0 && fn > 0.0) {
      Real vt[3];
      for (int d = 0; d < 3; ++d) vt[d] = vr[d] - vn * best.n[d];
      const Real vt_len = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
      if (vt_len > 0.0) {
        const Real mu = p.mu_d + (p.mu_s - p.mu_d) * std::exp(-p.decay * vt_len);
        // Coulomb limit, or the force that stops the sliding within one step if smaller.
        const Real ft_stop = mstar * vt_len / p.dt;
        const Real ft = mu * fn < ft_stop ? mu * fn : ft_stop;
        for (int d = 0; d < 3; ++d) f[d] -= ft * vt[d] / vt_len;
      }
    }
    seg[k] = best_seg;
    coord[2 * k] = best.xi;
    coord[2 * k + 1] = best.eta;
    penetration[k] = pen;
    for (int d = 0; d < 3; ++d) force[3 * k + d] = f[d];
  }
};

}  // namespace ejecta::contact
