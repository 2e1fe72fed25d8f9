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

/// The one list of execution spaces this build has. Host code never tests the backend with
/// `#if`: it instantiates per space with EJECTA_FOR_EACH_EXECUTION_SPACE(MACRO) (MACRO(Space)
/// once per space) and selects at run time through ExecutionSpaces (see driver::makeSolver).
template <class... Spaces>
struct SpaceList {};
#if defined(EJECTA_HAVE_OPENMP)
using ExecutionSpaces = SpaceList<Serial, OpenMP>;
#define EJECTA_FOR_EACH_EXECUTION_SPACE(MACRO) MACRO(Serial) MACRO(OpenMP)
#else
using ExecutionSpaces = SpaceList<Serial>;
#define EJECTA_FOR_EACH_EXECUTION_SPACE(MACRO) MACRO(Serial)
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
