/// \file
/// Nodal state, structure of arrays: owned nodes first, ghosts after (DESIGN.md §4).
#pragma once

#include <cstdint>

#include "backends/array.hpp"
#include "backends/execution.hpp"

namespace ejecta {

/// Vectors are stored entity-major (x, y, z of node i at 3i..3i+2): one cache line brings all
/// three components to the gather, see docs/decisions.md.
class NodeState {
 public:
  NodeState() = default;
  explicit NodeState(Index n_owned, Index n_ghost = 0) { resize(n_owned, n_ghost); }

  void resize(Index n_owned, Index n_ghost = 0) {
    n_owned_ = n_owned;
    n_ghost_ = n_ghost;
    const Index n = n_owned + n_ghost;
    x_ = Array<Real>("ejecta::nodes::position", 3 * n);
    v_ = Array<Real>("ejecta::nodes::velocity", 3 * n);
    a_ = Array<Real>("ejecta::nodes::acceleration", 3 * n);
    mass_ = Array<Real>("ejecta::nodes::mass", n);
    boundary_ = Array<std::uint8_t>("ejecta::nodes::boundary", n);
    global_id_ = Array<GlobalId>("ejecta::nodes::global_id", n);
    for (Index i = 0; i < n; ++i) global_id_[i] = i;
  }

  Index size() const { return n_owned_ + n_ghost_; }
  Index ownedCount() const { return n_owned_; }
  Range owned() const { return Range{0, n_owned_}; }
  Range all() const { return Range{0, size()}; }

  Array<Real>& position() { return x_; }
  Array<Real>& velocity() { return v_; }
  Array<Real>& acceleration() { return a_; }
  Array<Real>& mass() { return mass_; }
  Array<std::uint8_t>& boundary() { return boundary_; }
  Array<GlobalId>& globalId() { return global_id_; }
  const Array<Real>& position() const { return x_; }
  const Array<Real>& velocity() const { return v_; }
  const Array<Real>& acceleration() const { return a_; }
  const Array<Real>& mass() const { return mass_; }
  const Array<std::uint8_t>& boundary() const { return boundary_; }
  const Array<GlobalId>& globalId() const { return global_id_; }

  /// Restart archive of the state (see core/io/checkpoint.hpp).
  template <class Ar>
  void archive(Ar& ar) {
    ar("nodes/x", x_), ar("nodes/v", v_), ar("nodes/a", a_), ar("nodes/mass", mass_);
    ar("nodes/boundary", boundary_);
  }

  std::size_t bytes() const {
    return x_.bytes() + v_.bytes() + a_.bytes() + mass_.bytes() + boundary_.bytes() +
           global_id_.bytes();
  }

 private:
  Index n_owned_ = 0, n_ghost_ = 0;
  Array<Real> x_, v_, a_, mass_;
  Array<std::uint8_t> boundary_;
  Array<GlobalId> global_id_;
};

}  // namespace ejecta
