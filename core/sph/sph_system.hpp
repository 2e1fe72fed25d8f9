/// \file
/// The SPH system: neighbour upkeep (Verlet lists, periodic re-sorting), velocity gradient,
/// material per part, pair forces and the particles' CFL step. Its force array is the
/// particles' acceleration; the particle integrator gathers it with contact's.
#pragma once

#include <vector>

#include "backends/array.hpp"
#include "core/driver/step_control.hpp"
#include "core/fields/state.hpp"
#include "core/scene/device_model.hpp"
#include "core/sph/neighbor_search.hpp"
#include "kernels/sph/sph_update.hpp"

namespace ejecta::sph {

/// Periodic axes of the scene's [sph] table.
Periodic scenePeriodic(const scene::Scene& s);

template <class Exec>
class SphSystem {
 public:
  /// Per-part constants and models, the skin, the first neighbour lists.
  void setup(const scene::Scene& s, const State& st);
  /// Rebuilds the lists when particles moved past the skin, re-sorting the particles by cell
  /// every `reorder_interval` builds; true when the particles were permuted.
  bool maintainNeighbors(State& st, Real dt);
  /// Velocity gradient, material, forces (into the particles' acceleration) at the state's
  /// time for the step dt just taken. Returns the smallest CFL step (kind None without one).
  /// Throws NumericalFailure for a particle with a non-finite state.
  driver::StepLimit computeForces(State& st, Real dt);
  /// Zero SPH accelerations and heating (a phase without SPH sums: particles fly ballistically
  /// and keep their internal energy).
  void clearForces(State& st) const {
    st.particles.acceleration().fill(0.0);
    st.particles.heating().fill(0.0);
  }
  /// The population changed (births, restart): per-part data stays, the lists are rebuilt.
  void populationChanged(const State& st);
  /// After a restart read the archived build: the same lists as the interrupted run's.
  void restore(const State& st);

  const NeighborSearch& neighbors() const { return neighbors_; }
  template <class Ar>
  void archive(Ar& ar) {
    neighbors_.archive(ar);
  }

 private:
  void buildNeighbors(const State& st);
  SphViews views(State& st);
  [[noreturn]] void reportFailure(const State& st, Index i) const;

  const scene::Scene* scene_ = nullptr;
  std::vector<scene::DeviceModel> models_;  ///< per part (indexed by part)
  Array<Real> part_params_{"ejecta::sph::part_params"};
  int uniform_kernel_ = -1;  ///< the particle parts' common kernel, -1 when they differ
  std::vector<Index> part_memory_;
  Real skin_ = 0;
  Periodic periodic_{};
  NeighborSearch neighbors_;
};

/// The particles' central-difference step (see kernels/sph/sph_update.hpp SphIntegrate).
template <class Exec>
Real integrateParticles(State& st, View<const Real> contact_force, const Periodic& periodic,
                        const Real gravity[3], Real dt_avg, Real dt_new);

}  // namespace ejecta::sph
