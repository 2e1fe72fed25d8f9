/// \file
/// Memory spaces (Kokkos vocabulary): where an Array's storage lives and whether host code may
/// touch its elements. Host code reads and writes device arrays only through a HostMirror
/// (backends/array.hpp), so a device backend changes the spaces here and nothing in core/.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string_view>

namespace ejecta {

/// Ordinary host memory: what the Serial and OpenMP execution spaces run on.
struct HostSpace {
  static constexpr std::string_view name = "host";
  static constexpr bool host_accessible = true;
  static void* allocate(std::size_t bytes) { return std::aligned_alloc(64, bytes); }
  static void release(void* p) { std::free(p); }
};

/// The discipline check (CMake EJECTA_CHECK_MEMORY_SPACES): host memory that host code may not
/// index, so the build fails wherever core/ reads device state without a mirror, and mirrors
/// are true copies, so a run whose host edits are never copied back fails its tests. It stands
/// in for a GPU's memory on machines without one.
struct CheckedDeviceSpace {
  static constexpr std::string_view name = "checked-device";
  static constexpr bool host_accessible = false;
  static void* allocate(std::size_t bytes) { return std::aligned_alloc(64, bytes); }
  static void release(void* p) { std::free(p); }
};

/// The space of the state and of every array a kernel reads: the default execution space's.
#if defined(EJECTA_CHECK_MEMORY_SPACES)
using DeviceSpace = CheckedDeviceSpace;
#else
using DeviceSpace = HostSpace;
#endif

template <class Space>
concept HostAccessible = Space::host_accessible;

/// Bytes between two spaces (both host-addressable today; a device space adds its copy here).
template <class Dst, class Src>
inline void copyBytes(void* dst, const void* src, std::size_t bytes) {
  if (bytes > 0) std::memcpy(dst, src, bytes);
}

}  // namespace ejecta
