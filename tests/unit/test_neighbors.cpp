/// \file
/// SPH neighbour lists against a brute-force O(N^2) search: uniform, clustered and mixed-h
/// (ratio 10) particle sets; after moves within the skin every interacting pair is still listed,
/// and after moves beyond it the staleness test fires and the rebuilt lists are exact again.
/// Also the budget (keep the closest) and periodic images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "backends/execution.hpp"
#include "core/sph/neighbor_search.hpp"

namespace ejecta::sph {
namespace {

using Pairs = std::set<std::pair<Index, Index>>;

struct Cloud {
  Array<Real> x{"x"}, h{"h"};
  Array<Index> part{"part"};
};

Cloud makeCloud(int kind, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(0.0, 1.0);
  std::vector<Real> xs, hs;
  if (kind == 0) {  // uniform lattice, slightly jittered
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        for (int k = 0; k < 12; ++k) {
          xs.insert(xs.end(),
                    {(i + 0.1 * u(rng)) * 0.1, (j + 0.1 * u(rng)) * 0.1, (k + 0.1 * u(rng)) * 0.1});
          hs.push_back(0.12);
        }
  } else if (kind == 1) {  // clustered: dense blobs in a sparse background
    for (int c = 0; c < 6; ++c) {
      const Real cx = u(rng), cy = u(rng), cz = u(rng);
      for (int n = 0; n < 200; ++n) {
        xs.insert(xs.end(), {cx + 0.05 * (u(rng) - 0.5), cy + 0.05 * (u(rng) - 0.5),
                             cz + 0.05 * (u(rng) - 0.5)});
        hs.push_back(0.01);
      }
    }
    for (int n = 0; n < 500; ++n) {
      xs.insert(xs.end(), {u(rng), u(rng), u(rng)});
      hs.push_back(0.05);
    }
  } else {  // mixed h, ratio 10: a minority with large h among small-h particles
    for (int n = 0; n < 1500; ++n) {
      xs.insert(xs.end(), {u(rng), u(rng), u(rng)});
      hs.push_back(n % 20 == 0 ? 0.3 : 0.03 * (1.0 + 0.2 * u(rng)));
    }
  }
  Cloud c;
  const Index n = static_cast<Index>(hs.size());
  c.x = Array<Real>("x", 3 * n);
  c.h = Array<Real>("h", n);
  c.part = Array<Index>("part", n, 0);
  std::copy(xs.begin(), xs.end(), c.x.begin());
  std::copy(hs.begin(), hs.end(), c.h.begin());
  return c;
}

Pairs bruteForce(const Cloud& c, Real extra, const Periodic& per) {
  Pairs out;
  const Index n = c.h.size();
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      if (i == j) continue;
      Real d[3];
      for (int a = 0; a < 3; ++a) d[a] = c.x[3 * i + a] - c.x[3 * j + a];
      per.nearestImage(d);
      const Real rc = c.h[i] + c.h[j] + extra;
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rc * rc) out.insert({i, j});
    }
  return out;
}

Pairs listed(const NeighborSearch& s) {
  Pairs out;
  for (Index i = 0; i < s.counts().size(); ++i)
    for (Index k = 0; k < s.counts()[i]; ++k) out.insert({i, s.list()[s.offsets()[i] + k]});
  return out;
}

TEST(Neighbors, ListsEqualBruteForceAndSurviveMovesWithinTheSkin) {
  const Periodic none{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int kind = 0; kind < 3; ++kind) {
    Cloud c = makeCloud(kind, 7 + kind);
    Real hmin = 1e300;
    for (Index i = 0; i < c.h.size(); ++i) hmin = std::min(hmin, c.h[i]);
    const Real skin = 0.4 * hmin;
    NeighborSearch s;
    s.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {100000}, skin, none);
    EXPECT_EQ(listed(s), bruteForce(c, skin, none)) << "kind " << kind;
    if (kind == 2) {
      EXPECT_GE(s.stats().levels, 2);
    }
    // Moves within the skin: every pair now inside h_i + h_j is listed.
    std::mt19937 rng(3);
    std::uniform_real_distribution<Real> u(-1.0, 1.0);
    for (Index i = 0; i < c.h.size(); ++i)
      for (int a = 0; a < 3; ++a) c.x[3 * i + a] += 0.2 * skin / std::sqrt(3.0) * u(rng);
    EXPECT_FALSE(s.stale<DefaultExecutionSpace>(c.x, c.h));
    const Pairs now = bruteForce(c, 0.0, none), have = listed(s);
    EXPECT_TRUE(std::includes(have.begin(), have.end(), now.begin(), now.end())) << kind;
    // Beyond the skin: stale, and a rebuild is exact again.
    for (Index i = 0; i < c.h.size(); ++i) c.x[3 * i] += (i % 2 ? 1.0 : -1.0) * skin;
    EXPECT_TRUE(s.stale<DefaultExecutionSpace>(c.x, c.h));
    s.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {100000}, skin, none);
    EXPECT_EQ(listed(s), bruteForce(c, skin, none)) << "kind " << kind << " after rebuild";
  }
}

// D-64: a particle's list, named by global ids, is the same sequence whatever order the
// particles are stored in (a re-sort, a rank's share): the pair sums add the same terms in the
// same order. Each cloud stored reversed and shuffled; with and without a tight budget.
TEST(Neighbors, ListOrderDoesNotDependOnTheStorageOrder) {
  const Periodic none{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int kind = 0; kind < 3; ++kind)
    for (const Index budget : {Index(100000), Index(12)}) {
      const Cloud c = makeCloud(kind, 11 + kind);
      const Index n = c.h.size();
      auto lists = [&](const std::vector<Index>& order) {  // stored particle k is order[k]
        Array<Real> x("x", 3 * n), h("h", n);
        Array<Index> part("part", n, 0);
        Array<GlobalId> gid("gid", n);
        for (Index k = 0; k < n; ++k) {
          for (int a = 0; a < 3; ++a) x[3 * k + a] = c.x[3 * order[k] + a];
          h[k] = c.h[order[k]];
          gid[k] = order[k];
        }
        NeighborSearch s;
        s.build<DefaultExecutionSpace>(x, h, part, {}, gid, {budget}, 0.01, none);
        std::vector<std::vector<GlobalId>> out(static_cast<std::size_t>(n));
        for (Index k = 0; k < n; ++k)
          for (Index m = 0; m < s.counts()[k]; ++m)
            out[order[k]].push_back(gid[s.list()[s.offsets()[k] + m]]);
        return out;
      };
      std::vector<Index> identity(static_cast<std::size_t>(n));
      std::iota(identity.begin(), identity.end(), Index(0));
      std::vector<Index> reversed(identity.rbegin(), identity.rend()), shuffled = identity;
      std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(5));
      const auto ref = lists(identity);
      EXPECT_EQ(lists(reversed), ref) << "kind " << kind << ", budget " << budget;
      EXPECT_EQ(lists(shuffled), ref) << "kind " << kind << ", budget " << budget;
    }
}

TEST(Neighbors, BudgetKeepsTheClosestAndCountsTheRest) {
  const Periodic none{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  Cloud c = makeCloud(0, 1);
  const Index budget = 20;
  NeighborSearch s;
  s.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {budget}, 0.0, none);
  std::int64_t dropped = 0;
  for (Index i = 0; i < c.h.size(); ++i) {
    std::vector<std::pair<Real, Index>> all;
    for (Index j = 0; j < c.h.size(); ++j) {
      if (j == i) continue;
      Real r2 = 0;
      for (int a = 0; a < 3; ++a) r2 += std::pow(c.x[3 * i + a] - c.x[3 * j + a], 2);
      if (r2 < std::pow(c.h[i] + c.h[j], 2)) all.push_back({r2, j});
    }
    std::sort(all.begin(), all.end());
    const std::size_t keep = std::min<std::size_t>(all.size(), budget);
    dropped += static_cast<std::int64_t>(all.size() - keep);
    std::set<Index> expect, got;
    for (std::size_t k = 0; k < keep; ++k) expect.insert(all[k].second);
    for (Index k = 0; k < s.counts()[i]; ++k) got.insert(s.list()[s.offsets()[i] + k]);
    ASSERT_EQ(got, expect) << "particle " << i;
  }
  EXPECT_EQ(s.stats().overflow, dropped);
  EXPECT_GT(dropped, 0);
}

// The lists are written block by block into the rooms of the last layout, which is laid out
// again when a block outgrows its room or the rooms far exceed the lists. A search rebuilt
// while its cloud compresses (lists grow past their rooms), holds still (same layout, one
// pass) and spreads (rooms shrink) must give, at each build, the lists of a fresh search: the
// same entries in the same order, and with a budget the same closest ones.
TEST(Neighbors, RebuildsIntoOldRoomsGiveTheListsOfAFreshSearch) {
  const Periodic none{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  auto sequences = [](const NeighborSearch& s) {
    std::vector<std::vector<Index>> out(static_cast<std::size_t>(s.counts().size()));
    for (Index i = 0; i < s.counts().size(); ++i)
      for (Index k = 0; k < s.counts()[i]; ++k) out[i].push_back(s.list()[s.offsets()[i] + k]);
    return out;
  };
  for (int kind = 0; kind < 3; ++kind)
    for (const Index budget : {Index(100000), Index(12)}) {
      Cloud c = makeCloud(kind, 21 + kind);
      const Index n = c.h.size();
      NeighborSearch kept;
      bool first = true;
      for (const Real scale : {1.0, 0.8, 0.7, 1.0, 1.0, 1.6, 2.5}) {
        for (Index i = 0; i < 3 * n; ++i) c.x[i] *= scale;
        const std::int64_t passes = kept.stats().second_passes;
        kept.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {budget}, 0.01, none);
        // Both ways are taken: one pass holding still, a new layout (the first build, and
        // without a budget each compression and spreading) in a second.
        const bool second = kept.stats().second_passes > passes;
        if (first || (budget > n && scale != 1.0)) {
          EXPECT_TRUE(second) << "kind " << kind << ", scale " << scale;
        } else if (scale == 1.0) {
          EXPECT_FALSE(second) << "kind " << kind << ", scale " << scale;
        }
        first = false;
        NeighborSearch fresh;
        fresh.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {budget}, 0.01, none);
        ASSERT_EQ(sequences(kept), sequences(fresh)) << "kind " << kind << ", scale " << scale;
        EXPECT_EQ(kept.stats().pairs, fresh.stats().pairs);
        EXPECT_EQ(kept.stats().overflow, fresh.stats().overflow);
        if (budget > n) {
          EXPECT_EQ(listed(kept), bruteForce(c, 0.01, none)) << kind;
        }
      }
    }
}

TEST(Neighbors, PeriodicImagesAreFound) {
  Cloud c = makeCloud(0, 2);  // 12 x 12 x 12 at 0.1: the box [0, 1.2)^3
  const Periodic per{{1, 1, 0}, {0, 0, 0}, {1.2, 1.2, 0}};
  NeighborSearch s;
  s.build<DefaultExecutionSpace>(c.x, c.h, c.part, {}, {}, {100000}, 0.02, per);
  EXPECT_EQ(listed(s), bruteForce(c, 0.02, per));
}

}  // namespace
}  // namespace ejecta::sph
