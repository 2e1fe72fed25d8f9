/// \file
/// The Taylor bar deck of inputs/verification, run with overrides; returns the final solver.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta::test {

struct TaylorBarResult {
  Real final_length;  ///< largest z of any node (m)
  driver::Energies energies;
};

inline TaylorBarResult runTaylorBar(const std::vector<std::string>& overrides) {
  io::Deck deck = io::Deck::fromFile(sourceDir() + "/inputs/verification/taylor_bar.toml");
  for (const auto& o : overrides) deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = makeTestSolver(s);
  runToEnd(*solver);
  const auto& x = solver->nodes().position();
  Real zmax = 0;
  for (Index n = 0; n < solver->nodes().size(); ++n) zmax = std::max(zmax, x[3 * n + 2]);
  return {zmax, solver->energies()};
}

}  // namespace ejecta::test
