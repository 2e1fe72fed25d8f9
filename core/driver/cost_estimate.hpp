/// \file
/// The cost estimate `ejecta check` prints and `ejecta run` prints after its first cycles:
/// cycles from the initial step, the mesh's measured cost per cycle, and the particles the
/// run will have priced from a short timed SPH step of each particle part on this machine.
#pragma once

#include <string>
#include <vector>

#include "core/driver/solver.hpp"

namespace ejecta::driver {

/// What a part's particles will cost: how many the run will have free at most (its free
/// particles now, its bonded ones, nq^3 per converting element without bonded particles),
/// the neighbours each will list (the part's CSLH: 4/3 pi (2 CSLH)^3 spacings inside the
/// support, at most its neighbour budget) and the wall time per listed pair measured here.
struct ParticleCost {
  Index part = 0;
  Index particles = 0;
  double neighbours = 0;
  double seconds_per_pair = 0;
};

/// Per particle part with particles to come, timed on a small lattice of its own material and
/// SPH settings (backend and threads as the run's; about 0.1 s each).
std::vector<ParticleCost> particleCosts(const scene::Scene& s, const ParticleState& P,
                                        Backend backend, int threads);

/// The estimate's lines: cycles >= end time / dt0; wall time from the mesh alone (cycles x
/// mesh_per_cycle, measured over `timed` cycles, `how`) to that plus every particle to come
/// free from the start (expanding gas lists fewer neighbours than its CSLH says, but list
/// builds, contact and a falling step are not priced: the land mine measured 5.6 s against
/// 0.8 to 5.4 s on 2 threads).
std::string costEstimate(const scene::Scene& s, double dt0, double mesh_per_cycle, int timed,
                         const std::string& how, const std::vector<ParticleCost>& particles);

}  // namespace ejecta::driver
