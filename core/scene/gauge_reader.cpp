/// \file
/// [[gauge]] tables and the point location they need.
#include "core/scene/gauge_reader.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/scene/deck_lookup.hpp"
#include "kernels/fem/hex8_geometry.hpp"

namespace ejecta::scene {

namespace d = units::dim;

bool hex8NaturalCoordinates(const Real X[8][3], const Real p[3], Real xi[3]) {
  xi[0] = xi[1] = xi[2] = 0.0;
  for (int it = 0; it < 30; ++it) {
    Real N[8], r[3] = {-p[0], -p[1], -p[2]}, J[3][3] = {};
    fem::hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
    for (int I = 0; I < 8; ++I) {
      const Real s[3] = {fem::hex8NodeNatural(I, 0), fem::hex8NodeNatural(I, 1),
                         fem::hex8NodeNatural(I, 2)};
      const Real f[3] = {1.0 + xi[0] * s[0], 1.0 + xi[1] * s[1], 1.0 + xi[2] * s[2]};
      const Real dN[3] = {0.125 * s[0] * f[1] * f[2], 0.125 * f[0] * s[1] * f[2],
                          0.125 * f[0] * f[1] * s[2]};
      for (int a = 0; a < 3; ++a) {
        r[a] += N[I] * X[I][a];
        for (int b = 0; b < 3; ++b) J[a][b] += dN[b] * X[I][a];
      }
    }
    const Real det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                     J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                     J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (!(std::fabs(det) > 0.0)) return false;
    // d = -J^-1 r by Cramer's rule: column b of J replaced by r.
    Real d[3];
    for (int b = 0; b < 3; ++b) {
      Real M[3][3];
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) M[a][c] = c == b ? r[a] : J[a][c];
      d[b] = -(M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
               M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
               M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) /
             det;
    }
    for (int a = 0; a < 3; ++a) xi[a] += d[a];
    if (std::fabs(d[0]) + std::fabs(d[1]) + std::fabs(d[2]) < 1e-13) return true;
    if (std::fabs(xi[0]) + std::fabs(xi[1]) + std::fabs(xi[2]) > 30.0) return false;  // far out
  }
  return false;
}

Index locatePoint(const Mesh& m, const Real p[3], Index only, Real xi_out[3]) {
  for (Index e = 0; e < m.elementCount(); ++e) {
    if (only >= 0 && m.part[e] != only) continue;
    Real X[8][3], lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int I = 0; I < 8; ++I)
      for (int a = 0; a < 3; ++a) {
        X[I][a] = m.x[3 * m.conn[8 * e + I] + a];
        lo[a] = std::min(lo[a], X[I][a]), hi[a] = std::max(hi[a], X[I][a]);
      }
    bool in_box = true;
    for (int a = 0; a < 3; ++a) {
      const Real tol = 1e-9 * (hi[a] - lo[a]);
      in_box = in_box && p[a] >= lo[a] - tol && p[a] <= hi[a] + tol;
    }
    Real xi[3];
    if (!in_box || !hex8NaturalCoordinates(X, p, xi)) continue;
    if (std::max({std::fabs(xi[0]), std::fabs(xi[1]), std::fabs(xi[2])}) > 1.0 + 1e-9) continue;
    for (int a = 0; a < 3; ++a) xi_out[a] = std::clamp(xi[a], -1.0, 1.0);
    return e;
  }
  return -1;
}

void readGauges(io::DeckTable& root, Scene& s) {
  const Mesh& m = s.mesh;
  for (auto& t : root.tableArray("gauge")) {
    Gauge g;
    g.name = t.string("name");
    checkUniqueName(t, s.gauges, g.name);
    if (t.has("point") == t.has("element"))
      t.errorHere("gauge '" + g.name + "' needs exactly one of 'point' or 'element'");
    if (t.has("element")) {
      const std::int64_t e = t.integer("element");
      if (e < 0 || e >= m.elementCount())
        t.error("element", "must lie in [0, " + std::to_string(m.elementCount() - 1) +
                               "] (an index into the mesh: the 'element' cell field in ParaView)");
      g.element = static_cast<Index>(e);
    } else {
      const auto p = t.quantityArray("point", d::Length, 3);
      const Index only = t.has("part") ? findByName(t, "part", s.parts, "part") : -1;
      const Index found = locatePoint(m, p.data(), only, g.xi.data());
      if (found < 0)
        t.error("point", "lies in no element" +
                             (only >= 0 ? " of part '" + s.parts[only].name + "'" : std::string()) +
                             " (a gauge is a tracer in the mesh)");
      g.element = found;
    }
    t.finish();
    s.gauges.push_back(std::move(g));
  }
}

}  // namespace ejecta::scene
