/// \file
/// How the SPH pair passes are laid over the threads: over every particle, or over the list of
/// those that take part (free, and bonded with a free neighbour), in static runs of about equal
/// work (D-86, D-87, D-89).
#pragma once

#include <algorithm>
#include <vector>

#include "backends/parallel.hpp"
#include "kernels/sph/sph_update.hpp"

namespace ejecta::sph {

/// f over the pair passes' particles: every particle (`all`: none bonded or dead) or those of
/// `ids` (free and bonded with a free neighbour).
template <class Exec, class F>
void overPassParticles(const char* name, bool all, Index n, View<const Index> ids, const F& f) {
  if (all)
    parallel_for<Exec, kMinParallelHeavy>(name, Range{0, n}, f);
  else
    parallel_for<Exec, kMinParallelHeavy>(name, Range{0, ids.size()}, OverParticles<F>{f, ids});
}

/// A particle's own work in a pair pass (its loads, the lanes' sums, its stores, its step; in
/// the gradient the correction's inverse) in listed pairs: timed per thread on the default
/// scene and the 2 mm bed, the runs came out equal at 10-12 (at 1, the thread with the shorter
/// lists took 3-8 % longer).
inline constexpr Index kParticleWorkInPairs = 12;

/// The pair passes' particles among `r` (with `all` every one of them, else those of `ids`,
/// which ascend) cut into one run per thread of about equal work: listed pairs plus
/// kParticleWorkInPairs per particle; runs of q (particle q, or ids[q]). Over every owned
/// particle for the pair passes, over one part's for the fused gradient-material pass (D-89).
/// A split by particles alone left one thread of two waiting for the other through a quarter of
/// the small land mine bed's pair passes (the long lists of the charge's large h lie together).
inline std::vector<Index> pairPassCuts(bool all, Range r, View<const Index> ids,
                                       View<const Index> count, Index parts) {
  Index q0 = r.begin, q1 = r.end;
  if (!all) {
    const Index* b = ids.data();
    const Index* e = b + ids.size();
    q0 = static_cast<Index>(std::lower_bound(b, e, r.begin) - b);
    q1 = static_cast<Index>(std::lower_bound(b, e, r.end) - b);
  }
  std::vector<Index> cut = weightedCuts(q1 - q0, parts, [&](Index q) {
    return count[all ? q0 + q : ids[q0 + q]] + kParticleWorkInPairs;
  });
  for (Index& c : cut) c += q0;
  return cut;
}
/// f over the pair passes' particles in the runs of `cut` (as overPassParticles: particle q, or
/// ids[q]).
template <class Exec, class F>
void overPairPass(const char* name, bool all, const std::vector<Index>& cut, View<const Index> ids,
                  const F& f) {
  if (all)
    parallel_for_cut<Exec>(name, cut, f);
  else
    parallel_for_cut<Exec>(name, cut, OverParticles<F>{f, ids});
}
template <class Exec, class F, class Reducer>
void overPairPass(const char* name, bool all, const std::vector<Index>& cut, View<const Index> ids,
                  const F& f, Reducer r) {
  if (all)
    parallel_reduce_cut<Exec>(name, cut, f, r);
  else
    parallel_reduce_cut<Exec>(name, cut, OverParticles<F>{f, ids}, r);
}

}  // namespace ejecta::sph
