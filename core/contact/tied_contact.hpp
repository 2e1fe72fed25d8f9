/// \file
/// Tied contact ([[tied]]): each node of a set held by a stiff spring to a fixed point of the
/// closest face of a surface (load distributors tied to the structure).
#pragma once

#include <string>
#include <vector>

#include "backends/array.hpp"
#include "core/fields/node_state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::contact {

/// The slave that limits the contact step: which contact ("" when none), node or particle,
/// and its id (node index, or the particle's persistent id).
struct LimitingSlave {
  std::string contact;
  bool particle = false;
  std::int64_t id = -1;
  /// "particle N in contact 'c'", "node N of a tied contact"; empty when none.
  std::string describe() const;
};

class TiedContact {
 public:
  /// Projects every tied node onto its surface; throws io::DeckError for a node on no face
  /// within the tolerance, or one of the surface itself.
  void setup(const scene::Scene& s);
  /// Each [[tied]]'s ties on the scene's mesh, in the order setup makes them (the projection;
  /// throws as setup does).
  static std::vector<std::vector<scene::TieRecord>> project(const scene::Scene& s);
  Index size() const { return static_cast<Index>(ties_.size()); }
  /// Adds the tie forces into node_force (3 per node); lowers dt_limit to the ties' stable step
  /// (naming the limiting node in `limiting`). The stiffness is set on the first pass from
  /// dt_est, then held.
  void addForces(const NodeState& nodes, Real dt_est, Array<Real>& node_force, Real& dt_limit,
                 LimitingSlave& limiting);

  template <class Ar>
  void archive(Ar& ar) {
    for (std::size_t i = 0; i < ties_.size(); ++i)
      ar.scalar("tie/" + std::to_string(i) + "/stiffness", ties_[i].stiffness);
  }

 private:
  /// A node held to a fixed point (xi, eta) of a segment, plus its initial offset.
  struct Tie {
    Index slave = 0;
    Index master[4] = {0, 0, 0, 0};
    Real N[4] = {0, 0, 0, 0};
    Real offset[3] = {0, 0, 0};
    Real scale = 0.1, stiffness = 0.0;  ///< stiffness set on the first pass, then held
  };
  std::vector<Tie> ties_;
};

}  // namespace ejecta::contact
