/// \file
/// The solver: a State and the systems a scene needs, run by the cycle protocol of
/// docs/architecture.md, phase by phase. Templated on the execution space; makeSolver() is the
/// one runtime -> template switch.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/contact/contact_system.hpp"
#include "core/diagnostics/energies.hpp"
#include "core/diagnostics/numerical_failure.hpp"
#include "core/driver/phases.hpp"
#include "core/driver/rank_links.hpp"
#include "core/driver/step_control.hpp"
#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"
#include "core/sph/neighbor_search.hpp"

namespace ejecta::parallel {
class RankArchiveWriter;
class RankArchiveReader;
}  // namespace ejecta::parallel

namespace ejecta::io {
class H5File;
}

namespace ejecta::driver {

enum class Backend { Serial, OpenMP };

using diagnostics::Energies;
using diagnostics::PartSums;

class Solver {
 public:
  virtual ~Solver() = default;

  /// One cycle: integrate (nodes, particles), advance t, forces of every running system at the
  /// new state, the next step; then the phase boundary check.
  virtual void step() = 0;

  /// Births (count-then-fill): `count` owned particles appended and filled by fill(particles,
  /// their range), then sorted by part; the systems are told (neighbour lists, contact
  /// slaves). The entry point of the FEM -> SPH conversion. Needs the SPH system.
  virtual void birthParticles(Index count,
                              const std::function<void(ParticleState&, Range)>& fill) = 0;

  /// Complete state to an HDF5 restart file (written to path + ".tmp", then renamed).
  virtual void writeCheckpoint(const std::string& path) = 0;
  /// Replaces the state by a restart file's, sized from the file (the particle count may differ
  /// from the deck's after births); throws io::DeckError when the file is unreadable, truncated
  /// or does not match this scene (node and element counts), and, unless allow_changed_deck,
  /// when it was written by a different deck (naming the first line that differs).
  virtual void readCheckpoint(const std::string& path, bool allow_changed_deck = false) = 0;
  /// A rank's piece through the one-rank layout (core/parallel/rank_archive.hpp): the same
  /// archive as a checkpoint's, mapped by global id.
  virtual void archiveTo(parallel::RankArchiveWriter& w) = 0;
  virtual void archiveFrom(parallel::RankArchiveReader& r) = 0;

  virtual Energies energies() const = 0;
  virtual std::vector<PartSums> partSums() const = 0;
  std::string stateHash() const { return diagnostics::stateHash(state_); }

  Real time() const { return state_.clock.time; }
  std::int64_t cycle() const { return state_.clock.cycle; }
  /// True once the end time (to 1e-12 relative) or max_cycles is reached, or nothing is left
  /// to integrate (endReason()).
  bool done() const {
    return time() >= scene_.run.end_time * (1 - 1e-12) ||
           (scene_.run.max_cycles > 0 && cycle() >= scene_.run.max_cycles) || !end_reason_.empty();
  }
  /// Why the run ends before its end time (empty while it does not): nothing left to integrate.
  const std::string& endReason() const { return end_reason_; }
  /// Threads the solver's execution space runs on.
  virtual int threads() const = 0;
  /// Step the next cycle will take (s) and what limits it.
  Real nextDt() const { return state_.clock.dt_next; }
  const StepLimit& limit() const { return limit_; }
  /// What limits the next step, for glstat: kind "element", "particle", "contact", "tied" or
  /// "none"; name the part's (element, particle) or the contact's; id the element's or
  /// particle's persistent id, or the contact slave's (node index or particle id).
  struct LimitingEntity {
    std::string kind = "none", name;
    std::int64_t id = -1;
  };
  LimitingEntity limitingEntity() const;
  /// "element N of part 'P'", "particle N of part 'P'", "particle N in contact 'C'", "nothing".
  std::string limitingDescription() const;
  Index erodedCount() const { return diagnostics::erodedCount(state_.hexes); }

  State& state() { return state_; }
  const State& state() const { return state_; }
  NodeState& nodes() { return state_.nodes; }
  HexState& hexes() { return state_.hexes; }
  ParticleState& particles() { return state_.particles; }
  const NodeState& nodes() const { return state_.nodes; }
  const HexState& hexes() const { return state_.hexes; }
  const ParticleState& particles() const { return state_.particles; }
  /// Neighbour lists of the SPH system (empty when it does not run).
  virtual const sph::NeighborSearch& neighbors() const = 0;
  const contact::ContactSystem& contact() const { return contact_; }
  const scene::Scene& scene() const { return scene_; }
  const PhasePlan& phases() const { return plan_; }
  /// Index of the running phase in phases().
  std::size_t phase() const { return phase_; }
  std::size_t stateBytes() const { return state_.bytes(); }
  /// Per gauge (deck order): the persistent id of the particle its element's material became
  /// at the tracer, once the element has converted (-1 before).
  const std::vector<std::int64_t>& gaugeParticles() const { return gauge_particle_; }

 protected:
  Solver(const scene::Scene& s, std::shared_ptr<RankLinks> links)
      : scene_(s),
        plan_(planPhases(s)),
        gauge_particle_(s.gauges.size(), -1),
        links_(std::move(links)) {}

  const scene::Scene& scene_;
  PhasePlan plan_;
  std::size_t phase_ = 0;
  State state_;
  StepLimit limit_;
  contact::ContactSystem contact_;
  std::string end_reason_;
  std::vector<std::int64_t> gauge_particle_;
  std::shared_ptr<RankLinks> links_;  ///< the other ranks (null: one rank)
};

/// Builds the solver for a backend (the one runtime -> template switch). threads applies to
/// OpenMP. links: for one rank's piece of a distributed run (core/parallel/), else null.
/// Throws io::DeckError for scenes that cannot run (e.g. nothing deformable).
std::unique_ptr<Solver> makeSolver(const scene::Scene& s, Backend backend, int threads,
                                   std::shared_ptr<RankLinks> links = nullptr);

const char* backendName(Backend b);

/// Restart files, one layout for any rank count. writeRestart: on the writing rank (`writes`)
/// the file goes to path + ".tmp" with its header (format, deck, the model's counts), then
/// body(&file), then the completion mark and the rename; elsewhere body(nullptr) (a collective
/// body runs on every rank).
void writeRestart(const std::string& path, const scene::Scene& model, Index nodes, Index elements,
                  Index particles, bool writes, const std::function<void(io::H5File*)>& body);
/// Opens a restart file after checking it: an Ejecta restart, complete, the model's node and
/// element counts, written by this deck unless allow_changed_deck (else io::DeckError naming
/// the first line that differs). Returns the particle count it holds.
io::H5File openRestart(const std::string& path, const scene::Scene& model, Index nodes,
                       Index elements, bool allow_changed_deck, std::int64_t* particles);

}  // namespace ejecta::driver
