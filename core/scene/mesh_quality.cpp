/// \file
/// Mesh quality measures.
#include "core/scene/mesh_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ejecta::scene {

namespace {
/// The three edge neighbours of each corner, ordered so a cube's corners are all positive.
constexpr int kCornerEdges[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                    {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
constexpr int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                               {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
}  // namespace

Real scaledJacobian(const Mesh& m, Index e, int c) {
  const Real* x0 = &m.x[3 * m.conn[8 * e + c]];
  Real v[3][3], len[3];
  for (int k = 0; k < 3; ++k) {
    const Real* x1 = &m.x[3 * m.conn[8 * e + kCornerEdges[c][k]]];
    for (int a = 0; a < 3; ++a) v[k][a] = x1[a] - x0[a];
    len[k] = std::sqrt(v[k][0] * v[k][0] + v[k][1] * v[k][1] + v[k][2] * v[k][2]);
  }
  const Real det = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1]) -
                   v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0]) +
                   v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
  return det / (len[0] * len[1] * len[2]);
}

std::vector<PartQuality> meshQuality(const Mesh& m, std::size_t parts) {
  std::vector<PartQuality> q(parts);
  for (auto& p : q) {
    p.min_edge = std::numeric_limits<Real>::max();
    p.min_scaled_jacobian = std::numeric_limits<Real>::max();
  }
  for (Index e = 0; e < m.elementCount(); ++e) {
    PartQuality& p = q[m.part[e]];
    ++p.elements;
    for (const auto& ed : kEdges) {
      const Real* a = &m.x[3 * m.conn[8 * e + ed[0]]];
      const Real* b = &m.x[3 * m.conn[8 * e + ed[1]]];
      const Real l = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                               (a[2] - b[2]) * (a[2] - b[2]));
      p.min_edge = std::min(p.min_edge, l);
      p.max_edge = std::max(p.max_edge, l);
    }
    for (int c = 0; c < 8; ++c)
      p.min_scaled_jacobian = std::min(p.min_scaled_jacobian, scaledJacobian(m, e, c));
  }
  return q;
}

}  // namespace ejecta::scene
