/// \file
/// Determinism: one deck on Serial, OpenMP x1 and OpenMP x2 gives the same state_hash (and
/// bitwise-equal energies). The Taylor bar has 4320 elements: reductions span many blocks.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct Result {
  std::string hash;
  driver::Energies energies;
};

Result runOn(driver::Backend b, int threads) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/taylor_bar.toml");
  deck.applyOverride("run.end_time=\"12 us\"");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = driver::makeSolver(s, b, threads);
  test::runToEnd(*solver);
  return {solver->stateHash(), solver->energies()};
}

TEST(Determinism, SameStateHashOnEveryBackendAndThreadCount) {
  const Result serial = runOn(driver::Backend::Serial, 1);
#if defined(EJECTA_HAVE_OPENMP)
  for (int threads : {1, 2}) {
    const Result omp = runOn(driver::Backend::OpenMP, threads);
    EXPECT_EQ(omp.hash, serial.hash) << "OpenMP x" << threads;
    EXPECT_EQ(std::memcmp(&omp.energies, &serial.energies, sizeof(driver::Energies)), 0);
  }
#endif
  EXPECT_EQ(serial.hash.size(), 16u);
}

}  // namespace
}  // namespace ejecta
