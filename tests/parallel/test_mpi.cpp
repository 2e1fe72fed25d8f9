/// \file
/// The distributed layer on the ranks mpirun gives (the fast tier runs 2, the slow tier 3 and
/// 4): every hexahedron determinism deck ends in the one-rank run's state hash, bit for bit;
/// energies agree to round-off (the sums over ranks add in another order); a rank with nothing
/// to own takes part; contact surfaces that erode or convert follow on every rank. Every rank runs
/// every test (the collectives need them all); rank 0 also runs the one-rank reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/fields/initial_state.hpp"
#include "core/io/deck.hpp"
#include "core/parallel/distributed_solver.hpp"
#include "core/parallel/particle_halo.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

using parallel::Comm;

struct Outcome {
  std::string hash;
  driver::Energies energies;
  std::vector<diagnostics::ContactReport> contacts;  ///< rank 0's (one rank: the root's)
};

scene::Scene deckScene(const std::string& deck_name, const std::string& end_time,
                       const std::vector<std::string>& overrides = {}) {
  // A deck under inputs/, or a test deck named from the source root (tests/data/...).
  const bool test_deck = deck_name.rfind("tests/", 0) == 0;
  io::Deck deck =
      io::Deck::fromFile(test::sourceDir() + (test_deck ? "/" : "/inputs/") + deck_name);
  deck.applyOverride("run.end_time=" + end_time);
  deck.applyOverride("output.field_interval=0");
  for (const std::string& o : overrides) deck.applyOverride(o);
  return scene::buildScene(deck);
}

/// The one-rank run on rank 0, its hash sent to every rank.
Outcome oneRank(const scene::Scene& s) {
  Outcome o;
  if (Comm::world().root()) {
    auto solver = driver::makeSolver(s, driver::Backend::OpenMP, test::testThreads());
    test::runToEnd(*solver);
    o.hash = solver->stateHash();
    o.energies = solver->energies();
    o.contacts = solver->contact().reports();
  }
  Comm::world().broadcast(o.hash);
  return o;
}

Outcome distributed(const scene::Scene& s) {
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP,
                                     test::testThreads());
  while (!solver.done()) solver.step();
  return {solver.stateHash(), solver.energies(), solver.contactReports()};
}

void expectRankIndependent(const std::string& deck, const std::string& end_time,
                           const std::vector<std::string>& overrides = {}) {
  const scene::Scene s = deckScene(deck, end_time, overrides);
  const Outcome one = oneRank(s), many = distributed(s);
  EXPECT_EQ(many.hash, one.hash) << deck << " on " << Comm::world().size() << " ranks";
  if (Comm::world().root()) {
    // Sums over ranks add the same terms in another order: a few ulp of the total.
    const Real scale = std::fabs(one.energies.total);
    for (const auto& [what, a, b] :
         {std::tuple{"kinetic", one.energies.kinetic, many.energies.kinetic},
          std::tuple{"internal", one.energies.internal, many.energies.internal},
          std::tuple{"hourglass", one.energies.hourglass, many.energies.hourglass},
          std::tuple{"viscous", one.energies.viscous, many.energies.viscous},
          std::tuple{"contact", one.energies.contact, many.energies.contact},
          std::tuple{"total", one.energies.total, many.energies.total}}) {
      EXPECT_LE(std::fabs(a - b), 1e-13 * scale) << deck << " " << what << ": " << a << " " << b;
      if (a != b)
        std::printf("%s %s energy: one rank %.17g, %d ranks %.17g (rel. %.2e of the total)\n",
                    deck.c_str(), what, a, Comm::world().size(), b, std::fabs(a - b) / scale);
    }
  }
}

// J-C copper on a fixed face, hourglass stiffness: 4320 elements, 210 cycles.
TEST(Distributed, TaylorBarHashIsTheOneRankRuns) {
  expectRankIndependent("verification/taylor_bar.toml", "\"12 us\"");
}

// The monotonic viscosity limiter reads face neighbours' rates: the second ghost layer.
TEST(Distributed, MonotonicViscosityHashIsTheOneRankRuns) {
  expectRankIndependent("verification/noh_spherical.toml", "0.3");
}

// Two parts (soil and a detonating C-4 block): part groups split at the owned | ghost line.
TEST(Distributed, BlastMaterialsHashIsTheOneRankRuns) {
  expectRankIndependent("verification/blast_materials.toml", "\"3 us\"");
}

// SPH (D-64): two elastic-plastic aluminium blocks meeting at 2 x 100 m/s, no boundary;
// particles cross the first cut plane within the run (migration) and the lists are rebuilt
// several times (new ghosts each time).
TEST(Distributed, SphImpactHashIsTheOneRankRuns) {
  expectRankIndependent("verification/sph_impact.toml", "\"8 us\"");
}

// The same blocks both flying +x (1000 and 500 m/s) through the cut planes while they collide:
// most particles change owner, several times on 3 and 4 ranks.
const std::vector<std::string> kFlyingBlocks = {
    "particles.0.velocity=[\"1000 m/s\", \"0 m/s\", \"0 m/s\"]",
    "particles.1.velocity=[\"500 m/s\", \"0 m/s\", \"0 m/s\"]"};

TEST(Distributed, SphMigrationHashIsTheOneRankRuns) {
  expectRankIndependent("verification/sph_impact.toml", "\"8 us\"", kFlyingBlocks);
}

// Dead particles (phase 3 per particle) on ranks: the flying blocks with every particle above
// 6 mm dead from the first build, and with particles dying where the free surfaces' release
// lowers their density (expansion 1.005: about two thirds of the pairs gone by 8 us). Owners
// decide, ghosts take the status, every rank rebuilds together.
TEST(Distributed, SphDeadParticlesHashIsTheOneRankRuns) {
  for (const char* dead : {"sph.dead={ above = \"6 mm\" }", "sph.dead={ expansion = 1.005 }"}) {
    std::vector<std::string> o = kFlyingBlocks;
    o.push_back(dead);
    expectRankIndependent("verification/sph_impact.toml", "\"8 us\"", o);
  }
}

// Periodic axes across the cut planes: the flying blocks in a 12 mm period along y and z
// (on 3 and 4 ranks the later cuts run along y or z, so ghosts come through the period).
TEST(Distributed, SphPeriodicHashIsTheOneRankRuns) {
  std::vector<std::string> o = kFlyingBlocks;
  o.push_back("sph.periodic={ y = [0, \"12 mm\"], z = [0, \"12 mm\"] }");
  expectRankIndependent("verification/sph_impact.toml", "\"8 us\"", o);
}

// Phases on ranks: the flying blocks stop their SPH sums at 3 us (every particle ballistic,
// no list upkeep, no migration while the particles leave their regions) and start them again at
// 5 us, where the first build moves every particle that left to its new owner at once.
TEST(Distributed, SphPhasesHashIsTheOneRankRuns) {
  const std::string base = test::sourceDir() + "/inputs/verification/sph_impact.toml";
  std::string text = test::readText(base);
  text += R"(
[[phase]]
name = "sums"
systems = ["sph"]

[[phase]]
name = "ballistic"
start = "3 us"
systems = []

[[phase]]
name = "sums_again"
start = "5 us"
systems = ["sph"]
)";
  io::Deck deck = io::Deck::fromString(text, base);
  deck.applyOverride("run.end_time=\"8 us\"");
  deck.applyOverride("output.field_interval=0");
  for (const std::string& o : kFlyingBlocks) deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  ASSERT_EQ(s.phases.size(), 3u);
  const Outcome one = oneRank(s), many = distributed(s);
  EXPECT_EQ(many.hash, one.hash) << "on " << Comm::world().size() << " ranks";
}

// Two particles (one per block) meeting at 2 x 100 m/s: on 3 and 4 ranks some rank owns no
// particle from the start and still takes part in every build, refresh and reduction.
TEST(Distributed, SphRanksThatOwnNothingTakePart) {
  expectRankIndependent(
      "verification/sph_impact.toml", "\"4 us\"",
      {"particles.0.max=[\"1 mm\", \"1 mm\", \"1 mm\"]", "particles.1.min=[\"1.5 mm\", 0, 0]",
       "particles.1.max=[\"2.5 mm\", \"1 mm\", \"1 mm\"]"});
}

// The halo does work in the flying blocks' run: every rank holds ghosts, and particles change
// owner.
TEST(Distributed, SphHaloMigratesAndHoldsGhosts) {
  const scene::Scene s = deckScene("verification/sph_impact.toml", "\"8 us\"", kFlyingBlocks);
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP,
                                     test::testThreads());
  while (!solver.done()) solver.step();
  const Comm& c = Comm::world();
  const parallel::ParticleHalo* ph = solver.halo().particles();
  ASSERT_NE(ph, nullptr);
  const std::int64_t ghosts = ph->ghosts(), migrated = c.sum(ph->migrated());
  const std::int64_t owned = c.sum(std::int64_t(solver.local().state().particles.ownedCount()));
  std::printf("rank %d: %lld ghosts, %d owned; %lld migrated in all, %lld builds\n", c.rank(),
              static_cast<long long>(ghosts),
              static_cast<int>(solver.local().state().particles.ownedCount()),
              static_cast<long long>(migrated),
              static_cast<long long>(solver.local().neighbors().stats().builds));
  EXPECT_EQ(owned, s.particles.size());  // each particle owned once
  std::printf("%lld rebalances\n", static_cast<long long>(ph->rebalances()));
  if (c.size() > 1) {
    // The blocks leave the lowest regions: the work drifts past 10 % and the regions are
    // bisected anew (the hash tests above hold with it).
    EXPECT_GT(ph->rebalances(), 0);
  }
  if (c.size() > 1) {
    EXPECT_GT(c.sum(ghosts), 0);
    EXPECT_GT(migrated, 0);
  }
}

// A sparse level's grid is enlarged until it has at most 8 cells per particle of the model; that
// count summed each rank's ghosts too, so on ranks the cells (and the order of a list's
// neighbours, so the sums' last bits) could differ from one rank's: the small land mine bed
// left the one-rank state at cycle 1062 of 1155 on 2 ranks. The minimal case: 3 x 3 chains, each
// two rows of 160 particles 0.5 h apart along x, 32 h apart in y and z (a sparse cloud the
// bisection cuts across the chains; sized so that the 2-rank ghosts, counted, stop the
// enlargement one step early, and the cell size then orders a list's neighbours differently). Each
// owned particle's list, as global ids in order, is the one-rank list.
TEST(Distributed, SparseLevelListsAreTheOneRankLists) {
  const Comm& c = Comm::world();
  constexpr Real h = 1e-3, skin = 0.2e-3;
  auto cloud = [&](ParticleState& P) {
    const int chains = 3, per_row = 160;
    P.resize(chains * chains * 2 * per_row, 0, ParticleLayout{});
    auto x = hostEdit(P.position());
    auto hh = hostEdit(P.smoothingLength());
    Index i = 0;
    for (int a = 0; a < chains; ++a)
      for (int b = 0; b < chains; ++b)
        for (int row = 0; row < 2; ++row)  // (ids row by row: a coarser cell mixes the rows)
          for (int k = 0; k < per_row; ++k, ++i) {
            x[3 * i] = 0.5 * h * k;
            x[3 * i + 1] = 32.0 * h * a + 0.5 * h * row;
            x[3 * i + 2] = 32.0 * h * b;
            hh[i] = h;
          }
  };
  ParticleState model;
  cloud(model);
  model.rebuildGroups();
  const std::vector<Index> memory = {200};
  sph::NeighborSearch one;
  one.build<Serial>(model.position(), model.smoothingLength(), model.part(), model.status(),
                    model.globalId(), memory, skin, sph::Periodic{});
  auto listsById = [](const sph::NeighborSearch& n, const ParticleState& P, Index owned,
                      Index model_size) {
    std::vector<std::vector<GlobalId>> out(static_cast<std::size_t>(model_size));
    const auto off = n.offsets(), cnt = n.counts(), list = n.list();  // (host views)
    const auto gid = hostRead(P.globalId());
    for (Index i = 0; i < owned; ++i)
      for (Index k = 0; k < cnt[i]; ++k) out[gid[i]].push_back(gid[list[off[i] + k]]);
    return out;
  };
  const auto reference = listsById(one, model, model.size(), model.size());
  ParticleState P;  // every rank holds every particle, adopt() keeps its share
  cloud(P);
  P.rebuildGroups();
  const std::vector<int> no_elements;
  parallel::ParticleHalo halo(c, no_elements);
  halo.adopt(P, P.position(), P.smoothingLength(), skin, sph::Mirror{}, sph::Periodic{});
  sph::NeighborSearch mine;
  mine.build<Serial>(P.position(), P.smoothingLength(), P.part(), P.status(), P.globalId(), memory,
                     skin, sph::Periodic{}, sph::Mirror{}, P.ownedCount(), &halo);
  const auto lists = listsById(mine, P, P.ownedCount(), model.size());
  const auto gid = hostRead(P.globalId());
  Index differ = 0;
  for (Index i = 0; i < P.ownedCount(); ++i) differ += lists[gid[i]] != reference[gid[i]] ? 1 : 0;
  EXPECT_EQ(c.sum(std::int64_t(differ)), 0) << "lists that differ from one rank's";
  if (c.size() > 1) {
    EXPECT_GT(c.sum(std::int64_t(halo.ghosts())), 0);  // the cut has ghosts
  }
}

// SPH through three symmetry planes: ghosts chosen by their mirror images too (a particle
// near a plane pairs with images of another rank's particles).
TEST(Distributed, SphMirrorsHashIsTheOneRankRuns) {
  expectRankIndependent("verification/noh_spherical_sph.toml", "0.1");
}

// One element: every rank but one owns nothing, and still takes part in every collective
// (tests/data/lone_element.toml, at the time-step scale its own bound needs).
TEST(Distributed, RanksThatOwnNothingTakePart) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/tests/data/lone_element.toml");
  deck.applyOverride("run.time_step_scale=0.5");
  const scene::Scene s = scene::buildScene(deck);
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP, 1);
  const std::int64_t owners = Comm::world().sum(std::int64_t(solver.piece().owned_elements > 0));
  EXPECT_EQ(owners, 1);
  while (!solver.done()) solver.step();
  EXPECT_GT(solver.cycle(), 5);
  EXPECT_EQ(solver.stateHash(), oneRank(s).hash);
}

// The halo plan: what one rank receives its neighbour sends, and every ghost is received.
// The rebalance's bisection from reductions (D-68): 20,000 points scattered over the ranks
// (each rank a pseudo-random share, integer weights 1-9, a lattice's repeated coordinates
// along x) split into 2 x ranks + 1 regions. Every rank gets the same tree; each region holds
// the weight its share of the parts asks for, to within 1.5 % of the total: a cut lies between
// distinct coordinates, so each can miss by one plane of points (1 % of the total at the root,
// less in the smaller regions below it). Measured worst: 0.017 / 0.434 / 0.376 / 0.702 % on
// 1 / 2 / 3 / 4 ranks.
TEST(Distributed, RebalanceBisectionIsTheSameOnEveryRankAndBalanced) {
  const Comm& w = Comm::world();
  std::vector<Real> x;
  std::vector<std::int64_t> wt;
  std::uint64_t seed = 12345;
  auto next = [&] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  std::int64_t total = 0;
  for (int i = 0; i < 20000; ++i) {
    const Real p[3] = {std::floor(100.0 * next()) / 100.0, next(), 0.3 * next()};
    const std::int64_t wi = 1 + static_cast<std::int64_t>(9.0 * next());
    total += wi;
    if (static_cast<int>(next() * w.size()) % w.size() != w.rank()) continue;
    x.insert(x.end(), p, p + 3);
    wt.push_back(wi);
  }
  const int parts = 2 * w.size() + 1;
  const parallel::Regions r = parallel::bisectAcrossRanks(w, x, wt, parts);
  // The same tree everywhere.
  std::vector<Real> mine;
  for (const parallel::Regions::Node& n : r.nodes)
    mine.insert(mine.end(), {Real(n.axis), n.at, Real(n.lo), Real(n.hi), Real(n.rank)});
  const std::vector<Real> all = w.allGather(mine);
  for (int q = 1; q < w.size(); ++q)
    EXPECT_TRUE(std::equal(mine.begin(), mine.end(), all.begin() + q * mine.size())) << q;
  // Each region's weight against its share.
  std::vector<std::int64_t> got(static_cast<std::size_t>(parts), 0);
  for (std::size_t i = 0; i < wt.size(); ++i) got[r.rankOf(&x[3 * i])] += wt[i];
  w.sum(got.data(), parts);
  double worst = 0.0;
  for (int k = 0; k < parts; ++k)
    worst = std::max(worst, std::fabs(static_cast<double>(got[k]) - double(total) / parts));
  if (w.root())
    std::printf("bisection into %d regions: worst region off its share by %.3f %% of the total\n",
                parts, 100.0 * worst / double(total));
  for (int k = 0; k < parts; ++k)
    EXPECT_NEAR(static_cast<double>(got[k]), static_cast<double>(total) / parts,
                0.015 * static_cast<double>(total))
        << "region " << k;
}

TEST(Distributed, HaloPlanIsSymmetric) {
  const scene::Scene s = deckScene("verification/taylor_bar.toml", "\"1 us\"");
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP, 1);
  const parallel::Piece& p = solver.piece();
  EXPECT_EQ(solver.halo().receivedNodes(), static_cast<Index>(p.nodes.size()) - p.owned_nodes);
  const Comm& w = Comm::world();
  EXPECT_EQ(w.sum(std::int64_t(solver.halo().sentNodes())),
            w.sum(std::int64_t(solver.halo().receivedNodes())));
  EXPECT_EQ(w.sum(std::int64_t(p.owned_nodes)), s.mesh.nodeCount());
  EXPECT_EQ(w.sum(std::int64_t(p.owned_elements)), s.mesh.elementCount());
  if (w.size() > 1) {
    EXPECT_GT(solver.halo().receivedNodes(), 0);
  }
}

// Field output gathers every owned field into rank 0's model: every field of every node and
// element equals the one-rank run's, bit for bit (blast materials: two parts, history fields).
TEST(Distributed, GatheredStateIsTheOneRankStateFieldByField) {
  const scene::Scene s = deckScene("verification/blast_materials.toml", "\"2 us\"");
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP, 1);
  while (!solver.done()) solver.step();
  std::optional<State> model;
  if (Comm::world().root()) {
    model.emplace();
    initializeState(s, *model);
  }
  solver.gatherState(model ? &*model : nullptr);
  if (!Comm::world().root()) return;
  auto one = driver::makeSolver(s, driver::Backend::OpenMP, 1);
  test::runToEnd(*one);
  EXPECT_EQ(model->clock.cycle, one->cycle());
  EXPECT_EQ(model->clock.time, one->time());
  auto compare = [](const auto& a, const auto& b) {
    int fields = 0;
    std::vector<std::string> names;
    b.forEachField([&](const char* name, const auto& arr, int) {
      names.push_back(name);
      (void)arr;
    });
    std::size_t k = 0;
    a.forEachField([&](const char* name, const auto& arr, int stride) {
      ASSERT_LT(k, names.size());
      EXPECT_EQ(names[k++], name);
      if (stride == 0) return;
      ++fields;
      const auto x = hostRead(arr);
      b.forEachField([&](const char* other, const auto& brr, int) {
        if (std::string(other) != name) return;
        const auto y = hostRead(brr);
        ASSERT_EQ(x.size(), y.size()) << name;
        EXPECT_EQ(
            std::memcmp(x.data(), y.data(), sizeof(x[0]) * static_cast<std::size_t>(x.size())), 0)
            << "field " << name;
      });
    });
    return fields;
  };
  EXPECT_GE(compare(model->nodes, one->state().nodes), 5);
  EXPECT_GE(compare(model->hexes, one->state().hexes), 10);
}

// Restarts in the one-rank layout: written on these ranks, continued on one; written on one,
// continued on these; written and continued on these: every chain ends in the uninterrupted
// one-rank run's state (Taylor bar, 100 + 100 cycles of the same deck).
/// N cycles on the ranks, a restart file, N more: written on the ranks continued on 1, and
/// written on 1 or on the ranks continued on the ranks, each ends in the uninterrupted one-rank
/// run's state hash.
void expectRestartsCrossRankCounts(scene::Scene s, std::int64_t half_cycles,
                                   const std::string& label) {
  s.run.max_cycles = 2 * half_cycles;
  const Comm& w = Comm::world();
  // One name for every rank (scratchPath's carries the process id): rank 0's.
  std::string dir = test::scratchPath("ejecta_mpi_restart_" + label).string();
  w.broadcast(dir);
  if (w.root()) std::filesystem::create_directories(dir);
  w.barrier();
  const std::string ranks_file = dir + "/ranks.h5", one_file = dir + "/one.h5";
  std::string uninterrupted, ranks_to_one;
  Real ratio = 0.0;  // the uninterrupted run's energy ratio (rank 0's; summed to every rank)
  {
    parallel::DistributedSolver half(s, w, driver::Backend::OpenMP, 1);
    while (half.cycle() < half_cycles) half.step();
    half.writeCheckpoint(ranks_file);
  }
  if (w.root()) {
    auto full = driver::makeSolver(s, driver::Backend::OpenMP, 1);
    test::runToEnd(*full);
    uninterrupted = full->stateHash();
    ratio = full->energies().ratio;
    auto half = driver::makeSolver(s, driver::Backend::OpenMP, 1);
    while (half->cycle() < half_cycles) half->step();
    half->writeCheckpoint(one_file);
    auto cont = driver::makeSolver(s, driver::Backend::OpenMP, 1);
    cont->readCheckpoint(ranks_file);
    EXPECT_EQ(cont->cycle(), half_cycles);
    test::runToEnd(*cont);
    ranks_to_one = cont->stateHash();
  }
  w.broadcast(uninterrupted);
  w.broadcast(ranks_to_one);
  w.sum(&ratio, 1);
  w.barrier();  // one_file is complete
  EXPECT_EQ(ranks_to_one, uninterrupted)
      << label << " written on " << w.size() << " ranks, continued on 1";
  for (const std::string& file : {one_file, ranks_file}) {
    parallel::DistributedSolver cont(s, w, driver::Backend::OpenMP, 1);
    cont.readCheckpoint(file);
    EXPECT_EQ(cont.cycle(), half_cycles);
    while (!cont.done()) cont.step();
    EXPECT_EQ(cont.stateHash(), uninterrupted)
        << label << ": " << file << " continued on " << w.size() << " ranks";
    // The energy budget (initial total, external work, conversion) is the model's, not each
    // rank's copy: the uninterrupted run's ratio to the sums' round-off.
    EXPECT_NEAR(cont.energies().ratio, ratio, 1e-12);
  }
}

TEST(Distributed, RestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("verification/taylor_bar.toml", "\"80 us\""), 100,
                                "taylor_bar");
}

// SPH (D-64): the flying blocks, interrupted at cycle 75 (between list builds, particles
// having changed owner): every rank reads every particle and keeps its share as chosen at the
// archived build.
TEST(Distributed, SphRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(
      deckScene("verification/sph_impact.toml", "\"8 us\"", kFlyingBlocks), 75, "sph");
}

// Contact (D-69), interrupted at cycle 45 with springs held on both sides: the file holds the
// one-rank layout (slaves by global id, the ranks' sums; no candidate lists, so the reader
// searches anew, which keeps the springs), read back on any rank count.
TEST(Distributed, ContactRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("tests/data/contact_on_ranks.toml", "\"12 us\""), 45,
                                "contact");
}

// Contact across ranks (D-69): particle slaves (with friction, spreading across the particle
// regions as they strike) and FEM-node slaves on one deformable plate that every decomposition
// cuts: 90 cycles, every rank holding every master node, the springs on a face gathered by
// its nodes' owners in global slave order.
TEST(Distributed, ContactHashIsTheOneRankRuns) {
  const scene::Scene s = deckScene("tests/data/contact_on_ranks.toml", "\"12 us\"");
  const Outcome one = oneRank(s);
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP,
                                     test::testThreads());
  while (!solver.done()) solver.step();
  const Outcome many{solver.stateHash(), solver.energies(), solver.contactReports()};
  EXPECT_EQ(many.hash, one.hash) << Comm::world().size() << " ranks";
  const Comm& comm = Comm::world();
  if (comm.size() > 1) {
    // The case is the one it claims: particle slaves changed rank, and the plate's top nodes
    // (the faces both contacts touch) are owned by more than one rank.
    EXPECT_GT(comm.sum(solver.halo().particles()->migrated()), 0);
    const parallel::Piece& p = solver.piece();
    const scene::Mesh& m = s.mesh;
    std::int64_t top = 0;
    for (Index k = 0; k < p.owned_nodes; ++k)
      if (std::fabs(m.x[3 * p.nodes[k] + 2]) < 1e-9) ++top;
    EXPECT_GT(comm.sum(top > 0 ? std::int64_t(1) : std::int64_t(0)), 1);
  }
  if (!Comm::world().root()) return;
  // The reports add the ranks' shares: the one-rank totals to a few ulp; the same counts.
  ASSERT_EQ(many.contacts.size(), one.contacts.size());
  for (std::size_t k = 0; k < one.contacts.size(); ++k) {
    const diagnostics::ContactReport &a = one.contacts[k], &b = many.contacts[k];
    EXPECT_GT(std::fabs(a.impulse[2]), 0.1) << a.name << ": the contact must carry load";
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(b.impulse[d], a.impulse[d], 1e-12 * std::fabs(a.impulse[2])) << a.name;
    EXPECT_NEAR(b.energy, a.energy, 1e-12 * std::fabs(a.energy)) << a.name;
    EXPECT_EQ(b.active, a.active) << a.name;
    // On ranks a search follows every list build's migration (a particle that arrived has no
    // candidates here): more searches, the same springs (the lists hold every face in reach).
    EXPECT_GE(b.builds, a.builds) << a.name;
    EXPECT_EQ(b.max_penetration, a.max_penetration) << a.name;
  }
}

// A free rigid target on ranks (D-69): sand particles on a clamped plate whose bottom nodes
// load a guided mass on a spring (inputs/verification/contact_plate.toml, 225 cycles). Every
// rank moves the same body: its mass is the model's (summed in id order), the force on it the
// sum of every rank's springs in slot-key order; its energy and work count once.
TEST(Distributed, RigidTargetHashIsTheOneRankRuns) {
  expectRankIndependent("verification/contact_plate.toml", "\"30 us\"");
  // The body's mass from its nodes' lumped masses (no `mass` given): summed over the owners.
  expectRankIndependent("verification/contact_plate.toml", "\"30 us\"", {"target.0.mass=\"0 kg\""});
}

// FEM -> SPH conversion on ranks (D-70): the C-4 slab under a plate, converting at a failure
// time (all 108 elements in one cycle, nq = 1), by principal strain (nq = 2: 4, then 44, then
// all elements over three cycles) and at t = 0 (method = "sph"). Every rank retires its elements
// that fire (ghosts too, in global id order), the owners make the particles with the one-rank run's
// global ids, the newborn migrate to their regions and become the contact's slaves (the charge's
// top nodes were).
TEST(Distributed, ConversionHashIsTheOneRankRuns) {
  expectRankIndependent("verification/charge_conversion.toml", "\"10 us\"");
  expectRankIndependent("verification/charge_conversion.toml", "\"4 us\"",
                        {"part.0.conversion={ nq = 2, principal_strain = 0.08 }"});
  // The all-SPH method: every convertible element converts at set-up (a collective birth in
  // the solver's constructor).
  expectRankIndependent("verification/charge_conversion.toml", "\"10 us\"", {"run.method=\"sph\""});
}

// Bonded particles on ranks (D-72): bonded_impact's plate is an adaptable zone (nq = 2, 8 bonded
// particles per element) under a block of free particles; the elements under the block convert
// by 2 % principal strain and release their bonded particles mid-run. A bonded particle is owned
// by its parent's owner (it never migrates by region); the other ranks' ghost copies take their
// owners' ride; an owned node's reaction sums every bonded particle of its elements in global id
// order, the rows of other ranks' particles on its ghost elements sent by their owners each
// cycle, with the ghost elements' heating. The same plate as a transition zone (never converts),
// and as water (a Gruneisen fluid: its pressure depends on the heating the ghost elements take
// from their owners; with the heating left out the hash differs).
TEST(Distributed, BondedParticlesHashIsTheOneRankRuns) {
  expectRankIndependent("verification/bonded_impact.toml", "\"4 us\"");
  expectRankIndependent("verification/bonded_impact.toml", "\"3 us\"",
                        {"part.1.conversion={ nq = 2, zone = \"transition\" }"});
  std::string text = test::readText(test::sourceDir() + "/inputs/verification/bonded_impact.toml");
  const std::string aluminium =
      "model = \"elastic_plastic\"\ndensity = \"2700 kg/m^3\"\nyoungs_modulus = \"70 GPa\"\n"
      "poisson_ratio = 0.33\nyield_stress = \"200 MPa\"";
  const std::size_t at = text.find(aluminium);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, aluminium.size(),
               "model = \"null\"\ndensity = \"1000 kg/m^3\"\neos = { model = \"gruneisen\", "
               "sound_speed = \"1500 m/s\", S1 = 1.75, gamma0 = 0.28 }");
  io::Deck water = io::Deck::fromString(text, "bonded_water.toml");
  water.applyOverride("run.end_time=\"3 us\"");
  water.applyOverride("part.1.conversion={ nq = 2, zone = \"transition\" }");
  const scene::Scene s = scene::buildScene(water);
  const Outcome one = oneRank(s), many = distributed(s);
  EXPECT_EQ(many.hash, one.hash) << "the water plate on " << Comm::world().size() << " ranks";
}

// Bonded particles across a restart (D-72): bonded_impact interrupted at cycle 60 of 120, after
// the first releases. The file holds the bonded particles by global id with their parents' ids,
// the bond nodes' build positions per node and the elements' volume limits per element; any
// rank count continues.
TEST(Distributed, BondedRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("verification/bonded_impact.toml", "\"8 us\""), 60,
                                "bonded");
}

// Interrupted after the conversion (cycle 21 of 42; the 108 particles were born at 4 us): the file
// holds the newborn by global id and the per-part conversion sums; any rank count continues.
TEST(Distributed, ConversionRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("verification/charge_conversion.toml", "\"10 us\""), 21,
                                "conversion");
}

// The rigid target's state (velocity, displacement, force) and the plate's springs across a
// restart at cycle 110 of 220, on any rank count.
TEST(Distributed, RigidTargetRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("verification/contact_plate.toml", "\"30 us\""), 110,
                                "rigid_target");
}

// Tied contact on ranks (D-69): a soft block's four feet tied to interior points of a plate's
// faces, a point load on one of them (test_contact's distributor, on a finer plate). Every rank
// computes every tie, all their nodes being on every rank, so an owned node's tie forces add
// up in the one-rank order.
TEST(Distributed, TiedContactHashIsTheOneRankRuns) {
  io::Deck deck = io::Deck::fromString(test::tiedDistributorDeck(16, 2, 2), "tied.toml");
  const scene::Scene s = scene::buildScene(deck);
  const Outcome one = oneRank(s), many = distributed(s);
  EXPECT_EQ(many.hash, one.hash) << Comm::world().size() << " ranks";
}

// A restitution probe on ranks (D-69): a grain bouncing off a fixed rigid block; the probe's
// tagged particles are every rank's, its mean velocity summed over the ranks each cycle.
TEST(Distributed, RestitutionProbeOnRanksIsTheOneRankRuns) {
  const scene::Scene s = deckScene("verification/bounce_cor.toml", "\"40 us\"");
  const Outcome one = oneRank(s);
  Real cor_one = 0.0;  // rank 0's, summed to every rank
  if (Comm::world().root()) {
    auto solver = driver::makeSolver(s, driver::Backend::OpenMP, 1);
    test::runToEnd(*solver);
    cor_one = solver->contact().probes().at(0).cor();
  }
  Comm::world().sum(&cor_one, 1);
  parallel::DistributedSolver solver(s, Comm::world(), driver::Backend::OpenMP, 1);
  while (!solver.done()) solver.step();
  EXPECT_EQ(solver.stateHash(), one.hash);
  const Real cor = solver.local().contact().probes().at(0).cor();
  EXPECT_GT(cor, 0.3);               // the grain bounced
  EXPECT_NEAR(cor, cor_one, 1e-12);  // the ranks' sums in another order: round-off
}

// The small land mine bed on ranks (D-72): the charge converts at 10.5 us (uncoupled, new
// particles), the soil within 28 mm is adaptable (bonded particles releasing at 25 % principal
// strain) inside a transition layer, contact of nodes and particles with the plate and of free
// particles with the plain soil's faces, two symmetry planes.
TEST(Distributed, LandmineHashIsTheOneRankRuns) {
  expectRankIndependent("landmine/small_flat_plate.toml", "\"30 us\"");
}

// Contact on master surfaces that change (D-77). A projectile and a plate erode into each
// other, each the other's master (86 elements erode, faces leave both surfaces and the faces
// beneath join them); a plate resting on a charge whose elements convert one by one at 15 %
// principal strain (its bottom nodes slaves of the charge's faces). Every rank hears of each rank's departed elements and rebuilds the
// surface from the model's elements in the one-rank order.
TEST(Distributed, ErodingContactSurfacesHashIsTheOneRankRuns) {
  expectRankIndependent("tests/data/eroding_on_ranks.toml", "\"20 us\"");
}

TEST(Distributed, ConvertingContactSurfaceHashIsTheOneRankRuns) {
  expectRankIndependent("tests/data/converting_surface_on_ranks.toml", "\"10 us\"");
}

// Interrupted at cycle 200 of 388, with 82 elements eroded: the file holds the surfaces as
// eroded; a reader on another rank count takes them and relearns its elements' statuses.
TEST(Distributed, ErodingContactRestartsCrossRankCountsBitForBit) {
  expectRestartsCrossRankCounts(deckScene("tests/data/eroding_on_ranks.toml", "\"20 us\""), 200,
                                "eroding");
}

}  // namespace
}  // namespace ejecta

int main(int argc, char** argv) {
  ejecta::parallel::Comm::init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (!ejecta::parallel::Comm::world().root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  // Any rank's failure fails the run (mpirun returns the first nonzero code).
  return RUN_ALL_TESTS();
}
