/// \file
/// Execution spaces (Kokkos vocabulary): Serial and OpenMP now, Cuda/Kokkos later.
#pragma once

#include <stdexcept>
#include <string>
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

namespace detail {
template <class F, class Space, class... Rest>
auto withSpace(SpaceList<Space, Rest...>, std::string_view name, int threads, F& f)
    -> decltype(f(Space{})) {
  if (Space::name == name) {
    if constexpr (requires { Space::setThreads(threads); })
      if (threads > 0) Space::setThreads(threads);
    return f(Space{});
  }
  if constexpr (sizeof...(Rest) > 0)
    return withSpace(SpaceList<Rest...>{}, name, threads, f);
  else
    throw std::runtime_error("this build has no '" + std::string(name) + "' backend");
}
}  // namespace detail

/// The runtime -> template switch: calls f(Space{}) for the space of ExecutionSpaces called
/// `name` ("serial", "openmp"), after setting its thread count (threads > 0, where it has one);
/// throws std::runtime_error when the build has no such space.
template <class F>
auto withSpace(std::string_view name, int threads, F&& f) {
  return detail::withSpace(ExecutionSpaces{}, name, threads, f);
}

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
