/// \file
/// The State: every entity the run integrates (nodes, hexahedra, particles; shells later) and
/// the run clock. Systems read and write it; writers and diagnostics only read it.
#pragma once

#include <cstdint>

#include "core/fields/hex_state.hpp"
#include "core/fields/node_state.hpp"
#include "core/fields/particle_state.hpp"

namespace ejecta {

/// Time, the two steps of the central-difference scheme, and the cycle count.
struct RunClock {
  Real time = 0;
  Real dt_prev = 0;     ///< step of the last cycle, dt^{n-1/2}
  Real dt_next = 0;     ///< step the next cycle takes, dt^{n+1/2}
  Real dt_initial = 0;  ///< the step of the initial state (the floor is a fraction of it)
  std::int64_t cycle = 0;
};

/// Energy entering and present at the start, for the energy ratio (J).
struct EnergyBudget {
  Real external_work = 0;  ///< work of gravity, loads, constraints and springs so far
  Real initial_total = 0;  ///< total energy at t = 0
  Real conversion = 0;     ///< kinetic energy removed by FEM -> SPH conversion so far
};

struct State {
  NodeState nodes;
  HexState hexes;
  ParticleState particles;
  RunClock clock;
  EnergyBudget budget;

  std::size_t bytes() const { return nodes.bytes() + hexes.bytes() + particles.bytes(); }

  /// Restart archive: the clock, the budget and every entity array. The reader sizes the
  /// entity states from the file first (births change the particle count).
  /// `with_particles`: the model has particles (a rank of a distributed run may hold none).
  template <class Ar>
  void archive(Ar& ar, bool with_particles) {
    ar.scalar("time", clock.time), ar.scalar("dt_prev", clock.dt_prev);
    ar.scalar("dt_next", clock.dt_next), ar.scalar("cycle", clock.cycle);
    ar.scalar("dt_initial", clock.dt_initial);
    ar.scalar("external_work", budget.external_work);
    ar.scalar("initial_total", budget.initial_total);
    ar.scalar("conversion_energy", budget.conversion);
    nodes.archive(ar);
    hexes.archive(ar);
    if (with_particles) particles.archive(ar);
  }
};

}  // namespace ejecta
