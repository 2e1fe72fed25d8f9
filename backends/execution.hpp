/// \file
/// Execution spaces (Kokkos vocabulary): Serial and OpenMP now, Cuda/Kokkos later.
#pragma once

#include <string_view>

#include "backends/types.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace ejecta {

struct Serial {
  static constexpr std::string_view name = "serial";
  static int concurrency() { return 1; }
};

#if defined(EJECTA_HAVE_OPENMP)
struct OpenMP {
  static constexpr std::string_view name = "openmp";
  static int concurrency() { return omp_get_max_threads(); }
  /// Thread count used by every following OpenMP launch.
  static void setThreads(int n) { omp_set_num_threads(n); }
};
using DefaultExecutionSpace = OpenMP;
#else
using DefaultExecutionSpace = Serial;
#endif

/// Half-open index range [begin, end).
struct Range {
  Index begin = 0;
  Index end = 0;
  constexpr Index size() const { return end - begin; }
};

/// Launches are synchronous on host backends; fence() is where a device backend would wait.
template <class Exec = DefaultExecutionSpace>
inline void fence() {}

}  // namespace ejecta
