/// \file
/// Rigid targets: the body step and its kinetic energy.
#include "core/contact/rigid_target.hpp"

namespace ejecta::contact {

Real advanceTargets(std::vector<RigidTarget>& targets, NodeState& nodes, Real dt_avg, Real dt,
                    const Real gravity[3]) {
  Real work = 0.0;
  for (RigidTarget& t : targets) {
    if (!t.free) continue;
    // External forces on the body: gravity, and the spring and dashpot along its axis; a
    // guided body keeps only the axis components (the guide's reaction does no work).
    Real Fext[3];
    for (int a = 0; a < 3; ++a) Fext[a] = t.mass * gravity[a];
    if (t.axis >= 0) Fext[t.axis] -= t.spring_k * t.D[t.axis] + t.spring_c * t.V[t.axis];
    for (int a = 0; a < 3; ++a) {
      if ((t.axis >= 0 && a != t.axis) || t.held[a]) continue;
      const Real v_old = t.V[a];
      t.V[a] += dt_avg * (Fext[a] + t.F[a]) / t.mass;
      work += Fext[a] * 0.5 * (v_old + t.V[a]) * dt_avg;
      t.D[a] += dt * t.V[a];
    }
    auto v = hostEdit(nodes.velocity());
    auto x = hostEdit(nodes.position());
    for (Index n : t.nodes)
      for (int a = 0; a < 3; ++a) {
        v[3 * n + a] = t.V[a];
        x[3 * n + a] += dt * t.V[a];
      }
  }
  return work;
}

Real targetKinetic(const std::vector<RigidTarget>& targets) {
  Real ke = 0.0;
  for (const RigidTarget& t : targets)
    if (t.free) ke += 0.5 * t.mass * (t.V[0] * t.V[0] + t.V[1] * t.V[1] + t.V[2] * t.V[2]);
  return ke;
}

}  // namespace ejecta::contact
