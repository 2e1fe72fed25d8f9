/// \file
/// NodeIntegrator<Exec>: constraints and initial velocities at set-up, the nodal step.
#include "core/fem/node_integrator.hpp"

#include <cmath>
#include <vector>

#include "backends/parallel.hpp"
#include "core/contact/surfaces.hpp"
#include "core/scene/symmetry.hpp"
#include "kernels/update/node_update.hpp"

namespace ejecta::fem {

template <class Exec>
void NodeIntegrator<Exec>::setupDampers(const scene::Scene& s, const NodeState& nodes) {
  std::vector<char> in(static_cast<std::size_t>(nodes.size()), 0);
  bool any = false;
  for (const auto& b : s.boundaries)
    if (b.non_reflecting) {
      any = true;
      for (Index n : s.node_sets[b.node_set].nodes) in[n] = 1;
    }
  if (!any) return;
  damper_.resize(6 * nodes.size());
  auto damper = hostEdit(damper_);
  const Real* x = s.mesh.x.data();
  // Each face of the domain's boundary (outer for its part, and no other part's element has it:
  // a charge's interface with its bed is not one) with every node in a set: a quarter of rho A (c_s
  // I + (c_p - c_s) n n^T) to each of its nodes, from the undeformed geometry (the boundary is
  // meant to stay put).
  for (Index part = 0; part < static_cast<Index>(s.parts.size()); ++part) {
    const scene::Material& mat = s.materials[s.parts[part].material];
    const Real rho = mat.density(), cp = mat.referenceSoundSpeed(), cs = mat.referenceShearSpeed();
    const std::vector<Index> faces = scene::facesOffSymmetryPlanes(
        s.symmetry, contact::facesOnDomainBoundary(s.mesh, part, contact::outerFaces(s.mesh, part)),
        x);
    for (std::size_t f = 0; f + 3 < faces.size(); f += 4) {
      const Index* q = &faces[f];
      if (!(in[q[0]] && in[q[1]] && in[q[2]] && in[q[3]])) continue;
      Real nv[3];
      contact::quadNormal(&x[3 * q[0]], &x[3 * q[1]], &x[3 * q[2]], &x[3 * q[3]], nv);
      const Real area2 = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);  // 2 A
      if (!(area2 > 0.0)) continue;
      for (Real& c : nv) c /= area2;
      const Real w = 0.25 * rho * 0.5 * area2;  // rho A / 4
      const Real C[6] = {w * (cs + (cp - cs) * nv[0] * nv[0]), w * (cs + (cp - cs) * nv[1] * nv[1]),
                         w * (cs + (cp - cs) * nv[2] * nv[2]), w * (cp - cs) * nv[0] * nv[1],
                         w * (cp - cs) * nv[1] * nv[2],        w * (cp - cs) * nv[2] * nv[0]};
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 6; ++c) damper[6 * q[k] + c] += C[c];
    }
  }
}

template <class Exec>
void NodeIntegrator<Exec>::setup(const scene::Scene& s, State& st) {
  NodeState& nodes = st.nodes;
  for (int i = 0; i < 3; ++i) gravity_[i] = s.run.gravity[i];
  applyInitialVelocities(s, nodes);
  bool prescribed = false;
  for (const auto& b : s.boundaries)
    for (int a = 0; a < 3; ++a) prescribed |= b.velocity[a].has_value();
  if (prescribed) prescribed_velocity_.resize(3 * nodes.size());
  {
    auto code = hostEdit(nodes.boundary());
    auto v = hostEdit(nodes.velocity());
    auto vp = hostEdit(prescribed_velocity_);
    const auto x = hostRead(nodes.position());
    for (const auto& b : s.boundaries)
      for (Index n : s.node_sets[b.node_set].nodes)
        for (int a = 0; a < 3; ++a) {
          if (b.fix[a]) code[n] |= std::uint8_t(update::kFixX << a);
          if (b.velocity[a]) {
            code[n] |= std::uint8_t(update::kPrescribeX << a);
            vp[3 * n + a] = *b.velocity[a];
          }
        }
    // Nodes on a symmetry plane (put exactly on it by the clipping) hold their normal motion.
    for (const scene::SymmetryPlane& p : s.symmetry)
      for (Index n = 0; n < nodes.size(); ++n)
        if (x[3 * n + p.axis] == p.at) code[n] |= std::uint8_t(update::kFixX << p.axis);
    // Rigid-fixed parts hold their nodes in place.
    const scene::Mesh& mesh = s.mesh;
    for (Index e = 0; e < mesh.elementCount(); ++e)
      if (s.materials[s.parts[mesh.part[e]].material].isRigid())
        for (int I = 0; I < 8; ++I)
          code[mesh.conn[8 * e + I]] |= update::kFixX | update::kFixY | update::kFixZ;
    // Constraints act on the initial velocity too, so the initial energy is what is integrated.
    for (Index n = 0; n < nodes.size(); ++n)
      for (int a = 0; a < 3; ++a) {
        if (code[n] & (update::kFixX << a)) v[3 * n + a] = 0.0;
        if (code[n] & (update::kPrescribeX << a)) v[3 * n + a] = vp[3 * n + a];
      }
  }
  setupDampers(s, nodes);
  if (!s.loads.empty()) {
    load_.resize(3 * nodes.size());
    auto load = hostEdit(load_);
    for (const scene::NodalLoad& l : s.loads)
      for (Index n : s.node_sets[l.node_set].nodes)
        for (int a = 0; a < 3; ++a) load[3 * n + a] += l.force[a];
  }
}

template <class Exec>
void NodeIntegrator<Exec>::applyInitialVelocities(const scene::Scene& s, NodeState& nodes) {
  auto v = hostEdit(nodes.velocity());
  const auto x = hostRead(nodes.position());
  for (const auto& iv : s.initial_velocities) {
    auto apply = [&](Index n) { iv.velocityAt(&x[3 * n], &v[3 * n]); };
    if (iv.node_set) {
      for (Index n : s.node_sets[*iv.node_set].nodes) apply(n);
    } else {
      for (Index e = 0; e < s.mesh.elementCount(); ++e)
        if (s.mesh.part[e] == *iv.part)
          for (int I = 0; I < 8; ++I) apply(s.mesh.conn[8 * e + I]);
    }
  }
}

template <class Exec>
Real NodeIntegrator<Exec>::integrate(State& st, const CornerForces& corners,
                                     View<const Real> contact_force,
                                     View<const Real> coupling_force, Real dt_avg,
                                     Real dt_new) const {
  NodeState& nodes = st.nodes;
  update::NodeUpdate f;
  f.s.node_force = corners.node_force;
  f.s.corner_offset = corners.offset;
  f.s.corner = corners.corner;
  f.s.corner_force = corners.force;
  f.s.mass = nodes.mass().cview();
  f.s.boundary = nodes.boundary().cview();
  f.s.prescribed_velocity = prescribed_velocity_.cview();
  f.s.contact_force = contact_force;
  f.s.coupling_force = coupling_force;
  f.s.load = load_.cview();
  f.s.damper = damper_.cview();
  f.s.x = nodes.position().view();
  f.s.v = nodes.velocity().view();
  f.s.a = nodes.acceleration().view();
  f.p.dt_avg = dt_avg;
  f.p.dt_new = dt_new;
  for (int i = 0; i < 3; ++i) f.p.gravity[i] = gravity_[i];
  Real work = 0.0;
  // Owned nodes only: a rank's ghost nodes take their owners' x and v (core/parallel/halo).
  parallel_reduce<Exec, kMinParallelHeavy>("ejecta::update::node_update", nodes.owned(), f,
                                           Sum<Real>(work));
  return work;
}

#define EJECTA_NODE_INTEGRATOR_INSTANTIATE(Exec) template class NodeIntegrator<Exec>;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_NODE_INTEGRATOR_INSTANTIATE)

}  // namespace ejecta::fem
