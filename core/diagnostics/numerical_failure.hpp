/// \file
/// A numerical failure that stops the run (exit code 3): names the entity, part and time.
#pragma once

#include <stdexcept>
#include <string>

#include "backends/types.hpp"

namespace ejecta {

class NumericalFailure : public std::runtime_error {
 public:
  NumericalFailure(const std::string& what, Index entity, Index part, Real time)
      : std::runtime_error(what), entity_(entity), part_(part), time_(time) {}
  /// Element or particle index (-1 when no single entity is at fault).
  Index element() const { return entity_; }
  Index part() const { return part_; }
  Real time() const { return time_; }

 private:
  Index entity_, part_;
  Real time_;
};

}  // namespace ejecta
