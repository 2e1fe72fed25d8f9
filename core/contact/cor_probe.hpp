/// \file
/// COR probes ([[cor_probe]]): the particles inside a box at t = 0, and the extremes of their
/// mean normal velocity, whose ratio is the coefficient of restitution contact damping gives.
#pragma once

#include <string>
#include <vector>

#include "core/contact/contact_links.hpp"
#include "core/fields/particle_state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::contact {

/// COR probe state: the tagged particles by global id, and the extremes of their mean normal
/// velocity.
struct CorProbeState {
  std::string name;
  Real normal[3] = {0, 0, 1};
  std::vector<GlobalId> ids;
  std::vector<Index> index;       ///< their current particle indices
  Real inbound = 0, rebound = 0;  ///< most negative, and the latest, mean normal velocity
  Real cor() const { return inbound < 0.0 ? rebound / -inbound : 0.0; }
};

class CorProbes {
 public:
  /// Tags each probe's particles (by global id, so re-sorting and births keep them). On ranks
  /// (links) each rank tags its owned ones and every rank learns every tag; each sample sums
  /// the owned tagged particles' velocities over the ranks (rank order: the one-rank means to
  /// round-off).
  void setup(const scene::Scene& s, const ParticleState& particles,
             const ContactLinks* links = nullptr);
  bool empty() const { return probes_.empty(); }
  /// Particles were permuted or born: find the tagged ones again at the next sample.
  void invalidate() { index_stale_ = true; }
  /// Samples the mean normal velocity of every probe's particles.
  void sample(const ParticleState& particles);
  const std::vector<CorProbeState>& list() const { return probes_; }

  template <class Ar>
  void archive(Ar& ar) {
    for (std::size_t i = 0; i < probes_.size(); ++i) {
      ar.scalar("probe/" + std::to_string(i) + "/inbound", probes_[i].inbound);
      ar.scalar("probe/" + std::to_string(i) + "/rebound", probes_[i].rebound);
    }
    index_stale_ = true;
  }

 private:
  std::vector<CorProbeState> probes_;
  bool index_stale_ = true;
  const ContactLinks* links_ = nullptr;
};

}  // namespace ejecta::contact
