/// \file
/// Butterfly soil hemisphere with a conforming cylindrical charge, and the V-plate.
///
/// Layout of the butterfly mesh:
/// - core: the box [-w, w]^2 x [-d, 0] of cubes of edge h;
/// - column: the square [-b, b]^2 (b the smallest multiple of h with b >= r + h) through the
///   core's depth carries an O-grid in x, y: an inner square of half-width r/2, a ring out to
///   the charge circle, a ring out to the column's square (whose nodes are the core lattice's);
///   the charge is the inner square and first ring between the burial depth and its bottom.
///   The circle's radius is raised so the polygon it becomes has the circle's area (so the
///   charge volume is pi D^2 H / 4 exactly);
/// - shell: every outer face of the core but the surface is extruded to the hemisphere of
///   radius R along p -> R p / |p|, in layers growing geometrically from h to about max_size.
///   Cylindrical bed: the core's bottom goes straight down to the floor, and the sides of the
///   core and of that prism radially (z kept) to the wall.
/// Nodes are merged by position, so blocks conform wherever they meet.
#include "core/scene/buried_charge_mesh.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace ejecta::scene {

namespace {

using P3 = std::array<Real, 3>;

/// Nodes merged by position (quantised to `tol`), hexahedra with positive orientation.
class HexBuilder {
 public:
  HexBuilder(Mesh& mesh, Real tol) : mesh_(mesh), tol_(tol) {}
  Index node(const P3& p) {
    const Key k{std::llround(p[0] / tol_), std::llround(p[1] / tol_), std::llround(p[2] / tol_)};
    auto [it, fresh] = ids_.try_emplace(k, mesh_.nodeCount());
    if (fresh) mesh_.x.insert(mesh_.x.end(), p.begin(), p.end());
    return it->second;
  }
  /// Corners in the box order (0-1-2-3 one face, 4-7 the opposite one); flipped if the
  /// orientation came out negative.
  void hex(const P3 (&c)[8], Index part) {
    Index id[8];
    for (int k = 0; k < 8; ++k) id[k] = node(c[k]);
    P3 e1, e2, e3;
    for (int a = 0; a < 3; ++a) {
      e1[a] = c[1][a] - c[0][a];
      e2[a] = c[3][a] - c[0][a];
      e3[a] = c[4][a] - c[0][a];
    }
    const Real det = e1[0] * (e2[1] * e3[2] - e2[2] * e3[1]) -
                     e1[1] * (e2[0] * e3[2] - e2[2] * e3[0]) +
                     e1[2] * (e2[0] * e3[1] - e2[1] * e3[0]);
    if (det < 0.0) {
      std::swap(id[1], id[3]);
      std::swap(id[5], id[7]);
    }
    mesh_.conn.insert(mesh_.conn.end(), id, id + 8);
    mesh_.part.push_back(part);
  }

 private:
  struct Key {
    long long x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      return std::hash<long long>()(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
    }
  };
  Mesh& mesh_;
  Real tol_;
  std::unordered_map<Key, Index, Hash> ids_;
};

Index multipleOf(Real v, Real h, const char* key) {
  const Real n = v / h;
  if (std::fabs(n - std::round(n)) > 1e-6 || std::round(n) < 1)
    throw std::invalid_argument(std::string(key) + " must be a positive multiple of core_size");
  return static_cast<Index>(std::lround(n));
}

/// 2-D quads of the column's O-grid; charge marks the inner square and first ring.
struct Quad2 {
  std::array<Real, 2> c[4];
  bool charge;
};

std::vector<Quad2> columnGrid(Real b, Index m, Real r) {
  const Index per = 4 * m;
  auto outer = [&](Index s) -> std::array<Real, 2> {
    s %= per;
    const Index side = s / m, t = s % m;
    const Real u = -b + 2.0 * b * Real(t) / Real(m);
    switch (side) {
      case 0:
        return {b, u};
      case 1:
        return {-u, b};
      case 2:
        return {-b, -u};
      default:
        return {u, -b};
    }
  };
  // Circle points in the directions of the outer square's nodes, radius raised so that the
  // polygon has the circle's area.
  Real area_unit = 0.0;
  std::vector<std::array<Real, 2>> dir(per);
  for (Index s = 0; s < per; ++s) {
    const auto p = outer(s);
    const Real len = std::hypot(p[0], p[1]);
    dir[s] = {p[0] / len, p[1] / len};
  }
  for (Index s = 0; s < per; ++s) {
    const auto& a = dir[s];
    const auto& q = dir[(s + 1) % per];
    area_unit += 0.5 * (a[0] * q[1] - a[1] * q[0]);
  }
  const Real rc = r * std::sqrt(std::numbers::pi / area_unit);
  const Real c = 0.5 * r;
  auto circle = [&](Index s) -> std::array<Real, 2> {
    const auto& d = dir[s % per];
    return {rc * d[0], rc * d[1]};
  };
  auto inner = [&](Index s) -> std::array<Real, 2> {
    const auto p = outer(s);
    return {p[0] * c / b, p[1] * c / b};
  };
  auto lerp = [](const std::array<Real, 2>& a, const std::array<Real, 2>& q, Real t) {
    return std::array<Real, 2>{a[0] + t * (q[0] - a[0]), a[1] + t * (q[1] - a[1])};
  };
  std::vector<Quad2> quads;
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < m; ++i) {
      auto g = [&](Index a, Index q) {
        return std::array<Real, 2>{-c + 2.0 * c * Real(a) / Real(m),
                                   -c + 2.0 * c * Real(q) / Real(m)};
      };
      quads.push_back({{g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)}, true});
    }
  const Index n1 =
      std::max<Index>(2, static_cast<Index>(std::lround((rc - c) / (2.0 * c / Real(m)))));
  const Index n2 =
      std::max<Index>(1, static_cast<Index>(std::lround((b - rc) / (2.0 * b / Real(m)))));
  for (Index s = 0; s < per; ++s)
    for (Index l = 0; l < n1 + n2; ++l) {
      auto at = [&](Index ss, Index ll) {
        return ll <= n1 ? lerp(inner(ss), circle(ss), Real(ll) / Real(n1))
                        : lerp(circle(ss), outer(ss), Real(ll - n1) / Real(n2));
      };
      quads.push_back({{at(s, l), at(s + 1, l), at(s + 1, l + 1), at(s, l + 1)}, l < n1});
    }
  return quads;
}

/// Fractions 0 = t_0 < ... < t_L = 1 of a length split into layers growing geometrically from
/// h to about h_max (sizes h g^l, g^(L-1) = h_max / h), the fewest layers that reach it.
std::vector<Real> gradedFractions(Real h, Real h_max, Real length) {
  for (Index L = 1;; ++L) {
    const Real g = L > 1 ? std::pow(h_max / h, 1.0 / Real(L - 1)) : 1.0;
    Real sum = 0.0;
    for (Index l = 0; l < L; ++l) sum += h * std::pow(g, Real(l));
    if (sum >= length || L > 10000) {
      std::vector<Real> t{0.0};
      Real acc = 0.0;
      for (Index l = 0; l < L; ++l) {
        acc += h * std::pow(g, Real(l));
        t.push_back(acc / sum);
      }
      t.back() = 1.0;
      return t;
    }
  }
}

}  // namespace

Index appendButterfly(Mesh& mesh, const ButterflySpec& sp) {
  const Real h = sp.core_size, w = sp.core_half_width, d = sp.core_depth, R = sp.radius;
  const Index nxy = multipleOf(2.0 * w, h, "2 x core_half_width");
  const Index nz = multipleOf(d, h, "core_depth");
  if (sp.cylinder && !(std::sqrt(2.0) * w < 0.8 * R))
    throw std::invalid_argument("radius must exceed 1.25 x the core's corner distance (" +
                                std::to_string(1.25 * std::sqrt(2.0) * w) + " m)");
  if (sp.cylinder && !(sp.depth >= d + h))
    throw std::invalid_argument("depth must exceed core_depth by at least core_size");
  if (!sp.cylinder && !(std::sqrt(2.0 * w * w + d * d) < 0.8 * R))
    throw std::invalid_argument("radius must exceed 1.25 x the core's corner distance (" +
                                std::to_string(1.25 * std::sqrt(2.0 * w * w + d * d)) + " m)");
  if (!(sp.max_size >= h)) throw std::invalid_argument("max_size must not be below core_size");
  const Real r = 0.5 * sp.charge_diameter;
  const bool charge = sp.charge_part.has_value();
  Index col_lo = nxy, col_hi = -1, m = 0, k_top = -1, k_bot = -1;
  Real b = 0.0;
  if (charge) {
    b = h * std::ceil((r + h) / h - 1e-9);
    m = static_cast<Index>(std::lround(2.0 * b / h));
    if (!(b <= w - h))
      throw std::invalid_argument(
          "the charge (diameter + 2 core cells of margin) must fit inside "
          "the core: raise core_half_width");
    col_lo = static_cast<Index>(std::lround((w - b) / h));
    col_hi = col_lo + m;  // lattice columns [col_lo, col_hi) in x and y hold the O-grid
    const Index kd = multipleOf(sp.depth_of_burial, h, "depth_of_burial");
    const Index kh = multipleOf(sp.charge_height, h, "charge_height");
    if (kd + kh >= nz)
      throw std::invalid_argument("the charge must end above the core's bottom: raise core_depth");
    k_top = nz - kd;  // lattice z levels 0 (bottom, z = -d) .. nz (surface)
    k_bot = k_top - kh;
  }
  HexBuilder B(mesh, 1e-6 * h);
  Index soil = 0;
  const Index elements0 = mesh.elementCount();
  auto lattice = [&](Index i, Index j, Index k) -> P3 {
    return {-w + h * Real(i), -w + h * Real(j), -d + h * Real(k)};
  };
  auto inColumn = [&](Index i, Index j) {
    return i >= col_lo && i < col_hi && j >= col_lo && j < col_hi;
  };
  // Core cubes outside the column.
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < nxy; ++j)
      for (Index i = 0; i < nxy; ++i) {
        if (inColumn(i, j)) continue;
        const P3 c[8] = {lattice(i, j, k),
                         lattice(i + 1, j, k),
                         lattice(i + 1, j + 1, k),
                         lattice(i, j + 1, k),
                         lattice(i, j, k + 1),
                         lattice(i + 1, j, k + 1),
                         lattice(i + 1, j + 1, k + 1),
                         lattice(i, j + 1, k + 1)};
        B.hex(c, sp.soil_part);
      }
  // The column's O-grid through the core's depth.
  std::vector<Quad2> column;
  if (charge) {
    column = columnGrid(b, m, r);
    for (Index k = 0; k < nz; ++k) {
      const Real z0 = -d + h * Real(k), z1 = z0 + h;
      const bool in_charge_layer = k >= k_bot && k < k_top;
      for (const Quad2& q : column) {
        P3 c[8];
        for (int v = 0; v < 4; ++v) {
          c[v] = {q.c[v][0], q.c[v][1], z0};
          c[v + 4] = {q.c[v][0], q.c[v][1], z1};
        }
        B.hex(c, q.charge && in_charge_layer ? *sp.charge_part : sp.soil_part);
      }
    }
  }
  // Shell: the outer faces of the core (4 sides and the bottom) extruded to the hemisphere,
  // or, for a cylindrical bed, the bottom straight down to the bed's floor and the sides of the
  // core and that prism radially to the wall (mapping the bottom onto the disc would unfold the
  // square's corners to 180 degrees).
  const std::vector<Real> t = gradedFractions(h, sp.max_size, R - w);
  const Index L = static_cast<Index>(t.size()) - 1;
  auto shell = [&](const P3& p, Index l) -> P3 {
    P3 q;
    if (sp.cylinder) {
      const Real rxy = std::hypot(p[0], p[1]);
      q = {R * p[0] / rxy, R * p[1] / rxy, p[2]};
    } else {
      const Real len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      q = {R * p[0] / len, R * p[1] / len, R * p[2] / len};
    }
    for (int a = 0; a < 3; ++a) q[a] = p[a] + t[l] * (q[a] - p[a]);
    return q;
  };
  auto extrude = [&](const P3(&f)[4]) {
    for (Index l = 0; l < L; ++l) {
      const P3 c[8] = {shell(f[0], l),     shell(f[1], l),     shell(f[2], l),
                       shell(f[3], l),     shell(f[0], l + 1), shell(f[1], l + 1),
                       shell(f[2], l + 1), shell(f[3], l + 1)};
      B.hex(c, sp.soil_part);
    }
  };
  // The core's bottom faces (lattice and column O-grid), at z = -d.
  std::vector<std::array<P3, 4>> bottom;
  for (Index j = 0; j < nxy; ++j)
    for (Index i = 0; i < nxy; ++i)
      if (!inColumn(i, j))
        bottom.push_back({lattice(i, j, 0), lattice(i + 1, j, 0), lattice(i + 1, j + 1, 0),
                          lattice(i, j + 1, 0)});
  for (const Quad2& q : column) {
    std::array<P3, 4> f;
    for (int v = 0; v < 4; ++v) f[v] = {q.c[v][0], q.c[v][1], -d};
    bottom.push_back(f);
  }
  // z levels of the side faces: the core's lattice, and below it the cylinder's bottom prism.
  std::vector<Real> zs;
  if (sp.cylinder) {
    const std::vector<Real> tb = gradedFractions(h, sp.max_size, sp.depth - d);
    for (std::size_t l = tb.size() - 1; l > 0; --l) zs.push_back(-d - tb[l] * (sp.depth - d));
    for (const auto& f : bottom)
      for (std::size_t l = 0; l + 1 < tb.size(); ++l) {
        P3 c[8];
        for (int v = 0; v < 4; ++v) {
          c[v] = {f[v][0], f[v][1], -d - tb[l] * (sp.depth - d)};
          c[v + 4] = {f[v][0], f[v][1], -d - tb[l + 1] * (sp.depth - d)};
        }
        B.hex(c, sp.soil_part);
      }
  } else {
    for (const auto& f : bottom) {
      const P3 ff[4] = {f[0], f[1], f[2], f[3]};
      extrude(ff);
    }
  }
  for (Index k = 0; k <= nz; ++k) zs.push_back(-d + h * Real(k));
  for (std::size_t k = 0; k + 1 < zs.size(); ++k)
    for (Index u = 0; u < nxy; ++u) {
      const Real a0 = -w + h * Real(u), a1 = a0 + h, z0 = zs[k], z1 = zs[k + 1];
      const P3 xp[4] = {{w, a0, z0}, {w, a1, z0}, {w, a1, z1}, {w, a0, z1}};
      const P3 xm[4] = {{-w, a0, z0}, {-w, a1, z0}, {-w, a1, z1}, {-w, a0, z1}};
      const P3 yp[4] = {{a0, w, z0}, {a1, w, z0}, {a1, w, z1}, {a0, w, z1}};
      const P3 ym[4] = {{a0, -w, z0}, {a1, -w, z0}, {a1, -w, z1}, {a0, -w, z1}};
      extrude(xp), extrude(xm), extrude(yp), extrude(ym);
    }
  for (Index e = elements0; e < mesh.elementCount(); ++e) soil += mesh.part[e] == sp.soil_part;
  return soil;
}

void appendVPlate(Mesh& mesh, const VPlateSpec& sp, Index part) {
  const Real half = 0.5 * sp.angle_deg * std::numbers::pi / 180.0;  // arm angle from vertical
  const Real cot = std::cos(half) / std::sin(half);
  const Index nx = sp.cells_across % 2 == 0 ? sp.cells_across : sp.cells_across + 1;
  HexBuilder B(mesh, 1e-9 * std::max(sp.span, sp.length));
  auto section = [&](Index i, Index k) -> std::array<Real, 2> {
    const Real x = -0.5 * sp.span + sp.span * Real(i) / Real(nx);
    const Real lower_z = sp.standoff + std::fabs(x) * cot;
    // Upper face: the lower face offset by the thickness along the arm normal; at the apex
    // the two offsets meet on the axis, t / sin(half) above it.
    Real ux, uz;
    if (i == nx / 2) {
      ux = 0.0;
      uz = sp.standoff + sp.thickness / std::sin(half);
    } else {
      const Real sgn = x > 0.0 ? 1.0 : -1.0;
      ux = x - sgn * sp.thickness * std::cos(half);
      uz = lower_z + sp.thickness * std::sin(half);
    }
    const Real f = Real(k) / Real(sp.cells_through);
    return {x + f * (ux - x), lower_z + f * (uz - lower_z)};
  };
  for (Index j = 0; j < sp.cells_along; ++j)
    for (Index i = 0; i < nx; ++i)
      for (Index k = 0; k < sp.cells_through; ++k) {
        const Real y0 = -0.5 * sp.length + sp.length * Real(j) / Real(sp.cells_along);
        const Real y1 = -0.5 * sp.length + sp.length * Real(j + 1) / Real(sp.cells_along);
        const auto a = section(i, k), b = section(i + 1, k), c = section(i + 1, k + 1),
                   e = section(i, k + 1);
        const P3 cc[8] = {{a[0], y0, a[1]}, {b[0], y0, b[1]}, {c[0], y0, c[1]}, {e[0], y0, e[1]},
                          {a[0], y1, a[1]}, {b[0], y1, b[1]}, {c[0], y1, c[1]}, {e[0], y1, e[1]}};
        B.hex(cc, part);
      }
}

}  // namespace ejecta::scene
