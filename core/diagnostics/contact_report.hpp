/// \file
/// What rcforc.csv and summary.json report per contact.
#pragma once

#include <string>

#include "backends/types.hpp"

namespace ejecta::diagnostics {

struct ContactReport {
  std::string name;
  Real force[3] = {0, 0, 0};    ///< on the master surface at the last force pass (N)
  Real impulse[3] = {0, 0, 0};  ///< integral of that force over time (N s)
  /// Moment of the master's force about the contact's moment_point at the last pass (N m).
  Real moment[3] = {0, 0, 0};
  Real velocity[3] = {0, 0, 0}, displacement[3] = {0, 0, 0};  ///< the master's rigid body
  Index active = 0;          ///< slaves in contact at the last pass
  Real max_penetration = 0;  ///< largest penetration over the run (m)
  Index builds = 0;          ///< candidate searches
  std::int64_t punched = 0;  ///< slaves lost from contact deeper than the tracking depth (run)
  /// Work the contact's springs and dampers took from the model (J; LS-DYNA's sleout): its
  /// share of the contact energy. Negative: the contact gave more than it stored.
  Real energy = 0;
};

}  // namespace ejecta::diagnostics
