/// \file
/// parallel_for / parallel_reduce / parallel_scan for the host backends (Serial, OpenMP).
/// Reductions and scans are blocked with a fixed block size that does not depend on the thread
/// count, and blocks are combined in order: results are bitwise identical for any thread count.
#pragma once

#include <limits>
#include <type_traits>
#include <vector>

#include "backends/execution.hpp"
#include "backends/parallel_types.hpp"
#include "backends/types.hpp"

namespace ejecta {

/// Entities per reduction/scan block. Fixed, so the summation order is fixed.
inline constexpr Index kReduceBlock = 256;

/// Below this many iterations a parallel_for, parallel_reduce or parallel_scan runs on the
/// calling thread: a fork/join of the team costs about 2.3 us on this project's 2-vCPU machine,
/// more than two threads save on a few thousand iterations of a few ns (the default scene's
/// ~40 small contact and particle passes per cycle ran at 2.5-4 us each on two threads, about
/// the fork/join alone). Results are the same either way: each iteration of a parallel_for
/// writes only its own data, and a reduction's or scan's blocks do not depend on the team.
inline constexpr Index kMinParallelFor = 2048;
/// The same for loops whose iterations cost tens of ns or more (material and node updates):
/// two threads pay from a few hundred iterations on.
inline constexpr Index kMinParallelHeavy = 256;

template <class T>
struct Sum {
  using value_type = T;
  T& result;
  explicit Sum(T& r) : result(r) {}
  static T identity() { return T{}; }
  static void join(T& a, const T& b) { a += b; }
};

template <class T>
struct Min {
  using value_type = T;
  T& result;
  explicit Min(T& r) : result(r) {}
  static T identity() { return std::numeric_limits<T>::max(); }
  static void join(T& a, const T& b) { a = b < a ? b : a; }
};

template <class T>
struct Max {
  using value_type = T;
  T& result;
  explicit Max(T& r) : result(r) {}
  static T identity() { return std::numeric_limits<T>::lowest(); }
  static void join(T& a, const T& b) { a = b > a ? b : a; }
};

/// Minimum with its location; ties go to the smaller index (deterministic).
template <class T>
struct MinLoc {
  using value_type = ValLoc<T>;
  value_type& result;
  explicit MinLoc(value_type& r) : result(r) {}
  static value_type identity() { return {std::numeric_limits<T>::max(), Index(-1)}; }
  static void join(value_type& a, const value_type& b) {
    if (b.val < a.val || (b.val == a.val && b.loc >= 0 && (a.loc < 0 || b.loc < a.loc))) a = b;
  }
};

namespace detail {
template <class F>
constexpr void assertLaunchable() {
  static_assert(std::is_trivially_copyable_v<F>,
                "kernel functors must be trivially copyable: capture views and POD parameters "
                "by value, never an owning object or this");
}

template <class T>
std::vector<T>& reductionScratch(std::size_t n) {
  static thread_local std::vector<T> scratch;
  if (scratch.size() < n) scratch.resize(n);
  return scratch;
}

inline Index blockCount(const Range& r, Index block = kReduceBlock) {
  return (r.size() + block - 1) / block;
}
}  // namespace detail

/// The blocks of part k when nb reduction blocks are cut into `parts` contiguous runs (see
/// parallel_reduce_parts).
inline Range partBlocks(Index nb, Index parts, Index k) {
  return {nb * k / parts, nb * (k + 1) / parts};
}

/// Reduction blocks of a reduction over n iterations in blocks of `block`.
inline Index reduceBlockCount(Index n, Index block = kReduceBlock) {
  return detail::blockCount(Range{0, n}, block);
}

/// How each execution space runs a loop: Serial in order on the calling thread, OpenMP over the
/// team with a static schedule. The only place that knows the spaces apart.
template <class Exec>
struct Launch {
  /// f(i) for i in r, on a private copy of the functor.
  template <class F>
  static void forEach(Range r, const F& f, Index /*min_team*/ = 0) {
    const F fl = f;
    for (Index i = r.begin; i < r.end; ++i) fl(i);
  }
  /// f(i) for i in r, iterations of uneven and large cost (see parallel_for_uneven).
  template <class F>
  static void forEachUneven(Range r, const F& f) {
    forEach(r, f);
  }
  /// body(b) for every block b in [0, n).
  template <class B>
  static void forBlocks(Index n, const B& body) {
    for (Index b = 0; b < n; ++b) body(b);
  }
};

#if defined(EJECTA_HAVE_OPENMP)
template <>
struct Launch<OpenMP> {
  // Each thread runs a private copy of the functor: its views then cannot alias the memory the
  // kernel writes, so the compiler keeps them in registers (a shared functor whose address
  // escapes to the OpenMP runtime cost ~30 % in the hex update).
  template <class F>
  static void forEach(Range r, const F& f, Index min_team = kMinParallelFor) {
    if (r.size() < min_team) return Launch<Serial>::forEach(r, f);
#pragma omp parallel
    {
      const F fl = f;
#pragma omp for schedule(static)
      for (Index i = r.begin; i < r.end; ++i) fl(i);
    }
  }
  template <class F>
  static void forEachUneven(Range r, const F& f) {
    if (r.size() < 2) return Launch<Serial>::forEach(r, f);
#pragma omp parallel
    {
      const F fl = f;
#pragma omp for schedule(dynamic, 1)
      for (Index i = r.begin; i < r.end; ++i) fl(i);
    }
  }
  template <class B>
  static void forBlocks(Index n, const B& body) {
    if (n == 1) return body(0);
#pragma omp parallel for schedule(static)
    for (Index b = 0; b < n; ++b) body(b);
  }
};
#endif

/// Calls f(i) for every i in r. Labels follow "ejecta::<module>::<kernel>". kMinTeam: the
/// iterations from which the team runs it (kMinParallelHeavy for costly iterations).
template <class Exec, Index kMinTeam = kMinParallelFor, class F>
void parallel_for(const char* /*label*/, Range r, const F& f) {
  detail::assertLaunchable<F>();
  Launch<Exec>::forEach(r, f, kMinTeam);
}

/// parallel_for for few iterations of large and uneven cost (a block of 64 particles'
/// neighbour queries: tens of microseconds, several times more where h is large): on the team
/// from two iterations on (kMinParallelFor ran the land mine bed's 14 blocks on one thread),
/// handed out one at a time so that a run of large-h blocks is shared (no gain measured over a
/// static split yet: the mixed lattice builds 1.6x faster on two threads either way).
/// Results are the same either way: each iteration writes only its own data.
template <class Exec, class F>
void parallel_for_uneven(const char* /*label*/, Range r, const F& f) {
  detail::assertLaunchable<F>();
  Launch<Exec>::forEachUneven(r, f);
}

/// parallel_reduce whose reduction blocks run in `parts` contiguous runs (partBlocks), each run
/// in increasing order on one thread: the iterations of one part never run concurrently. The
/// result does not depend on `parts`, bit for bit (the same blocks, joined in the same order).
/// The hexahedron pass adds corner forces straight into nodes that only one part's elements
/// load (D-82). kBlock: iterations per reduction block (the sum's grouping: fixed per call
/// site, never by the thread count); a call site whose iterations are large takes fewer, so that
/// a small range still splits into parts.
template <class Exec, Index kBlock = kReduceBlock, class F, class R>
void parallel_reduce_parts(const char* /*label*/, Range r, Index parts, const F& f, R reducer) {
  detail::assertLaunchable<F>();
  using T = typename R::value_type;
  static_assert(std::is_trivially_copyable_v<T>);
  const Index nb = detail::blockCount(r, kBlock);
  std::vector<T>& partial = detail::reductionScratch<T>(static_cast<std::size_t>(nb));
  auto part = [&](Index k) {
    const F fl = f;  // private copy, as in parallel_for
    const Range blocks = partBlocks(nb, parts, k);
    for (Index b = blocks.begin; b < blocks.end; ++b) {
      T acc = R::identity();
      const Index lo = r.begin + b * kBlock;
      const Index hi = lo + kBlock < r.end ? lo + kBlock : r.end;
      for (Index i = lo; i < hi; ++i) fl(i, acc);
      partial[static_cast<std::size_t>(b)] = acc;
    }
  };
  if (nb > 0) Launch<Exec>::forBlocks(parts, part);
  T total = R::identity();
  for (Index b = 0; b < nb; ++b) R::join(total, partial[static_cast<std::size_t>(b)]);
  reducer.result = total;
}

/// [0, n) cut into `parts` contiguous runs of about equal total weight(i) (>= 0): run k is
/// [cut[k], cut[k + 1]). For loops whose iterations' cost is uneven and known beforehand (the SPH
/// pair passes: listed pairs; contact: candidate segments). A static cut, not blocks handed out
/// one at a time: on this project's 2-vCPU machine the contact pass's per-slave records then
/// stay with the thread that wrote them last (dynamic blocks of 32 slaves made the pass 5x
/// dearer on two threads, D-86).
template <class W>
std::vector<Index> weightedCuts(Index n, Index parts, const W& weight) {
  std::vector<Index> cut(static_cast<std::size_t>(parts) + 1, n);
  cut[0] = 0;
  double total = 0.0;
  for (Index i = 0; i < n; ++i) total += double(weight(i));
  double sum = 0.0;
  Index k = 1;
  for (Index i = 0; i < n && k < parts; ++i) {
    sum += double(weight(i));
    while (k < parts && sum >= total * double(k) / double(parts)) cut[k++] = i + 1;
  }
  return cut;
}

/// f(i) over the runs of `cut` (weightedCuts), run k on one thread of the team.
template <class Exec, class F>
void parallel_for_cut(const char* /*label*/, const std::vector<Index>& cut, const F& f) {
  detail::assertLaunchable<F>();
  auto run = [&](Index k) {
    const F fl = f;  // private copy, as in parallel_for
    for (Index i = cut[k]; i < cut[k + 1]; ++i) fl(i);
  };
  Launch<Exec>::forBlocks(static_cast<Index>(cut.size()) - 1, run);
}

/// parallel_reduce over the runs of `cut`, joined in run order. Only for a reducer whose join is
/// exact in any grouping (MinLoc, Min, Max, integer sums): the runs follow the thread count.
template <class Exec, class F, class R>
void parallel_reduce_cut(const char* /*label*/, const std::vector<Index>& cut, const F& f,
                         R reducer) {
  detail::assertLaunchable<F>();
  using T = typename R::value_type;
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> partial(cut.size() - 1, R::identity());
  auto run = [&](Index k) {
    const F fl = f;
    T acc = R::identity();
    for (Index i = cut[k]; i < cut[k + 1]; ++i) fl(i, acc);
    partial[static_cast<std::size_t>(k)] = acc;
  };
  Launch<Exec>::forBlocks(static_cast<Index>(cut.size()) - 1, run);
  T total = R::identity();
  for (const T& p : partial) R::join(total, p);
  reducer.result = total;
}

/// Reduces f(i, acc) over r with reducer R (Sum, Min, Max, MinLoc); writes R.result. (Each
/// block its own part.)
template <class Exec, Index kMinTeam = kMinParallelFor, class F, class R>
void parallel_reduce(const char* label, Range r, const F& f, R reducer) {
  parallel_reduce_parts<Exec>(label, r, r.size() < kMinTeam ? 1 : detail::blockCount(r), f,
                              reducer);
}

/// Exclusive scan: f(i, partial, final) adds entity i's contribution to partial; when final is
/// true, partial holds the exclusive prefix of i on entry. Returns the total.
template <class Exec, class T, class F>
T parallel_scan(const char* /*label*/, Range r, const F& f) {
  detail::assertLaunchable<F>();
  const Index nb = detail::blockCount(r);
  std::vector<T>& offset = detail::reductionScratch<T>(static_cast<std::size_t>(nb) + 1);
  auto pass = [&](Index b, bool final_pass) {
    const F fl = f;
    T acc = final_pass ? offset[static_cast<std::size_t>(b)] : T{};
    const Index lo = r.begin + b * kReduceBlock;
    const Index hi = lo + kReduceBlock < r.end ? lo + kReduceBlock : r.end;
    for (Index i = lo; i < hi; ++i) fl(i, acc, final_pass);
    if (!final_pass) offset[static_cast<std::size_t>(b) + 1] = acc;
  };
  auto runPass = [&](bool final_pass) {
    const auto block = [&](Index b) { pass(b, final_pass); };
    if (r.size() < kMinParallelFor)
      Launch<Serial>::forBlocks(nb, block);
    else
      Launch<Exec>::forBlocks(nb, block);
  };
  runPass(false);
  offset[0] = T{};
  for (Index b = 0; b < nb; ++b)
    offset[static_cast<std::size_t>(b) + 1] += offset[static_cast<std::size_t>(b)];
  runPass(true);
  return offset[static_cast<std::size_t>(nb)];
}

}  // namespace ejecta
