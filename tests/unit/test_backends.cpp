/// \file
/// Backend primitives: parallel_for (and its uneven form), reductions (Sum/Min/Max/MinLoc),
/// scan, atomic_add, and the thread-count independence of floating-point sums. Runs on Serial,
/// OpenMP x1, OpenMP x2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "backends/array.hpp"
#include "backends/atomic.hpp"
#include "backends/parallel.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

using test::onTestBackend;

TEST(Backends, ParallelForWritesEveryEntryOnce) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Index n = 100003;
    Array<int> a("a", n, 0);
    auto v = a.view();
    parallel_for<Exec>("ejecta::test::for", Range{0, n}, [=](Index i) { v[i] += i % 7 + 1; });
    for (Index i = 0; i < n; ++i) ASSERT_EQ(a[i], i % 7 + 1);
  });
}

// Few iterations of very uneven cost (the list build's blocks): every one runs once, with
// ranges of 1, 2 and 5 iterations (below and above the team's threshold of two).
TEST(Backends, UnevenParallelForRunsEveryIterationOnce) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    for (const Index n : {Index(1), Index(2), Index(5)}) {
      Array<int> a("a", n, 0);
      auto v = a.view();
      parallel_for_uneven<Exec>("ejecta::test::uneven", Range{0, n}, [=](Index i) {
        int x = 0;  // iteration i does about 10^(i+2) steps of work
        for (Index k = 0; k < Index(std::pow(10.0, double(i % 4 + 2))); ++k) x = (x * 7 + 1) % 13;
        v[i] += 1 + (x < 0);
      });
      for (Index i = 0; i < n; ++i) ASSERT_EQ(a[i], 1) << "n " << n << ", i " << i;
    }
  });
}

TEST(Backends, ReductionsMatchSerialLoops) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Index n = 54321;
    Array<Real> a("a", n);
    for (Index i = 0; i < n; ++i) a[i] = std::sin(0.37 * i) * (1.0 + 1e-3 * i);
    auto v = a.cview();
    std::int64_t isum = 0;
    parallel_reduce<Exec>(
        "ejecta::test::isum", Range{0, n}, [=](Index i, std::int64_t& s) { s += i; },
        Sum<std::int64_t>(isum));
    EXPECT_EQ(isum, std::int64_t(n) * (n - 1) / 2);
    Real mn = 0, mx = 0;
    parallel_reduce<Exec>(
        "ejecta::test::min", Range{0, n}, [=](Index i, Real& m) { m = v[i] < m ? v[i] : m; },
        Min<Real>(mn));
    parallel_reduce<Exec>(
        "ejecta::test::max", Range{0, n}, [=](Index i, Real& m) { m = v[i] > m ? v[i] : m; },
        Max<Real>(mx));
    Real ref_mn = v[0], ref_mx = v[0];
    Index ref_loc = 0;
    for (Index i = 0; i < n; ++i) {
      ref_mx = std::max(ref_mx, v[i]);
      if (v[i] < ref_mn) {
        ref_mn = v[i];
        ref_loc = i;
      }
    }
    EXPECT_EQ(mn, ref_mn);
    EXPECT_EQ(mx, ref_mx);
    ValLoc<Real> loc{0, -1};
    parallel_reduce<Exec>(
        "ejecta::test::minloc", Range{0, n},
        [=](Index i, ValLoc<Real>& m) {
          if (v[i] < m.val) m = ValLoc<Real>{v[i], i};
        },
        MinLoc<Real>(loc));
    EXPECT_EQ(loc.val, ref_mn);
    EXPECT_EQ(loc.loc, ref_loc);
  });
}

TEST(Backends, MinLocTiesGoToTheSmallestIndex) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    ValLoc<Real> loc{0, -1};
    parallel_reduce<Exec>(
        "ejecta::test::ties", Range{0, 10000},
        [](Index i, ValLoc<Real>& m) {
          const Real val = (i % 3000 == 2999) ? -1.0 : 1.0;
          if (val < m.val) m = ValLoc<Real>{val, i};
        },
        MinLoc<Real>(loc));
    EXPECT_EQ(loc.loc, 2999);
  });
}

// Values of mixed magnitude and sign, e^(scale sin(freq i)), every period-th one negative: their
// sum's bits depend on its order.
Array<Real> mixedMagnitudes(Index n, Real freq, Real scale, Index period) {
  Array<Real> a("a", n);
  for (Index i = 0; i < n; ++i) a[i] = std::exp(std::sin(freq * i) * scale) * (i % period ? 1 : -1);
  return a;
}

// A serial sum of v[0, n) taken block by block, the blocks' sums added in order.
Real blockwiseSum(View<const Real> v, Index n, Index block) {
  Real sum = 0;
  for (Index b = 0; b * block < n; ++b) {
    Real blk = 0;
    for (Index i = b * block; i < std::min(n, (b + 1) * block); ++i) blk += v[i];
    sum += blk;
  }
  return sum;
}

// The sum of v[0, n) by parallel_reduce on Exec (on the team from kMinTeam iterations).
template <class Exec, Index kMinTeam = kMinParallelFor>
Real reducedSum(View<const Real> v, Index n) {
  Real s = 0;
  parallel_reduce<Exec, kMinTeam>(
      "ejecta::test::sum", Range{0, n}, [=](Index i, Real& acc) { acc += v[i]; }, Sum<Real>(s));
  return s;
}

bool sameBits(Real a, Real b) {
  return std::memcmp(&a, &b, sizeof(Real)) == 0;
}

// The blocked summation order does not depend on the thread count: the bits of a sum of
// values of mixed magnitude equal a serial sum taken block by block.
TEST(Backends, FloatingSumIsBitwiseReproducible) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Index n = 1000003;
    const Array<Real> a = mixedMagnitudes(n, 1.3, 20.0, 2);
    auto v = a.cview();
    const Real s = reducedSum<Exec>(v, n), ref = blockwiseSum(v, n, kReduceBlock);
    EXPECT_TRUE(sameBits(s, ref)) << s << " vs " << ref;
  });
}

// parallel_reduce_parts with a block of its own (the hexahedron batch pass, D-86) gives, on
// every backend, the bits of a serial sum taken block by block in that block size.
TEST(Backends, BlockedReductionKeepsItsBlockOrder) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Index n = 10007;
    const Array<Real> a = mixedMagnitudes(n, 1.7, 15.0, 3);
    auto v = a.cview();
    Real s = 0;
    parallel_reduce_parts<Exec, 16>(
        "ejecta::test::psum", Range{0, n}, 2, [=](Index i, Real& acc) { acc += v[i]; },
        Sum<Real>(s));
    const Real ref = blockwiseSum(v, n, 16);
    EXPECT_TRUE(sameBits(s, ref)) << s << " vs " << ref;
  });
}

// A reduction, a scan and a loop below kMinParallelFor run on the calling thread, one above on
// the team (and a heavy loop's kMinParallelHeavy in between): the same blocks, so the same bits
// either side of the threshold, and every iteration once.
TEST(Backends, SmallLoopsOnTheCallingThreadKeepTheBits) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    for (const Index n : {kMinParallelHeavy - 1, kMinParallelHeavy + 1, kMinParallelFor - 1,
                          kMinParallelFor, 3 * kMinParallelFor + 5}) {
      const Array<Real> a = mixedMagnitudes(n, 2.3, 12.0, 2);
      auto v = a.cview();
      const Real s = reducedSum<Exec>(v, n), ref = blockwiseSum(v, n, kReduceBlock);
      EXPECT_TRUE(sameBits(s, ref)) << n << ": " << s << " vs " << ref;
      EXPECT_TRUE(sameBits(reducedSum<Exec, kMinParallelHeavy>(v, n), ref)) << n;
      Array<Index> hits("hits", n), prefix("prefix", n);
      auto hv = hits.view();
      parallel_for<Exec>("ejecta::test::hit", Range{0, n}, [=](Index i) { hv[i] += 1; });
      parallel_for<Exec, kMinParallelHeavy>("ejecta::test::hit", Range{0, n},
                                            [=](Index i) { hv[i] += 1; });
      auto pv = prefix.view();
      const Index total = parallel_scan<Exec, Index>("ejecta::test::scan", Range{0, n},
                                                     [=](Index i, Index& acc, bool final_pass) {
                                                       if (final_pass) pv[i] = acc;
                                                       acc += i % 3;
                                                     });
      Index expect = 0;
      for (Index i = 0; i < n; ++i) {
        ASSERT_EQ(hits[i], 2) << n << ": iteration " << i;
        ASSERT_EQ(prefix[i], expect) << n << ": prefix " << i;
        expect += i % 3;
      }
      EXPECT_EQ(total, expect);
    }
  });
}

// Weighted cuts (D-86: the SPH pair passes, contact, the bonded ride): contiguous runs that
// cover the range once, of about equal weight, and a loop over them that runs every iteration
// once and reduces MinLoc to its smallest index on ties whatever the cut.
TEST(Backends, WeightedCutsShareTheWorkAndKeepTheResult) {
  const Index n = 1000;
  auto heavy = [](Index i) { return i >= 900 ? 100 : 1; };  // the work in the last tenth
  for (const Index parts : {Index(1), Index(2), Index(3), Index(7)}) {
    const std::vector<Index> cut = weightedCuts(n, parts, heavy);
    ASSERT_EQ(cut.size(), static_cast<std::size_t>(parts) + 1);
    EXPECT_EQ(cut.front(), 0);
    EXPECT_EQ(cut.back(), n);
    double total = 0;
    for (Index i = 0; i < n; ++i) total += heavy(i);
    for (Index k = 0; k < parts; ++k) {
      ASSERT_LE(cut[k], cut[k + 1]);
      double w = 0;
      for (Index i = cut[k]; i < cut[k + 1]; ++i) w += heavy(i);
      // Each run within one iteration's weight (100) of an equal share.
      EXPECT_LE(std::abs(w - total / parts), 100.0) << "parts " << parts << ", run " << k;
    }
  }
  EXPECT_EQ(weightedCuts(0, 2, heavy), (std::vector<Index>{0, 0, 0}));
  onTestBackend([&](auto exec) {
    using Exec = decltype(exec);
    for (const Index parts : {Index(1), Index(2), Index(5)}) {
      const std::vector<Index> cut = weightedCuts(n, parts, heavy);
      Array<int> a("a", n, 0);
      auto v = a.view();
      parallel_for_cut<Exec>("ejecta::test::cut", cut, [=](Index i) { v[i] += 1; });
      for (Index i = 0; i < n; ++i) ASSERT_EQ(a[i], 1) << "parts " << parts << ", i " << i;
      ValLoc<Real> loc{0, -1};
      parallel_reduce_cut<Exec>(
          "ejecta::test::cut_ties", cut,
          [](Index i, ValLoc<Real>& m) {
            const Real val = (i % 300 == 299) ? -1.0 : 1.0;
            if (val < m.val) m = ValLoc<Real>{val, i};
          },
          MinLoc<Real>(loc));
      EXPECT_EQ(loc.val, -1.0);
      EXPECT_EQ(loc.loc, 299) << "parts " << parts;
    }
  });
}

TEST(Backends, ExclusiveScanGivesOffsets) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    const Index n = 7777;
    Array<Index> count("count", n), offset("offset", n);
    for (Index i = 0; i < n; ++i) count[i] = (i * 31) % 5;
    auto c = count.cview();
    auto o = offset.view();
    const Index total = parallel_scan<Exec, Index>("ejecta::test::scan", Range{0, n},
                                                   [=](Index i, Index& partial, bool final) {
                                                     if (final) o[i] = partial;
                                                     partial += c[i];
                                                   });
    Index run = 0;
    for (Index i = 0; i < n; ++i) {
      ASSERT_EQ(offset[i], run) << i;
      run += count[i];
    }
    EXPECT_EQ(total, run);
  });
}

TEST(Backends, AtomicAddCountsEveryContribution) {
  onTestBackend([](auto exec) {
    using Exec = decltype(exec);
    Array<Real> bins("bins", 8, 0.0);
    Real* b = bins.data();
    struct Add {
      Real* b;
      void operator()(Index i) const { atomic_add(&b[i % 8], 1.0); }
    };
    parallel_for<Exec>("ejecta::test::atomic", Range{0, 80000}, Add{b});
    for (Index k = 0; k < 8; ++k) EXPECT_EQ(bins[k], 10000.0);
  });
}

TEST(Backends, DeepCopyAndFence) {
  Array<Real> a("ejecta::test::src", 1000), b("ejecta::test::dst");
  for (Index i = 0; i < a.size(); ++i) a[i] = 0.5 * i;
  deep_copy(b, a);
  fence();
  ASSERT_EQ(b.size(), a.size());
  for (Index i = 0; i < a.size(); ++i) EXPECT_EQ(b[i], a[i]);
  const View<const Real> v = b.view().asConst();
  EXPECT_EQ(v[999], 499.5);
}

// Arrays in a space host code may not index: no element access compiles, only mirrors.
template <class A>
concept HostIndexable = requires(A& a) {
  a[0];
};
template <class A>
concept HostPointer = requires(const A& a) {
  a.data();
};
static_assert(!HostIndexable<Array<Real, CheckedDeviceSpace>>);
static_assert(!HostPointer<Array<Real, CheckedDeviceSpace>>);
static_assert(HostIndexable<Array<Real, HostSpace>> && HostPointer<Array<Real, HostSpace>>);

TEST(Backends, MirrorsOfDeviceArraysAreCopiesThatReachTheArray) {
  Array<Real, CheckedDeviceSpace> d("ejecta::test::device", 100, 1.0);
  {
    auto e = hostEdit(d);
    for (Index i = 0; i < e.size(); ++i) e[i] = 2.0 * i;
    // Not yet in the array: the mirror is a copy until it closes.
    EXPECT_EQ(hostRead(d)[7], 1.0);
  }
  const auto r = hostRead(d);
  for (Index i = 0; i < r.size(); ++i) ASSERT_EQ(r[i], 2.0 * i);
  std::vector<Index> src{4, 5, 6};
  Array<Index, CheckedDeviceSpace> di("ejecta::test::device_ids");
  assignFromHost<Index>(di, src);
  EXPECT_EQ(di.size(), 3);
  EXPECT_EQ(hostRead(di)[2], 6);
  // A kernel view works on it (host memory standing in for a device's).
  Index sum = 0;
  const auto v = di.cview();
  parallel_reduce<Serial>(
      "ejecta::test::device_sum", Range{0, 3}, [=](Index i, Index& s) { s += v[i]; },
      Sum<Index>(sum));
  EXPECT_EQ(sum, 15);
}

TEST(Backends, MirrorsOfHostArraysAreTheArrayItself) {
  Array<Real, HostSpace> h("ejecta::test::host", 10, 3.0);
  auto e = hostEdit(h);
  EXPECT_EQ(e.data(), h.data());
  e[3] = 4.0;
  EXPECT_EQ(h[3], 4.0);  // no copy, so no wait
  EXPECT_EQ(hostRead(h).data(), h.data());
}

TEST(Backends, ArrayIsLabelledAndAligned) {
  Array<Real> a("ejecta::test::array", 10, 2.5);
  EXPECT_EQ(a.label(), "ejecta::test::array");
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a.data()) % 64, 0u);
  a.resize(1000, 1.0);
  EXPECT_EQ(a[5], 2.5);
  EXPECT_EQ(a[999], 1.0);
  static_assert(std::is_trivially_copyable_v<View<const Real>>);
}

}  // namespace
}  // namespace ejecta

namespace ejecta {
namespace {

// The memory ledger `ejecta check` reports from: an array books its storage when it grows,
// keeps it when moved, moves it with a new label and returns it when destroyed.
TEST(MemoryLedger, ArraysBookTheirStorageByLabel) {
  const memory::Ledger& m = memory::ledger();
  const std::int64_t before = m.bytes("ejecta::ledger_test::");
  {
    Array<Real> a("ejecta::ledger_test::a", 1000);
    EXPECT_EQ(m.bytes("ejecta::ledger_test::") - before, 8000);
    a.resize(500);  // shrinking keeps the capacity
    EXPECT_EQ(m.bytes("ejecta::ledger_test::a") - before, 8000);
    a.reserve(3000);
    EXPECT_EQ(m.bytes("ejecta::ledger_test::a") - before, 24000);
    Array<Real> b(std::move(a));
    EXPECT_EQ(m.bytes("ejecta::ledger_test::") - before, 24000);
    b.setLabel("ejecta::ledger_test::b");
    EXPECT_EQ(m.bytes("ejecta::ledger_test::a"), 0);
    EXPECT_EQ(m.bytes("ejecta::ledger_test::b"), 24000);
    Array<Index> c("ejecta::ledger_test::c", 10);
    EXPECT_EQ(m.bytes("ejecta::ledger_test::") - before, 24000 + 10 * std::int64_t(sizeof(Index)));
    ASSERT_FALSE(m.largest(1).empty());
  }
  EXPECT_EQ(m.bytes("ejecta::ledger_test::"), before);
}

}  // namespace
}  // namespace ejecta
