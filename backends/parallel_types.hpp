/// \file
/// Reduction value types usable inside kernels (device-safe, no host headers).
#pragma once

#include "backends/types.hpp"

namespace ejecta {

/// Value with the index where it occurs (MinLoc reductions).
template <class T>
struct ValLoc {
  T val;
  Index loc;
};

}  // namespace ejecta
