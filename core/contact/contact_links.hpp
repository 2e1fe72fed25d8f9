/// \file
/// What penalty contact asks of the other ranks of a distributed run (core/parallel/halo.hpp;
/// docs/decisions.md D-69): every rank holds every master node (a ghost where it does not own
/// it; on a deformable surface kept current only while a face of its is near the rank's
/// slaves, D-79) and computes the springs of the slaves it owns; the springs that touch a face go
/// to the owners of that face's nodes, which gather them in global slave order. A one-rank run has
/// none, and the contact system skips every call.
#pragma once

#include <vector>

#include "backends/types.hpp"
#include "core/fields/node_state.hpp"

namespace ejecta::contact {

class ContactLinks {
 public:
  virtual ~ContactLinks() = default;
  virtual int ranks() const = 0;
  virtual int rank() const = 0;
  /// Element by element, the largest over the ranks, in place; the sums (rank order).
  virtual void maxInPlace(Real* v, int n) const = 0;
  virtual void sumInPlace(Real* v, int n) const = 0;
  /// Every rank's `mine`, concatenated in rank order, on every rank.
  virtual std::vector<Real> allGather(const std::vector<Real>& mine) const = 0;
  /// Rank r gets send[r]; returns what each rank sent here, by rank (collective).
  virtual std::vector<std::vector<Real>> trade(
      const std::vector<std::vector<Real>>& send) const = 0;
  /// Of a local node: the rank that owns it, and its global id.
  virtual int nodeOwner(Index node) const = 0;
  virtual GlobalId nodeId(Index node) const = 0;
  /// Every local node's global id, by local index.
  virtual const GlobalId* nodeIds() const = 0;
  /// Collective (D-79): of the ghost nodes only contact brings (a deformable surface's, no
  /// local element's), `wanted` (local indices) travel every cycle from now on, the others
  /// not; their position, velocity and mass are brought now.
  virtual void wantMasterNodes(const std::vector<Index>& wanted, NodeState& nodes) = 0;
};

}  // namespace ejecta::contact
