/// \file
/// `ejecta run` on several ranks (started by mpirun): the cycles of a DistributedSolver, the
/// whole model's glstat.csv and matsum.csv, progress lines and summary.json, written by rank 0.
#pragma once

#include <ostream>

#include "core/driver/run.hpp"
#include "core/parallel/comm.hpp"

namespace ejecta::parallel {

/// Collective. Throws io::DeckError (on every rank) for a scene or option the distributed layer
/// does not run yet. A numerical failure on any rank ends every rank with exit code 3.
driver::RunResult runDistributed(const scene::Scene& s, const driver::RunOptions& opts,
                                 const Comm& comm, std::ostream& out, std::ostream& err);

/// `ejecta run`: the distributed run on the world's ranks when there are several, else
/// driver::runScene.
inline driver::RunResult runOnRanks(const scene::Scene& s, const driver::RunOptions& opts,
                                    std::ostream& out, std::ostream& err) {
  const Comm& world = Comm::world();
  if (world.size() > 1) return runDistributed(s, opts, world, out, err);
  return driver::runScene(s, opts, out, err);
}

}  // namespace ejecta::parallel
