/// \file
/// Nodal state, structure of arrays: owned nodes first, ghosts after (DESIGN.md §4).
#pragma once

#include <cstdint>

#include "backends/array.hpp"
#include "backends/execution.hpp"
#include "core/fields/field_accessors.hpp"
#include "core/fields/field_registry.hpp"

namespace ejecta {

/// Vectors are stored entity-major (x, y, z of node i at 3i..3i+2): one cache line brings all
/// three components to the gather, see docs/decisions.md.
class NodeState : public fields::FieldSet<NodeState> {
  friend class fields::FieldSet<NodeState>;

 public:
  NodeState() = default;
  explicit NodeState(Index n_owned, Index n_ghost = 0) { resize(n_owned, n_ghost); }

  /// Sized for n_owned + n_ghost nodes; new nodes are zero with global ids continuing. The
  /// acceleration is kept only where something reads it (`acceleration`: a node set's history
  /// writes it; empty otherwise, and the node step then does not store it).
  void resize(Index n_owned, Index n_ghost = 0, bool acceleration = true) {
    const Index old = size();
    n_owned_ = n_owned;
    n_ghost_ = n_ghost;
    acceleration_ = acceleration;
    fields::resizeFields(*this, size(), false);
    auto id = hostEdit(global_id_);
    for (Index i = old; i < size(); ++i) id[i] = i;
  }

  Index size() const { return n_owned_ + n_ghost_; }
  Index ownedCount() const { return n_owned_; }
  Index ghostCount() const { return n_ghost_; }
  Range owned() const { return Range{0, n_owned_}; }
  Range all() const { return Range{0, size()}; }

  EJECTA_FIELD(position, x_, Real)
  EJECTA_FIELD(velocity, v_, Real)
  EJECTA_FIELD(acceleration, a_, Real)
  EJECTA_FIELD(mass, mass_, Real)
  EJECTA_FIELD(boundary, boundary_, std::uint8_t)
  EJECTA_FIELD(globalId, global_id_, GlobalId)

  /// Restart archive of the state (see core/io/checkpoint.hpp).
  template <class Ar>
  void archive(Ar& ar) {
    fields::archiveFields(*this, ar, "nodes/");
  }

 private:
  template <class Self, class F>
  static void fieldList(Self& s, F& f) {
    f("x", s.x_, 3), f("v", s.v_, 3), f("a", s.a_, s.acceleration_ ? 3 : 0);
    f("mass", s.mass_, 1);
    f("boundary", s.boundary_, 1), f("global_id", s.global_id_, 1);
  }

  Index n_owned_ = 0, n_ghost_ = 0;
  bool acceleration_ = true;
  Array<Real> x_{"ejecta::nodes::position"}, v_{"ejecta::nodes::velocity"};
  Array<Real> a_{"ejecta::nodes::acceleration"}, mass_{"ejecta::nodes::mass"};
  Array<std::uint8_t> boundary_{"ejecta::nodes::boundary"};
  Array<GlobalId> global_id_{"ejecta::nodes::global_id"};
};

}  // namespace ejecta
