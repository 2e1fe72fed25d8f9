/// \file
/// Determinism: one deck on Serial, OpenMP x1 and OpenMP x2 gives the same state_hash (and
/// bitwise-equal energies). The Taylor bar has 4320 elements: reductions span many blocks.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "core/fem/hex_system.hpp"
#include "core/fem/node_integrator.hpp"
#include "core/fields/initial_state.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct Result {
  std::string hash;
  driver::Energies energies;
};

Result runOn(const std::string& deck_name, const std::string& end_time, driver::Backend b,
             int threads, const std::vector<std::string>& sets) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/" + deck_name);
  deck.applyOverride("run.end_time=\"" + end_time + "\"");
  for (const std::string& o : sets) deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = driver::makeSolver(s, b, threads);
  test::runToEnd(*solver);
  return {solver->stateHash(), solver->energies()};
}

void expectSameEverywhere(const std::string& deck, const std::string& end_time,
                          const std::vector<std::string>& sets = {}) {
  const Result serial = runOn(deck, end_time, driver::Backend::Serial, 1, sets);
#if defined(EJECTA_HAVE_OPENMP)
  for (int threads : {1, 2}) {
    const Result omp = runOn(deck, end_time, driver::Backend::OpenMP, threads, sets);
    EXPECT_EQ(omp.hash, serial.hash) << deck << " OpenMP x" << threads;
    EXPECT_EQ(std::memcmp(&omp.energies, &serial.energies, sizeof(driver::Energies)), 0) << deck;
  }
#endif
  EXPECT_EQ(serial.hash.size(), 16u);
}

TEST(Determinism, SameStateHashOnEveryBackendAndThreadCount) {
  expectSameEverywhere("taylor_bar.toml", "12 us");
}

// SPH particles: neighbour lists, reordering, material and force passes.
TEST(Determinism, SphImpactIsBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("sph_impact.toml", "10 us");
}

// Contact: particles on a deformable plate with friction, FEM nodes on a guided spring mass.
TEST(Determinism, ContactIsBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("contact_plate.toml", "15 us");
}

// Soil (2048 elements) and a detonating C-4 cube (512): the EOS, burn and strength kernels.
TEST(Determinism, ConversionIsBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("charge_conversion.toml", "10 us");  // converts at 4 us
}

// Bonded particles on a plate whose elements convert by strain from about 1 us on: releases,
// reactions gathered to the nodes, the parents' heating.
TEST(Determinism, BondedParticlesAreBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("bonded_impact.toml", "4 us");
}

// The quarter land mine: symmetry planes (mirror entries in the lists), bonded particles, the
// charge converting at 10.5 us, contact on the plate.
TEST(Determinism, SymmetryPlanesAreBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("../landmine/small_flat_plate.toml", "14 us");
}

// h = "auto" on the quarter land mine: ellipsoidal pair terms through the symmetry planes'
// images, the corrected gradient's unsymmetric M, the lists' ellipsoidal test.
TEST(Determinism, EllipsoidalSmoothingIsBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("../landmine/small_flat_plate.toml", "14 us",
                       {"part.charge.conversion.h=\"auto\"", "part.charge.sph.cslh=1.2"});
}

// The viscosity limiter: every element reads its face neighbours' directional rates.
TEST(Determinism, MonotonicViscosityIsBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("noh_spherical.toml", "0.3 s");
}

TEST(Determinism, BlastMaterialsAreBitwiseIdenticalAcrossThreads) {
  expectSameEverywhere("blast_materials.toml", "3 us");
}

// D-82: the element pass sums a node's corners into it where one run of the pass loads it,
// and stores them for the gather elsewhere; which nodes those are follows the run count, the
// sums must not. The Taylor bar (4320 elements, three reduction blocks of batches) on 1, 2 and 3
// runs, 40 cycles: bitwise the same nodes, with the gathered set growing.
TEST(Determinism, RunsOfTheElementPassMoveNoBit) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/taylor_bar.toml");
  const scene::Scene s = scene::buildScene(deck);
  std::vector<std::vector<Real>> x, v;
  std::vector<Index> gathered;
  for (const Index runs : {1, 2, 3}) {
    State st;
    initializeState(s, st);
    fem::NodeIntegrator<Serial> nodes;
    fem::HexSystem<Serial> hex;
    nodes.setup(s, st);
    hex.setup(s, st, runs);
    const Real dt = 0.5 * hex.computeForces(st, 0.0).dt;
    for (int cycle = 0; cycle < 40; ++cycle) {
      nodes.integrate(st, hex.cornerForces(), {}, {}, cycle == 0 ? 0.5 * dt : dt, dt);
      hex.computeForces(st, dt);
    }
    const auto xs = hostRead(st.nodes.position());
    const auto vs = hostRead(st.nodes.velocity());
    x.emplace_back(xs.begin(), xs.end());
    v.emplace_back(vs.begin(), vs.end());
    gathered.push_back(hex.gatheredNodes());
  }
  EXPECT_EQ(gathered[0], 0);  // one run: every node summed directly
  EXPECT_GT(gathered[1], 0);
  EXPECT_GT(gathered[2], gathered[1]);
  for (std::size_t k = 1; k < x.size(); ++k) {
    EXPECT_EQ(std::memcmp(x[k].data(), x[0].data(), x[0].size() * sizeof(Real)), 0) << k + 1;
    EXPECT_EQ(std::memcmp(v[k].data(), v[0].data(), v[0].size() * sizeof(Real)), 0) << k + 1;
  }
  EXPECT_NE(v[0], std::vector<Real>(v[0].size(), 0.0));  // the bar moves
}

}  // namespace
}  // namespace ejecta
