/// \file
/// One run-health warning (core/driver/health.hpp raises them; the log and summary.json list
/// them).
#pragma once

#include <cstdint>
#include <string>

#include "backends/types.hpp"

namespace ejecta::diagnostics {

struct HealthWarning {
  std::string name;     ///< one of scene::kHealthChecks
  std::string message;  ///< what, where (entity, part) and how far past the threshold
  Real time = 0;
  std::int64_t cycle = 0;
  Index entity = -1, part = -1;
  std::int64_t count = 1;  ///< samples at which the check fired
};

}  // namespace ejecta::diagnostics
