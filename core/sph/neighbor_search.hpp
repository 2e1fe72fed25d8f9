/// \file
/// Verlet neighbour lists for SPH particles over one cell grid per smoothing-length level
/// (one query pass into blocks of room, laid out again when a block outgrows it), rebuilt when
/// particles have moved or grown by more than the skin allows. Full lists: each particle owns the
/// list of its neighbours.
#pragma once

#include <vector>

#include "backends/array.hpp"
#include "core/sph/particle_links.hpp"
#include "kernels/sph/neighbors.hpp"

namespace ejecta::sph {

struct NeighborStats {
  Index particles = 0;
  std::int64_t pairs = 0;     ///< sum of kept list lengths
  std::int64_t overflow = 0;  ///< candidates dropped by the budgets
  Index max_count = 0;
  /// The longest list any build wanted (kept + dropped) since the start: the budget
  /// (sph.memory) that would have dropped nothing.
  Index max_wanted = 0;
  int levels = 0;
  std::int64_t builds = 0;
  /// Builds whose lists did not fit their blocks' rooms (D-80): laid out again and written in a
  /// second query pass. This rank's count, for cost studies.
  std::int64_t second_passes = 0;
};

class NeighborSearch {
 public:
  /// Builds the grids and lists for positions x (3 per particle) and smoothing lengths h, with
  /// skin `skin` (m) and the neighbour budget part_memory[part[i]]. `status` (one per particle,
  /// or empty) marks bonded particles, which list free neighbours only. With a symmetry plane
  /// in `mirror`, entries are 8 j + m (kernels/sph/neighbors.hpp Mirror). A list's order is
  /// the query's, which `gid` (global ids; empty: indices) and, on a rank of a distributed run,
  /// `links` (the model's levels and grid) make the same on any rank count. Only the first
  /// `listed` particles (-1: all) get lists: a rank's ghosts are neighbours, never listed.
  template <class Exec>
  void build(const Array<Real>& x, const Array<Real>& h, const Array<Index>& part,
             const Array<std::uint8_t>& status, const Array<GlobalId>& gid,
             const std::vector<Index>& part_memory, Real skin, const Periodic& periodic,
             const Mirror& mirror = Mirror{}, Index listed = -1,
             const ParticleLinks* links = nullptr, const Array<Real>* shape = nullptr);

  /// True when some pair may have come within reach since the last build:
  /// 2 max|x - x_build| + 2 max(h - h_build) >= skin.
  template <class Exec>
  bool stale(const Array<Real>& x, const Array<Real>& h) const {
    return 2.0 * motion<Exec>(x, h, Array<std::uint8_t>{}) >= skin_;
  }
  /// max |x - x_build| + max(h - h_build, 0) over the particles (dead ones, out of the grids,
  /// left out when `status` is given). With ellipsoidal h (`shape`, as given to build()), the
  /// change of the semi-axis tensor h S (Frobenius norm, a bound on how far any point of its
  /// ellipsoid moved) in place of h's growth.
  template <class Exec>
  Real motion(const Array<Real>& x, const Array<Real>& h, const Array<std::uint8_t>& status,
              const Array<Real>* shape = nullptr) const;

  /// Restart archive: the positions and h of the last build and the build count; restore()
  /// rebuilds the same lists from them.
  template <class Ar>
  void archive(Ar& ar) {
    ar("neighbors/x_build", x_build_), ar("neighbors/h_build", h_build_);
    ar("neighbors/shape_build", shape_build_);
    ar.scalar("neighbors/builds", stats_.builds);
  }
  /// Rebuilds the lists of the archived build (after archive() read x_build, h_build, builds).
  template <class Exec>
  void restore(const Array<Index>& part, const Array<std::uint8_t>& status,
               const Array<GlobalId>& gid, const std::vector<Index>& part_memory, Real skin,
               const Periodic& periodic, const Mirror& mirror, Index listed = -1,
               const ParticleLinks* links = nullptr) {
    Array<Real> x("ejecta::sph::x_restore"), h("ejecta::sph::h_restore");
    Array<Real> shape("ejecta::sph::shape_restore");
    deep_copy(x, x_build_);
    deep_copy(h, h_build_);
    deep_copy(shape, shape_build_);
    const std::int64_t builds = stats_.builds;
    build<Exec>(x, h, part, status, gid, part_memory, skin, periodic, mirror, listed, links,
                shape.size() > 0 ? &shape : nullptr);
    stats_.builds = builds;
  }

  /// The positions and smoothing lengths of the last build (3 and 1 per particle).
  const Array<Real>& xBuild() const { return x_build_; }
  const Array<Real>& hBuild() const { return h_build_; }
  /// Those of the particles kept by a rank's share (new k is old order[k]), before restore().
  void keepBuild(const std::vector<Index>& order) {
    auto keep = [&](Array<Real>& a, int stride) {
      const auto old = hostRead(a);
      std::vector<Real> kept;
      kept.reserve(order.size() * static_cast<std::size_t>(stride));
      for (const Index i : order)
        for (int c = 0; c < stride; ++c) kept.push_back(old[stride * i + c]);
      assignFromHost<Real>(a, kept);
    };
    keep(x_build_, 3), keep(h_build_, 1);
    if (shape_build_.size() > 0) keep(shape_build_, 6);
  }
  View<const Index> offsets() const { return offset_.cview(); }
  View<const Index> counts() const { return count_.cview(); }
  /// The counts as an array, for host windows (hostRead).
  const Array<Index>& countArray() const { return count_; }
  View<const Index> list() const { return list_.cview(); }
  const NeighborStats& stats() const { return stats_; }
  /// A rebuild that repeats the last one (dead particles taken out) does not count as a build.
  void uncountBuild() { --stats_.builds; }
  Real skin() const { return skin_; }

  /// Particle order by a fine cell grid (z, y, x), stable and within each run of equal part:
  /// new particle k is old order[k]. For locality after particles have mixed.
  std::vector<Index> cellOrder(const Array<Real>& x, const Array<Real>& h,
                               const Array<Index>& part) const;

 private:
  /// The grids of the particle levels (by h, free and bonded apart), on the host. Particles
  /// from `owned` on are a rank's ghosts: binned, not counted (each is counted by its owner).
  void binLevels(const Array<Real>& x, const Array<Real>& h, const Array<std::uint8_t>& status,
                 const Array<GlobalId>& gid, Real skin, const Periodic& periodic,
                 const ParticleLinks* links, Index owned);

  /// The query pass over the blocks of the list's layout, and the layout again (with a second
  /// pass) when a block outgrew its room or the rooms hold far more than the lists.
  template <class Exec>
  bool fillBlocks(const NeighborQuery& q, const Array<Index>& part, Index nl);
  /// The lists of the particles whose candidates exceed their budget: the closest kept.
  template <class Exec>
  void keepClosest(const NeighborQuery& q, const Array<Index>& part, const Array<GlobalId>& gid,
                   Index nl);

  struct Level {
    GridLevel view{};
    Array<Index> start{"ejecta::sph::grid_start"}, items{"ejecta::sph::grid_items"};
  };
  Level levels_[kMaxLevels];
  int n_levels_ = 0;
  Real skin_ = 0;
  Array<Index> offset_{"ejecta::sph::neighbor_offset"}, count_{"ejecta::sph::neighbor_count"};
  Array<Index> list_{"ejecta::sph::neighbor_list"};
  Array<Index> memory_{"ejecta::sph::part_memory"};
  /// The list's layout: block b's lists (particles kListBlock b onward) lie in
  /// list[block_begin[b] .. block_begin[b + 1]); the room its lists wanted in the last pass.
  Array<Index> block_begin_{"ejecta::sph::list_block_begin"};
  Array<Index> block_need_{"ejecta::sph::list_block_need"};
  /// Build scratch of the lists over budget: a squared distance per kept entry (8 B times the
  /// budget per such particle; empty while no list is over its budget).
  Array<Real> dist2_{"ejecta::sph::neighbor_dist2"};
  Array<Real> x_build_{"ejecta::sph::x_at_build"}, h_build_{"ejecta::sph::h_at_build"};
  /// With ellipsoidal h: the shapes of the last build, and the shortest semi-axes (scratch).
  Array<Real> shape_build_{"ejecta::sph::shape_at_build"};
  Array<Real> short_axis_{"ejecta::sph::short_axis"};
  NeighborStats stats_;
};

}  // namespace ejecta::sph
