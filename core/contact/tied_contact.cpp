/// \file
/// Tied contact: set-up by projection onto the surface's faces, and the tie springs.
#include "core/contact/tied_contact.hpp"

#include <algorithm>
#include <cmath>

#include "core/contact/surfaces.hpp"
#include "core/io/deck.hpp"
#include "core/scene/symmetry.hpp"
#include "kernels/contact/penalty.hpp"

namespace ejecta::contact {

void TiedContact::setup(const scene::Scene& s) {
  bool prebuilt = !s.ties.empty();
  for (const scene::TiedDef& def : s.ties) prebuilt = prebuilt && def.prebuilt;
  const std::vector<std::vector<scene::TieRecord>> records =
      prebuilt ? std::vector<std::vector<scene::TieRecord>>{} : project(s);
  for (std::size_t i = 0; i < s.ties.size(); ++i)
    for (const scene::TieRecord& r : prebuilt ? s.ties[i].records : records[i]) {
      Tie t;
      t.slave = r.slave;
      for (int k = 0; k < 4; ++k) t.master[k] = r.master[k], t.N[k] = r.N[k];
      for (int a = 0; a < 3; ++a) t.offset[a] = r.offset[a];
      t.scale = s.ties[i].stiffness_scale;
      ties_.push_back(t);
    }
}

std::vector<std::vector<scene::TieRecord>> TiedContact::project(const scene::Scene& s) {
  const scene::Mesh& mesh = s.mesh;
  std::vector<std::vector<scene::TieRecord>> out;
  for (const scene::TiedDef& def : s.ties) {
    std::vector<scene::TieRecord>& ties = out.emplace_back();
    const std::vector<Index> seg =
        scene::facesOffSymmetryPlanes(s.symmetry, outerFaces(mesh, def.surface), mesh.x.data());
    const Index nseg = static_cast<Index>(seg.size() / 4);
    const Real size = meanFaceSize(mesh, seg);
    const Real tol = def.tolerance > 0.0 ? def.tolerance : 0.05 * size;
    std::vector<Index> own(seg);
    std::sort(own.begin(), own.end());
    for (Index node : s.node_sets[def.node_set].nodes)
      if (std::binary_search(own.begin(), own.end(), node))
        throw io::DeckError(s.deck_path + ":1:1: error: tied '" + def.name + "': node set '" +
                            s.node_sets[def.node_set].name + "' holds nodes of the surface part '" +
                            s.parts[def.surface].name + "' itself (node " + std::to_string(node) +
                            ")");
    Index untied = 0;
    for (Index node : s.node_sets[def.node_set].nodes) {
      // Closest segment the node projects into (set-up only: a scan over the segments).
      QuadPoint best;
      Index best_seg = -1;
      for (Index g = 0; g < nseg; ++g) {
        Real X[4][3];
        for (int k = 0; k < 4; ++k)
          for (int a = 0; a < 3; ++a) X[k][a] = mesh.x[3 * seg[4 * g + k] + a];
        const QuadPoint q = closestPoint(X, &mesh.x[3 * node]);
        if (q.inside && std::fabs(q.s) <= tol &&
            (best_seg < 0 || std::fabs(q.s) < std::fabs(best.s))) {
          best = q;
          best_seg = g;
        }
      }
      if (best_seg < 0) {
        ++untied;
        continue;
      }
      scene::TieRecord t;
      t.slave = node;
      for (int k = 0; k < 4; ++k) t.master[k] = seg[4 * best_seg + k];
      quadShape(best.xi, best.eta, t.N);
      for (int a = 0; a < 3; ++a) t.offset[a] = mesh.x[3 * node + a] - best.c[a];
      ties.push_back(t);
    }
    if (untied > 0)
      throw io::DeckError(
          s.deck_path + ":1:1: error: tied '" + def.name + "': " + std::to_string(untied) + " of " +
          std::to_string(s.node_sets[def.node_set].nodes.size()) + " nodes of set '" +
          s.node_sets[def.node_set].name + "' lie on no face of part '" +
          s.parts[def.surface].name + "' within the tolerance " + std::to_string(tol) + " m");
  }
  return out;
}

std::string LimitingSlave::describe() const {
  if (id < 0) return "";
  if (contact.empty()) return "node " + std::to_string(id) + " of a tied contact";
  return std::string(particle ? "particle " : "node ") + std::to_string(id) + " in contact '" +
         contact + "'";
}

void TiedContact::addForces(const NodeState& nodes, Real dt_est, Array<Real>& node_force,
                            Real& dt_limit, LimitingSlave& limiting) {
  // Ties: a spring from each tied node to its surface point (plus the initial offset). The
  // force lies along the separation, so force and moment balance exactly between the node and
  // the segment's nodes (the point is sum N_a x_a).
  if (ties_.empty()) return;
  const auto x = hostRead(nodes.position());
  const auto mass = hostRead(nodes.mass());
  auto force = hostEdit(node_force);
  for (Tie& t : ties_) {
    const Real ms = mass[t.slave];
    Real mm = 0.0, d[3];
    for (int a = 0; a < 3; ++a) {
      Real xc = t.offset[a];
      for (int k = 0; k < 4; ++k) xc += t.N[k] * x[3 * t.master[k] + a];
      d[a] = xc - x[3 * t.slave + a];
    }
    for (int k = 0; k < 4; ++k) mm += t.N[k] * mass[t.master[k]];
    if (!(ms > 0.0 && mm > 0.0)) continue;
    const Real mstar = ms * mm / (ms + mm);
    if (t.stiffness == 0.0) t.stiffness = t.scale * mstar / (dt_est * dt_est);
    const Real lim = std::sqrt(t.scale * mstar / t.stiffness);
    if (lim < dt_limit) {
      dt_limit = lim;
      limiting = {"", false, t.slave};
    }
    for (int a = 0; a < 3; ++a) {
      const Real f = t.stiffness * d[a];
      force[3 * t.slave + a] += f;
      for (int k = 0; k < 4; ++k) force[3 * t.master[k] + a] -= t.N[k] * f;
    }
  }
}

}  // namespace ejecta::contact
