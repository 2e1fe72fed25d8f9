/// \file
/// Step control: every system proposes the step it allows (a StepLimit: dt, what kind of entity,
/// which one); the controller applies the time-step scale factor and dt_max once and keeps the
/// smallest. With several ranks, RankLinks::reduceStep takes the smallest over the ranks.
#pragma once

#include <limits>

#include "backends/types.hpp"

namespace ejecta::driver {

/// Remote: the limiting entity lives on another rank (a distributed run).
enum class LimitKind { None, Element, Particle, Contact, Remote };

struct StepLimit {
  Real dt = std::numeric_limits<Real>::infinity();
  LimitKind kind = LimitKind::None;
  Index index = -1;  ///< element or particle index (contact names its slave itself)
};

struct StepControl {
  Real tssf = 0.9;  ///< scale on the elements' critical step (the SPH CFL is in its estimate)
  Real dt_max = 0;  ///< largest step, 0 = none

  Real capped(Real dt) const { return dt_max > 0.0 && dt > dt_max ? dt_max : dt; }

  /// The step of the next cycle from the mesh and particle limits: TSSF on the elements' raw
  /// critical step, dt_max on both, ties to the elements.
  StepLimit combine(const StepLimit& hex, const StepLimit& sph) const {
    StepLimit out;
    if (hex.kind != LimitKind::None) out = {capped(tssf * hex.dt), hex.kind, hex.index};
    if (sph.kind != LimitKind::None) {
      const Real dt_p = capped(sph.dt);
      if (dt_p < out.dt) out = {dt_p, sph.kind, sph.index};
    }
    return out;
  }
};

}  // namespace ejecta::driver
