/// \file
/// What a run reports about itself: the start-up banner and summary.json. Both read the Scene,
/// the State and a few facts only the driver knows (RunFacts), never the solver.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/contact/cor_probe.hpp"
#include "core/diagnostics/contact_report.hpp"
#include "core/diagnostics/energies.hpp"
#include "core/diagnostics/health_warning.hpp"
#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"
#include "core/sph/neighbor_search.hpp"

namespace ejecta::io {

/// One COR probe's result.
struct CorReport {
  std::string name;
  Real inbound = 0, rebound = 0, cor = 0;
  std::size_t particles = 0;
};

/// The driver's side of the report.
struct RunFacts {
  std::string backend;
  int threads = 1;
  Real dt_next = 0;
  std::string limiting;                         ///< what limits dt_next
  std::optional<sph::NeighborStats> neighbors;  ///< when the SPH system runs
  std::vector<std::string> phases;              ///< "'name' from t s: systems"
  std::vector<diagnostics::ContactReport> contacts;
  std::vector<CorReport> probes;
  Index eroded = 0;
  /// A distributed run: its ranks, the model's counts (the state holds one rank's piece) and
  /// the wall time the slowest rank spent in halo exchanges and step reductions.
  struct Ranks {
    int ranks = 1;
    Index nodes = 0, elements = 0;
    double halo_s = 0, reduce_s = 0;
    Index max_ghost_nodes = 0;
    /// Per rank at most: ghost nodes only contact brings, and of them those travelling at the
    /// end (the nodes of faces near the rank's slaves, D-79).
    Index max_contact_ghosts = 0, max_contact_travelling = 0;
    double imbalance = 1;  ///< largest / mean local (owned + ghost) element count
    /// SPH particles in the model; per rank at most this many ghosts at the end; particles that
    /// changed owner at list builds; the particle halo's time on the slowest rank; largest /
    /// mean owned particle count at the end.
    Index particles = 0, max_ghost_particles = 0;
    /// The model's bonded particles and converted elements at the end (sums of the owned).
    Index bonded_particles = 0, converted_elements = 0;
    std::int64_t migrated = 0, rebalances = 0;
    double particle_halo_s = 0, particle_imbalance = 1;
    std::array<Real, 3> lo{0, 0, 0}, hi{0, 0, 0};  ///< the model's final bounding box (m)
  };
  std::optional<Ranks> ranks;
};

/// How the run ended and what it cost.
struct RunOutcome {
  std::string status;  ///< completed | stopped | numerical_failure
  std::string failure, restarted_from;
  std::string end_reason;  ///< why the run ended before its end time (empty: it did not)
  std::vector<std::string> checkpoints;
  double wall_seconds = 0, loop_seconds = 0;
  std::int64_t cycles = 0;
  double ns_per_element_cycle = 0;
  diagnostics::Energies energies;
  std::vector<diagnostics::PartSums> parts;
  std::string state_hash;
  /// Field series (snapshots = 0: none).
  std::size_t field_snapshots = 0;
  double field_seconds = 0;
  std::uintmax_t field_last_bytes = 0;
  std::vector<diagnostics::HealthWarning> warnings;
};

/// Start-up banner: version, deck, backend, counts per part, phases, SPH lists, initial step,
/// mesh quality, contacts.
std::vector<std::string> bannerLines(const scene::Scene& s, const State& st, const RunFacts& f);

/// The closing lines of the contacts: each one's impulse (and, for a symmetric model, the full
/// model's) and energy.
std::vector<std::string> contactLines(const scene::Scene& s,
                                      const std::vector<diagnostics::ContactReport>& contacts);

/// The probes' records for summary.json, and their closing lines.
std::vector<CorReport> corReports(const std::vector<contact::CorProbeState>& probes);
std::vector<std::string> probeLines(const std::vector<CorReport>& probes);

/// summary.json, written atomically (temporary name, then renamed).
void writeSummary(const std::filesystem::path& path, const scene::Scene& s, const State& st,
                  const RunFacts& f, const RunOutcome& o);

}  // namespace ejecta::io
