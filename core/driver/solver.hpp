/// \file
/// The explicit FEM solver: state built from a scene, one central-difference cycle per step(),
/// energies and the state hash. Templated on the execution space; makeSolver() is the one
/// runtime -> template switch.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "backends/array.hpp"
#include "core/contact/contact_system.hpp"
#include "core/fields/hex_state.hpp"
#include "core/fields/node_state.hpp"
#include "core/fields/particle_state.hpp"
#include "core/scene/scene.hpp"
#include "core/sph/neighbor_search.hpp"

namespace ejecta::driver {

enum class Backend { Serial, OpenMP };

/// Global energies (J). ratio = total / (initial total + external work). contact: the energy
/// the contact springs hold and their dampers dissipated (minus the work of contact forces).
struct Energies {
  Real kinetic = 0, internal = 0, hourglass = 0, viscous = 0, contact = 0, external_work = 0;
  Real total = 0;
  Real ratio = 1;
};

/// Per-part sums: energies (J), momentum (kg m/s), mass (kg). Kinetic energy and momentum of a
/// part use each element's m/8 share of its nodes.
struct PartSums {
  Real kinetic = 0, internal = 0, hourglass = 0, viscous = 0;
  Real momentum[3] = {0, 0, 0};
  Real mass = 0;
  PartSums& operator+=(const PartSums& o) {
    kinetic += o.kinetic;
    internal += o.internal;
    hourglass += o.hourglass;
    viscous += o.viscous;
    for (int i = 0; i < 3; ++i) momentum[i] += o.momentum[i];
    mass += o.mass;
    return *this;
  }
};

/// A numerical failure that stops the run (exit code 3): names the entity, part and time.
class NumericalFailure : public std::runtime_error {
 public:
  NumericalFailure(const std::string& what, Index element, Index part, Real time)
      : std::runtime_error(what), element_(element), part_(part), time_(time) {}
  Index element() const { return element_; }
  Index part() const { return part_; }
  Real time() const { return time_; }

 private:
  Index element_, part_;
  Real time_;
};

class Solver {
 public:
  virtual ~Solver() = default;

  /// One cycle: nodes (forces -> v -> x), then elements (strain rate -> stress -> forces, dt).
  virtual void step() = 0;
  /// The two halves of step(), public for verification tests that prescribe motion.
  virtual Real integrateNodes(Real dt_avg, Real dt_new) = 0;
  virtual void updateElements(Real dt) = 0;
  /// The particle halves (no-ops without particles).
  virtual Real integrateParticles(Real dt_avg, Real dt_new) = 0;
  virtual void updateParticles(Real dt) = 0;

  /// Complete state to an HDF5 restart file (written to path + ".tmp", then renamed).
  virtual void writeCheckpoint(const std::string& path, const std::string& deck_hash) = 0;
  /// Replaces the state by a restart file's; throws io::DeckError when the file is unreadable,
  /// truncated or does not match this scene (counts of nodes, elements, particles).
  virtual void readCheckpoint(const std::string& path) = 0;

  virtual Energies energies() = 0;
  virtual std::vector<PartSums> partSums() = 0;
  virtual std::string stateHash() const = 0;

  Real time() const { return time_; }
  std::int64_t cycle() const { return cycle_; }
  /// True once the end time (to 1e-12 relative) or max_cycles is reached.
  bool done() const {
    return time_ >= scene_.run.end_time * (1 - 1e-12) ||
           (scene_.run.max_cycles > 0 && cycle_ >= scene_.run.max_cycles);
  }
  /// Threads the solver's execution space runs on.
  virtual int threads() const = 0;
  /// Step the next cycle will take (s) and the element limiting it.
  Real nextDt() const { return dt_next_; }
  Index limitingElement() const { return dt_element_; }
  /// Particle limiting the next step (-1 when an element does).
  Index limitingParticle() const { return dt_particle_; }
  /// "element N of part 'P'", "particle N of part 'P'" or "particle N in contact 'C'".
  std::string limitingDescription() const;
  Index erodedCount() const;

  NodeState& nodes() { return nodes_; }
  HexState& hexes() { return hexes_; }
  const NodeState& nodes() const { return nodes_; }
  const HexState& hexes() const { return hexes_; }
  ParticleState& particles() { return particles_; }
  const ParticleState& particles() const { return particles_; }
  const sph::NeighborSearch& neighbors() const { return neighbors_; }
  const contact::ContactSystem& contact() const { return contact_; }
  const scene::Scene& scene() const { return scene_; }
  std::size_t stateBytes() const;

 protected:
  explicit Solver(const scene::Scene& s) : scene_(s) {}

  const scene::Scene& scene_;
  NodeState nodes_;
  HexState hexes_;
  ParticleState particles_;
  sph::NeighborSearch neighbors_;
  contact::ContactSystem contact_;
  Index dt_particle_ = -1;
  bool dt_contact_ = false;  ///< contact limits the next step
  Real contact_limit_ = 0;   ///< the contact step limit of the last pass
  Real time_ = 0, dt_prev_ = 0, dt_next_ = 0, external_work_ = 0, initial_total_ = 0;
  Index dt_element_ = -1;
  std::int64_t cycle_ = 0;
};

/// Builds the solver for a backend (the one runtime -> template switch). threads applies to
/// OpenMP. Throws io::DeckError for scenes that cannot run (e.g. nothing deformable).
std::unique_ptr<Solver> makeSolver(const scene::Scene& s, Backend backend, int threads);

const char* backendName(Backend b);

}  // namespace ejecta::driver
