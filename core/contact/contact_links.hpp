/// \file
/// What penalty contact asks of the other ranks of a distributed run (core/parallel/halo.hpp;
/// docs/decisions.md D-69): every rank holds every master node (a ghost where it does not own
/// it) and computes the springs of the slaves it owns; the springs that touch a face go to the
/// owners of that face's nodes, which gather them in global slave order. A one-rank run has
/// none, and the contact system skips every call.
#pragma once

#include <vector>

#include "backends/types.hpp"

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
};

}  // namespace ejecta::contact
