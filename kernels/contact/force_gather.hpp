/// \file
/// Contact force application as a gather (like the corner gather of the hexahedra): each
/// spring's force f_e (slot e = slots q + j of slave q, kernels/contact/penalty.hpp) goes to the
/// slave itself (+f_e) and, against a deformable master, to the four nodes of the segment it
/// touches (-N_v f_e). Slots are bucketed by segment per pass (counting fill, then each bucket
/// sorted by slot key: slots x the slave's global id + slot); every master node then adds its
/// shares in key order, its own slave forces (when it is a slave of the side too) at their
/// place in that order. That is the order a serial loop over the slaves (by global id) and
/// their slots adds them in, so the node forces are bit-identical to it for any thread count,
/// and, with the slots of other ranks' slaves appended (keys unique), for any rank count.
#pragma once

#include "backends/atomic.hpp"
#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "backends/view.hpp"
#include "kernels/contact/penalty.hpp"

namespace ejecta::contact {

/// Faces one master node may lie on (a hexahedral surface has at most 8 at a node; the
/// set-up refuses more).
inline constexpr int kMaxNodeFaces = 32;

/// count[g] = slots touching segment g this pass.
struct CountSlavesBySegment {
  View<const Index> seg;  ///< per slot: the segment, or < 0
  View<Index> count;
  EJ_INLINE void operator()(Index q) const {
    if (seg[q] >= 0) atomic_add(&count[seg[q]], Index(1));
  }
};

/// Each touching slot into its segment's bucket (cursor: the buckets' starts on entry).
struct FillSlavesBySegment {
  View<const Index> seg;
  View<Index> cursor;
  View<Index> bucket;
  EJ_INLINE void operator()(Index q) const {
    if (seg[q] >= 0) bucket[atomic_fetch_add(&cursor[seg[q]], Index(1))] = q;
  }
};

/// Bucket g sorted by slot key (insertion sort: a bucket holds a few slots).
struct SortBucket {
  View<const Index> offset;
  View<const GlobalId> key;  ///< per slot
  View<Index> bucket;
  EJ_INLINE void operator()(Index g) const {
    for (Index i = offset[g] + 1; i < offset[g + 1]; ++i) {
      const Index q = bucket[i];
      Index j = i;
      for (; j > offset[g] && key[bucket[j - 1]] > key[q]; --j) bucket[j] = bucket[j - 1];
      bucket[j] = q;
    }
  }
};

/// Slave q's spring forces onto the slave (+f, slot by slot), for the slaves whose node gets
/// no master share (the others are added by GatherMasterForces, in order).
struct ApplySlaveForces {
  View<const Index> ids, seg;          ///< seg: per slot
  View<const std::uint8_t> on_master;  ///< per slave: its node is a master node (or empty)
  View<const Real> force;              ///< per slot
  View<Real> dest;                     ///< node or particle forces, 3 per entity
  int slots = 1;                       ///< slots per slave
  EJ_INLINE void operator()(Index q) const {
    if (!on_master.empty() && on_master[q]) return;
    for (int j = 0; j < slots; ++j) {
      const Index e = slots * q + j;
      if (seg[e] < 0) continue;
      for (int a = 0; a < 3; ++a) dest[3 * ids[q] + a] += force[3 * e + a];
    }
  }
};

/// Master node m: -N_v f_e for every slot e on one of its faces (face entries 4 g + v, the
/// node being vertex v of segment g), in increasing key, with its own slave's +f at their
/// place.
struct GatherMasterForces {
  View<const Index> master_nodes, face_offset, face;
  View<const Index> bucket_offset, bucket;
  View<const Index> self_slot;  ///< per master node: its slave index in the side, or -1
  View<const Index> seg;        ///< per slot
  View<const GlobalId> key;     ///< per slot
  View<const Real> force, coord;
  View<Real> node_force;
  int slots = 1;
  EJ_INLINE void operator()(Index m) const {
    const Index n = master_nodes[m], f0 = face_offset[m];
    const int nf = static_cast<int>(face_offset[m + 1] - f0);
    Index cur[kMaxNodeFaces], end[kMaxNodeFaces];
    for (int k = 0; k < nf; ++k) {
      const Index g = face[f0 + k] / 4;
      cur[k] = bucket_offset[g];
      end[k] = bucket_offset[g + 1];
    }
    const Index self = self_slot.empty() ? Index(-1) : self_slot[m];
    bool self_due = self >= 0;
    Real f[3] = {node_force[3 * n], node_force[3 * n + 1], node_force[3 * n + 2]};
    for (;;) {
      Index q = -1;
      int kq = -1;
      for (int k = 0; k < nf; ++k)
        if (cur[k] < end[k] && (q < 0 || key[bucket[cur[k]]] < key[q])) q = bucket[cur[k]], kq = k;
      if (self_due && (q < 0 || key[slots * self] <= key[q])) {  // its own at its slots' place
        for (int j = 0; j < slots; ++j)
          if (seg[slots * self + j] >= 0)
            for (int a = 0; a < 3; ++a) f[a] += force[3 * (slots * self + j) + a];
        self_due = false;
        continue;
      }
      if (kq < 0) break;
      Real N[4];
      quadShape(coord[2 * q], coord[2 * q + 1], N);
      const int v = static_cast<int>(face[f0 + kq] % 4);
      for (int a = 0; a < 3; ++a) f[a] -= N[v] * force[3 * q + a];
      ++cur[kq];
    }
    for (int a = 0; a < 3; ++a) node_force[3 * n + a] = f[a];
  }
};

/// The pass's totals over the slaves: touching and punched-through counts, deepest
/// penetration and the sum of the slave forces (what the master receives, negated).
struct PassTotals {
  Index active = 0;
  Index punched = 0;
  Real max_penetration = 0;
  Real force[3] = {0, 0, 0};   ///< on the slaves
  Real moment[3] = {0, 0, 0};  ///< of the slaves' forces at their contact points, about a point
};

struct PassTotalsReducer {
  using value_type = PassTotals;
  PassTotals& result;
  static PassTotals identity() { return {}; }
  static void join(PassTotals& a, const PassTotals& b) {
    a.active += b.active, a.punched += b.punched;
    a.max_penetration =
        b.max_penetration > a.max_penetration ? b.max_penetration : a.max_penetration;
    for (int k = 0; k < 3; ++k) a.force[k] += b.force[k], a.moment[k] += b.moment[k];
  }
};

/// Counts, the largest penetration, and the slaves' force and its moment about `point` at the
/// contact points sum_v N_v x_v on the master faces (where the master takes the reaction).
struct SumPassTotals {
  View<const Index> seg, cseg;  ///< per slot its segment; the segments' nodes
  View<const Real> force, penetration, coord, x_node;  ///< per slot (x_node: per node)
  Real point[3];
  int slots = 1;
  EJ_INLINE void operator()(Index q, PassTotals& t) const {
    const Index g0 = seg[slots * q];
    if (g0 < 0) {
      t.punched += g0 == kPunchedThrough ? 1 : 0;
      return;
    }
    ++t.active;
    for (int j = 0; j < slots; ++j) {
      const Index e = slots * q + j, g = seg[e];
      if (g < 0) break;  // springs fill the slots from the first
      if (penetration[e] > t.max_penetration) t.max_penetration = penetration[e];
      Real N[4], r[3] = {-point[0], -point[1], -point[2]};
      quadShape(coord[2 * e], coord[2 * e + 1], N);
      for (int k = 0; k < 4; ++k)
        for (int a = 0; a < 3; ++a) r[a] += N[k] * x_node[3 * cseg[4 * g + k] + a];
      const Real* f = &force[3 * e];
      for (int a = 0; a < 3; ++a) t.force[a] += f[a];
      t.moment[0] += r[1] * f[2] - r[2] * f[1];
      t.moment[1] += r[2] * f[0] - r[0] * f[2];
      t.moment[2] += r[0] * f[1] - r[1] * f[0];
    }
  }
};

/// The power of one side's pass forces: each touching slave's force f_q times its velocity
/// relative to the master at its contact point, v_q - sum_v N_v v_v (the reaction -N_v f_q on
/// the master's nodes included), or v_q - V against a rigid body. Summed over a contact's
/// sides it is that contact's share of the contact power.
struct SidePower {
  View<const Index> ids, slave_seg, seg;  ///< slave ids, their slots' segments, segments' nodes
  View<const Real> force, coord;          ///< per slot: force (3), natural coordinates (2)
  View<const Real> v_slave, v_node;       ///< slave and master node velocities (3 per entity)
  Real rigid_v[3];
  int rigid;  ///< 1: the master is a rigid body moving at rigid_v
  int slots = 1;
  EJ_INLINE void operator()(Index q, Real& p) const {
    for (int j = 0; j < slots; ++j) {
      const Index e = slots * q + j, g = slave_seg[e];
      if (g < 0) return;
      Real v[3];
      for (int a = 0; a < 3; ++a) v[a] = v_slave[3 * ids[q] + a] - (rigid ? rigid_v[a] : 0.0);
      if (!rigid) {
        Real N[4];
        quadShape(coord[2 * e], coord[2 * e + 1], N);
        for (int k = 0; k < 4; ++k)
          for (int a = 0; a < 3; ++a) v[a] -= N[k] * v_node[3 * seg[4 * g + k] + a];
      }
      p += force[3 * e] * v[0] + force[3 * e + 1] * v[1] + force[3 * e + 2] * v[2];
    }
  }
};

}  // namespace ejecta::contact
