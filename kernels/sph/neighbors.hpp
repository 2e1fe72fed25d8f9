/// \file
/// Neighbour-list kernels: a query over one uniform cell grid per smoothing-length level, the
/// count and fill passes, and the per-particle budget (keep the closest). Device-safe; the grids
/// are built on the host (core/sph/neighbor_search.cpp).
#pragma once

#include <cmath>

#include "backends/macros.hpp"
#include "backends/types.hpp"
#include "backends/view.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::sph {

/// Smoothing-length levels; the grids are twice as many: free and bonded particles of a level
/// are binned apart, so a bonded particle's query never visits a bonded cell.
inline constexpr int kHLevels = 8;
inline constexpr int kMaxLevels = 2 * kHLevels;

/// ParticleStatus kParticleBonded (core/fields/particle_state.hpp): rides on a parent element.
inline constexpr std::uint8_t kBondedStatus = 1;
/// ParticleStatus kParticleBorn: made by this pass's conversion (no material step yet).
inline constexpr std::uint8_t kBornStatus = 3;
/// ParticleStatus kParticleDead: a point mass out of the SPH sums (neither binned nor listed).
inline constexpr std::uint8_t kDeadStatus = 2;

/// Periodic axes: positions live in [lo, lo + len) and pair separations take the nearest image.
struct Periodic {
  int on[3];
  Real lo[3], len[3];
  EJ_FORCEINLINE void nearestImage(Real d[3]) const {
    for (int a = 0; a < 3; ++a)
      if (on[a]) d[a] -= len[a] * std::floor(d[a] / len[a] + 0.5);
  }
};

/// Symmetry planes, at most one per axis: the material lies on the `side` (+1 or -1) of
/// x_a = at_a, and each plane reflects every particle into a mirror image (position and normal
/// velocity reflected, the stress's shear components across the plane negated). With any plane
/// on, a neighbour-list entry is 8 j + m: neighbour j seen through the planes of the bits of m
/// (0: j itself), so a pair with an image is an ordinary listed pair and a particle may list
/// its own image. Images are never stored; nothing is written to them.
struct Mirror {
  int on[3];
  Real at[3];
  Real side[3];
  EJ_INLINE bool any() const { return on[0] | on[1] | on[2]; }
  /// Bits of the planes a position lies within distance R of.
  EJ_INLINE int near(const Real p[3], Real R) const {
    int m = 0;
    for (int a = 0; a < 3; ++a)
      if (on[a] && std::fabs(p[a] - at[a]) < R) m |= 1 << a;
    return m;
  }
};

/// One level: the particles whose h lies in [h_min 2^l, h_min 2^(l+1)), binned in cubic cells of
/// size (2 hmax + skin) / 2, so a same-level query spans two cells either side. Cell (k_x, k_y,
/// k_z) of the model's grid, k = floor((x - origin) / cell), is local cell k - base: the grid
/// (origin, cell, h levels and hmax from every rank's particles) and the order of items in a
/// cell (global id) are the same on every rank, so the query visits a particle's neighbours in
/// one order on any rank count (D-64); a rank's grid covers only its particles.
struct GridLevel {
  Real origin[3];
  Real cell[3];  ///< cubic, except along periodic axes (len / dims)
  Index base[3];
  Index dims[3];
  Real hmax;
  int bonded;               ///< 1: the level's particles are bonded
  View<const Index> start;  ///< cells + 1 offsets into items
  View<const Index> items;  ///< particle indices, cell by cell, by global id within a cell
  /// Local cell of coordinate p along axis a, unclamped.
  EJ_INLINE Real cellOf(Real p, int a) const {
    return std::floor((p - origin[a]) / cell[a]) - Real(base[a]);
  }
};

/// Pairs (i, j) with |x_i - x_j| < h_i + h_j + skin (the support of h_ij = (h_i + h_j)/2 is
/// 2 h_ij, plus the Verlet skin), visited level by level, cell by cell: a fixed order. Pairs of
/// two bonded particles are never formed (their parents' elements interact through the mesh):
/// a bonded particle lists free neighbours only, and one with no free particle near costs its
/// cell-range test alone.
/// The semi-axis tensor of a pair of ellipsoidal-h particles, (H_i + H_j)/2 with H = h S
/// (6 components; S: `shape`, 6 per particle); sh: the signs of j's shear components xy, yz,
/// zx (its image through symmetry planes flips those across a reflected axis). The kernels'
/// support and the lists' test both take it from here.
EJ_FORCEINLINE void pairSemiAxes(const Real* h, const Real* shape, Index i, Index j,
                                 const Real sh[3], Real H[6]) {
  const Real *Si = &shape[6 * i], *Sj = &shape[6 * j];
  const Real hi = 0.5 * h[i], hj = 0.5 * h[j];
  for (int k = 0; k < 3; ++k) H[k] = hi * Si[k] + hj * Sj[k];
  for (int k = 3; k < 6; ++k) H[k] = hi * Si[k] + hj * sh[k - 3] * Sj[k];
}

/// The shortest semi-axis of an ellipsoidal h: h times S's least eigenvalue.
EJ_INLINE Real shortestSemiAxis(Real h, const Real S[6]) {
  math::Sym s;
  for (int k = 0; k < 6; ++k) s.c[k] = S[k];
  Real w[3];
  math::eigenvalues(s, w);
  return h * w[2];
}

struct NeighborQuery {
  View<const Real> x;
  View<const Real> h;
  View<const std::uint8_t> status;  ///< empty: no bonded particles
  GridLevel level[kMaxLevels];
  int levels;
  Real skin;
  Periodic periodic;
  Mirror mirror;
  Real hmax = 0;  ///< the largest h over the levels (the reach of a mirror test)
  /// With ellipsoidal h (else empty): the shapes S (6 per particle; semi-axis tensor h S) and
  /// each particle's shortest semi-axis. A candidate within the sphere is then kept only if
  /// |H_ij^-1 d| < 2 + skin / a, H_ij = (H_i + H_j)/2 and a = the mean of the two shortest
  /// semi-axes (no larger than H_ij's shortest): every separation within skin of the pair's
  /// support ellipsoid passes, so the Verlet argument holds as for the sphere (with the
  /// staleness counting the change of H, NeighborSearch::motion).
  View<const Real> shape, short_axis;

  /// visit(entry, r2) for each neighbour within reach, entry = j (no symmetry plane) or 8 j + m
  /// (Mirror): the real neighbours first, then those seen through each set of planes i is near.
  template <class Visit>
  EJ_INLINE void forEach(Index i, Visit& visit) const {
    if (!status.empty() && status[i] == kDeadStatus) return;
    const Real pi[3] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    if (!mirror.any()) {
      forEachFrom(i, pi, 0, visit);
      return;
    }
    const int near = mirror.near(pi, h[i] + hmax + skin);
    for (int m = 0; m < 8; ++m) {
      if ((m & near) != m) continue;
      // Neighbours of i's reflection through the planes of m are i's neighbours' images.
      Real p[3] = {pi[0], pi[1], pi[2]};
      for (int a = 0; a < 3; ++a)
        if ((m >> a) & 1) p[a] = 2.0 * mirror.at[a] - p[a];
      forEachFrom(i, p, m, visit);
    }
  }

  /// The particles within reach of point p (i's position or its reflection through the planes
  /// of m), as entries of m.
  template <class Visit>
  EJ_INLINE void forEachFrom(Index i, const Real p[3], int m, Visit& visit) const {
    const Real hi = h[i];
    const bool bonded_i = !status.empty() && status[i] == kBondedStatus;
    for (int l = 0; l < levels; ++l) {
      const GridLevel& g = level[l];
      if (bonded_i && g.bonded) continue;
      const Real R = hi + g.hmax + skin;
      Index lo[3], up[3];
      bool empty = false;
      for (int a = 0; a < 3; ++a) {
        Real fl = g.cellOf(p[a] - R, a);
        Real fu = g.cellOf(p[a] + R, a);
        if (periodic.on[a]) {
          // Cells wrap; a range as wide as the box visits every cell once.
          if (fu - fl + 1.0 >= Real(g.dims[a])) {
            fl = 0.0;
            fu = Real(g.dims[a] - 1);
          }
        } else {
          if (fl < 0.0) fl = 0.0;
          if (fu > Real(g.dims[a] - 1)) fu = Real(g.dims[a] - 1);
        }
        lo[a] = static_cast<Index>(fl);
        up[a] = static_cast<Index>(fu);
        if (fu < fl) empty = true;
      }
      if (empty) continue;
      if (!(periodic.on[0] | periodic.on[1] | periodic.on[2])) {
        forEachInRows(i, p, m, hi, R, g, lo, up, visit);
        continue;
      }
      auto wrap = [&g](Index c, int a) {
        const Index n = g.dims[a];
        return c < 0 ? c + n : (c >= n ? c - n : c);
      };
      for (Index cz = lo[2]; cz <= up[2]; ++cz)
        for (Index cy = lo[1]; cy <= up[1]; ++cy)
          for (Index cx = lo[0]; cx <= up[0]; ++cx) {
            const Index c = (wrap(cz, 2) * g.dims[1] + wrap(cy, 1)) * g.dims[0] + wrap(cx, 0);
            visitItems(i, p, m, hi, g.start[c], g.start[c + 1], g, visit);
          }
    }
  }

  /// One level without periodic axes, row by row (fixed cz, cy): a row whose slab lies farther
  /// than R from p is skipped and the others are cut to the cells the sphere of radius R meets,
  /// whose items are one contiguous run (cells of a row are consecutive). The cells left out
  /// hold no particle within reach, so the visits and their order are those of the whole
  /// (lo..up)^3 block. Distances are taken in cell units with a margin of 1e-6 cell, far above
  /// the rounding of p's or a particle's cell coordinate, so no pair within reach is cut.
  template <class Visit>
  EJ_INLINE void forEachInRows(Index i, const Real p[3], int m, Real hi, Real R, const GridLevel& g,
                               const Index lo[3], const Index up[3], Visit& visit) const {
    constexpr Real kMargin = 1e-6;
    Real u[3];
    for (int a = 0; a < 3; ++a) u[a] = (p[a] - g.origin[a]) / g.cell[a] - Real(g.base[a]);
    // Gap from p to the slab [c, c + 1) of axis a, in metres (0 inside), less the margin.
    auto gap = [&](Index c, int a) {
      Real d = u[a] < Real(c) ? Real(c) - u[a] : u[a] - Real(c + 1);
      d -= kMargin;
      return d > 0.0 ? d * g.cell[a] : 0.0;
    };
    const Real R2 = R * R;
    const Real inv_cell_x = 1.0 / g.cell[0];  // (the margin covers its rounding)
    // Empty stretches are passed over before any arithmetic: the items of cells a .. b are
    // start[a] .. start[b + 1], so a slab's or a row's cells hold none when the two are equal
    // (a sparse level, or a large particle's query of a small-h level, has mostly such rows).
    const Index* start = g.start.data();
    for (Index cz = lo[2]; cz <= up[2]; ++cz) {
      const Index slab = cz * g.dims[1];
      if (start[(slab + lo[1]) * g.dims[0] + lo[0]] ==
          start[(slab + up[1]) * g.dims[0] + up[0] + 1])
        continue;
      const Real gz = gap(cz, 2);
      const Real rz2 = R2 - gz * gz;
      if (!(rz2 > 0.0)) continue;
      for (Index cy = lo[1]; cy <= up[1]; ++cy) {
        const Index row = (slab + cy) * g.dims[0];
        if (start[row + lo[0]] == start[row + up[0] + 1]) continue;
        const Real gy = gap(cy, 1);
        const Real w2 = rz2 - gy * gy;
        if (!(w2 > 0.0)) continue;
        const Real w = std::sqrt(w2) * inv_cell_x;
        Real fl = std::floor(u[0] - w - kMargin), fu = std::floor(u[0] + w + kMargin);
        const Index x0 = fl > Real(lo[0]) ? static_cast<Index>(fl) : lo[0];
        const Index x1 = fu < Real(up[0]) ? static_cast<Index>(fu) : up[0];
        if (x1 < x0) continue;
        visitItems(i, p, m, hi, start[row + x0], start[row + x1 + 1], g, visit);
      }
    }
  }

  /// The candidates g.items[k0 .. k1) of point p: those within h_i + h_j + skin (and, with
  /// ellipsoidal h, within the pair's ellipsoid). The spherical test is branch-free: every
  /// candidate goes to visit(entry, r2, in) with `in` its verdict (a visitor counts or keeps it
  /// without a jump that a candidate's 30-60 % odds would mispredict).
  template <class Visit>
  EJ_INLINE void visitItems(Index i, const Real p[3], int m, Real hi, Index k0, Index k1,
                            const GridLevel& g, Visit& visit) const {
    const Real xi = p[0], yi = p[1], zi = p[2];
    const bool encode = mirror.any();
    const bool wraps = periodic.on[0] | periodic.on[1] | periodic.on[2];
    if (!shape.empty() || wraps) {
      for (Index k = k0; k < k1; ++k) {
        const Index j = g.items[k];
        if (j == i && m == 0) continue;
        Real d[3] = {xi - x[3 * j], yi - x[3 * j + 1], zi - x[3 * j + 2]};
        periodic.nearestImage(d);
        const Real r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const Real rc = hi + h[j] + skin;
        if (!(r2 < rc * rc)) continue;
        if (!shape.empty() && !withinEllipsoid(i, j, m, d)) continue;
        visit(encode ? 8 * j + m : j, r2, true);
      }
      return;
    }
    const Index self = m == 0 ? i : Index(-1);  // (an image of i is its own neighbour)
    for (Index k = k0; k < k1; ++k) {
      const Index j = g.items[k];
      const Real dx = xi - x[3 * j], dy = yi - x[3 * j + 1], dz = zi - x[3 * j + 2];
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real rc = hi + h[j] + skin;
      visit(encode ? 8 * j + m : j, r2, (r2 < rc * rc) & (j != self));
    }
  }

  /// The ellipsoidal test of a candidate (see `shape`): d = p - x_j with p i's position
  /// reflected through the planes of m; the pair's separation is d reflected back, and j's
  /// image has its shear components' signs changed as the kernels take them.
  EJ_INLINE bool withinEllipsoid(Index i, Index j, int m, const Real d[3]) const {
    Real f[3], e[3];
    for (int a = 0; a < 3; ++a) f[a] = (m >> a) & 1 ? -1.0 : 1.0, e[a] = f[a] * d[a];
    const Real sh[3] = {f[0] * f[1], f[1] * f[2], f[2] * f[0]};
    Real H[6], A[6], u[3];
    pairSemiAxes(h.data(), shape.data(), i, j, sh, H);
    // |H^-1 e|^2 = |adj(H) e|^2 / det^2
    const Real det = math::symAdjugate(H, A);
    math::symApply(A, e, u);
    const Real reach = 2.0 + 2.0 * skin / (short_axis[i] + short_axis[j]);
    return u[0] * u[0] + u[1] * u[1] + u[2] * u[2] < reach * reach * det * det;
  }
};

/// Writes a particle's candidates at list[0 .. room) in the query's order and counts them all
/// (n): every candidate is written at n and kept by advancing n, and one that finds the list
/// full goes to a sink instead of the next particle's list.
struct ListWriter {
  Index* list;
  Index room;
  Index n;
  Index sink;
  EJ_INLINE void operator()(Index j, Real, bool in) {
    const bool full = n >= room;
    (full ? &sink : list)[full ? 0 : n] = j;  // (no offset from a null list)
    n += in;
  }
};

/// Particles per block of the list's layout: a block's lists lie one after another in its own
/// stretch of the list (block_begin[b] .. block_begin[b + 1]), so one query pass writes them
/// without a count pass before it (NeighborSearch::build).
inline constexpr Index kListBlock = 64;

/// One query pass over a block of particles: each particle's list starts where the last one's
/// ended (offset), holds at most its budget, and count[i] becomes the candidates found (all of
/// them, also those left out by the budget or by a full block). block_need[b] is the room the
/// block's lists wanted: more than its stretch means the block must be laid out again.
/// A particle over its budget keeps its first candidates here; KeepClosest replaces them.
struct FillListBlocks {
  NeighborQuery q;
  View<const Index> part;
  View<const Index> part_memory;
  View<const Index> block_begin;  ///< blocks + 1
  Index listed;                   ///< particles with lists: 0 .. listed
  View<Index> list;
  View<Index> offset;
  View<Index> count;
  View<Index> block_need;

  EJ_HD void operator()(Index b) const {
    const Index i0 = b * kListBlock;
    const Index i1 = i0 + kListBlock < listed ? i0 + kListBlock : listed;
    Index pos = block_begin[b];
    const Index end = block_begin[b + 1];
    for (Index i = i0; i < i1; ++i) {
      const Index mem = part_memory[part[i]];
      const Index left = end > pos ? end - pos : 0;
      // (a full block writes nothing: every candidate goes to the sink)
      ListWriter w{left > 0 ? list.data() + pos : nullptr, left < mem ? left : mem, 0, 0};
      q.forEach(i, w);
      offset[i] = pos;
      count[i] = w.n;
      pos += w.n < mem ? w.n : mem;
    }
    block_need[b] = pos - block_begin[b];
  }
};

/// The lists of the particles over their budget (over[k], candidates count[i] > budget): the
/// candidates again, the `memory` closest kept (ties by global id) in a max-heap in the list
/// itself (their squared distances in scratch at scratch_offset[k], `memory` per particle),
/// then ordered by (global id, mirror bits); count[i] becomes the budget. So a particle's pair
/// sums add the same terms in the same order on any rank count and after any re-sort
/// (docs/decisions.md D-64).
struct KeepClosest {
  NeighborQuery q;
  View<const Index> over;
  View<const Index> scratch_offset;
  View<const Index> part;
  View<const Index> part_memory;
  View<const GlobalId> gid;
  View<const Index> offset;
  View<Real> dist2;
  View<Index> list;
  View<Index> count;

  EJ_HD void operator()(Index k) const {
    const Index i = over[k];
    const Index mem = part_memory[part[i]];
    const Key key{gid.empty() ? nullptr : gid.data(), q.mirror.any()};
    HeapWriter w{list.data() + offset[i], dist2.data() + scratch_offset[k], mem, 0, {key}};
    q.forEach(i, w);
    // In key order: the keys into the distances' place (done with; exact as doubles below
    // 2^53) for a sort without indirection.
    for (Index m = 0; m < mem; ++m) w.d[m] = static_cast<Real>(key(w.l[m]));
    shellSort(w.l, w.d, mem);
    count[i] = mem;
  }

  /// An entry's rank-independent name: the global id of j (its index without ids), times 8 plus
  /// the mirror bits when entries carry them.
  struct Key {
    const GlobalId* gid;
    bool encode;
    EJ_INLINE GlobalId operator()(Index entry) const {
      const Index j = encode ? entry / 8 : entry;
      const GlobalId g = gid ? gid[j] : GlobalId(j);
      return encode ? 8 * g + entry % 8 : g;
    }
  };
  /// (r2, key) lexicographic order: a strict total order, so the kept set is unique.
  struct Farther {
    Key key;
    /// Entry ea at squared distance da lies farther than eb at db.
    EJ_INLINE bool operator()(Real da, Index ea, Real db, Index eb) const {
      return da > db || (da == db && key(ea) > key(eb));
    }
    EJ_INLINE bool operator()(const Index* l, const Real* d, Index a, Index b) const {
      return (*this)(d[a], l[a], d[b], l[b]);
    }
  };
  EJ_INLINE static void swapAt(Index* l, Real* d, Index a, Index b) {
    const Index tl = l[a];
    l[a] = l[b];
    l[b] = tl;
    const Real td = d[a];
    d[a] = d[b];
    d[b] = td;
  }
  /// Max-heap sift-down of entry `root` among the first n under `greater`.
  template <class Greater>
  EJ_INLINE static void siftDown(Index* l, Real* d, Index root, Index n, Greater greater) {
    for (;;) {
      Index big = root;
      const Index c1 = 2 * root + 1, c2 = 2 * root + 2;
      if (c1 < n && greater(l, d, c1, big)) big = c1;
      if (c2 < n && greater(l, d, c2, big)) big = c2;
      if (big == root) return;
      swapAt(l, d, root, big);
      root = big;
    }
  }
  /// Entries l by ascending key d (distinct keys), shell sort with Ciura's gaps extended by
  /// 2.25x: about n^1.3 comparisons, in place (an insertion sort was O(n^2) and took three
  /// quarters of the list build of a mixed-h scene, whose large-h particles each keep 250 of
  /// thousands of candidates).
  EJ_INLINE static void shellSort(Index* l, Real* d, Index n) {
    constexpr Index kGaps[] = {8929, 3968, 1750, 701, 301, 132, 57, 23, 10, 4, 1};
    for (const Index gap : kGaps) {
      if (gap >= n) continue;
      for (Index k = gap; k < n; ++k) {
        const Real dk = d[k];
        const Index lk = l[k];
        Index m = k;
        for (; m >= gap && d[m - gap] > dk; m -= gap) {
          d[m] = d[m - gap];
          l[m] = l[m - gap];
        }
        d[m] = dk;
        l[m] = lk;
      }
    }
  }
  /// The k closest candidates in a max-heap by (distance, key): the first k fill it (made a
  /// heap when full), and each later one closer than the top replaces it.
  struct HeapWriter {
    Index* l;
    Real* d;
    Index k;
    Index n;
    Farther farther;
    EJ_INLINE void operator()(Index j, Real r2, bool in) {
      if (!in || k == 0) return;
      if (n < k) {
        l[n] = j, d[n] = r2;
        if (++n == k)
          for (Index r = k / 2; r-- > 0;) siftDown(l, d, r, k, farther);
        return;
      }
      if (farther(d[0], l[0], r2, j)) {
        l[0] = j, d[0] = r2;
        siftDown(l, d, 0, k, farther);
      }
    }
  };
};

}  // namespace ejecta::sph
