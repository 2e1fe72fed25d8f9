/// \file
/// The hexahedron system: per material group, strain rate -> material update -> corner forces
/// (hourglass and bulk viscosity included), and the elements' critical step. Owns the element
/// forces on the nodes (summed into the nodes by the pass, or stored per corner and gathered
/// through a node->corner CSR: D-82), and the hourglass and bulk-viscosity work per group.
#pragma once

#include <functional>
#include <vector>

#include "backends/array.hpp"
#include "core/driver/step_control.hpp"
#include "core/fields/state.hpp"
#include "core/scene/device_model.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::fem {

/// What the node gather reads from the hexahedron system.
struct CornerForces {
  View<const Real> node_force;  ///< 3 per node: the pass's direct sums (0 at gathered nodes)
  View<const Index> offset;     ///< node -> stored corner CSR offsets (nodes + 1)
  View<const Index> corner;     ///< stored corner ids 8 slot + I, in global element order per node
  View<const Real> force;       ///< 24 per stored element
};

template <class Exec>
class HexSystem {
 public:
  /// Device models and step parameters per group, and where the corner forces go (D-82): the
  /// element pass runs each group in `parts` runs of elements, one thread each (0: one per
  /// thread of Exec); a node loaded by one run only is summed into directly.
  void setup(const scene::Scene& s, const State& st, Index parts = 0);
  /// Element pass at the state's time for the step dt just taken (0: the initial pass).
  /// Returns the smallest raw critical step (before TSSF), kind None when no element is alive.
  /// Throws NumericalFailure for an inverted element or a non-finite stress.
  /// On a rank of a distributed run `ghosts_arrive` completes the ghost nodes' motion: it is
  /// called after the elements that read no ghost node and before those that do (at once with
  /// the viscosity limiter, whose rates pass reads every element's nodes).
  driver::StepLimit computeForces(State& st, Real dt,
                                  const std::function<void()>& ghosts_arrive = {});
  /// Zero the element forces (a phase without the system: the nodes move ballistically).
  void clearForces() {
    node_force_.fill(0.0);
    corner_force_.fill(0.0);
  }
  /// Zero the corner forces of elements that stopped (converted, eroded by a limit) after the
  /// pass: the pass skips them. Only elements of parts that convert or erode, whose corners are
  /// always stored, can be taken out of the sums like this.
  void clearElementForces(const std::vector<Index>& elems);

  CornerForces cornerForces() const {
    return {node_force_.cview(), corner_offset_.cview(), corner_.cview(), corner_force_.cview()};
  }
  /// Nodes whose corners are stored and gathered.
  Index gatheredNodes() const { return gathered_count_; }
  const std::vector<Real>& groupHourglassWork() const { return group_hourglass_; }
  const std::vector<Real>& groupViscousWork() const { return group_viscous_; }
  /// Elements that eroded in the last pass (their faces leave contact surfaces).
  Index erodedInPass() const { return eroded_in_pass_; }

  /// Restart archive: the element forces on the nodes (read by the next node step) and the
  /// work per group. The forces are written as each node's sum, which does not depend on the
  /// runs of the pass (the thread count); read back into the direct sums, stored corners zero:
  /// the node step then adds zeros to a gathered node's sum, which leaves it the same.
  template <class Ar>
  void archive(Ar& ar) {
    if constexpr (Ar::kReads) {
      ar("nodes/element_force", node_force_);
      corner_force_.fill(0.0);
    } else {
      Array<Real> total("ejecta::fem::node_force_total");
      nodeSums(total);
      ar("nodes/element_force", total);
    }
    ar.vector("hexes/group_hourglass_work", group_hourglass_);
    ar.vector("hexes/group_viscous_work", group_viscous_);
  }

 private:
  [[noreturn]] void reportFailure(const State& st, Index e) const;
  /// Each node's element force, as the node step sums it (3 per node).
  void nodeSums(Array<Real>& total) const;
  /// The node -> corner CSR, which nodes are gathered, the stored elements' slots (D-82).
  void placeCorners(const scene::Scene& s, const State& st);
  /// One group's pass over its range, or over `listed` (elements of the group), joined into r.
  void groupPass(std::size_t g, const HexGroup& grp, const HexUpdateViews& v, Real dt, Real time,
                 const Array<Index>* listed, HexPassSums& r);
  /// Per group, its elements with no ghost node and those with one (a rank's piece only).
  void splitByGhostNodes(const State& st);
  /// The face neighbours the viscosity limiter reads (monotonic_q.hpp), from the connectivity.
  void buildFaceNeighbors(const HexState& H);

  const scene::Scene* scene_ = nullptr;
  std::vector<scene::DeviceModel> models_;
  std::vector<HexStepParams> params_;
  std::vector<Real> group_hourglass_, group_viscous_;  ///< accumulated work per group (J)
  Index eroded_in_pass_ = 0;
  Index parts_ = 1;     ///< runs per group pass, one thread each
  bool split_ = false;  ///< a rank's pass: the ghost-free elements first, then the others
  Index gathered_count_ = 0;
  Array<Real> node_force_{"ejecta::fem::node_force"};           ///< 3 per node
  Array<std::uint8_t> gathered_{"ejecta::fem::node_gathered"};  ///< per node
  Array<Index> slot_{"ejecta::fem::corner_slot"};               ///< per element, or -1
  Array<Real> corner_force_{"ejecta::fem::corner_force"};       ///< 24 per stored element
  Array<Index> corner_offset_{"ejecta::fem::node_corner_offset"};
  Array<Index> corner_{"ejecta::fem::node_corner"};
  // Only with the monotonic limiter: 6 face neighbours and 3 directional rates per element.
  Array<Index> face_neighbor_{"ejecta::fem::face_neighbor"};
  Array<Real> directional_rate_{"ejecta::fem::directional_rate"};
  // Ranks only: per group, elements that read no ghost node (computed while the halo's
  // messages travel), then those that do.
  std::vector<Array<Index>> interior_, boundary_;
};

}  // namespace ejecta::fem
