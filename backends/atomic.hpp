/// \file
/// atomic_add for the rare kernels that need scatter (the default FEM path does not).
#pragma once

#include "backends/macros.hpp"

namespace ejecta {

template <class T>
EJ_INLINE void atomic_add(T* dest, T value) {
#if EJ_DEVICE_COMPILE && defined(__CUDA_ARCH__)
  atomicAdd(dest, value);
#elif defined(_OPENMP)
#pragma omp atomic update
  *dest += value;
#else
  *dest += value;
#endif
}

/// *dest += value, returning the old value (a slot taken by a counting fill).
template <class T>
EJ_INLINE T atomic_fetch_add(T* dest, T value) {
#if EJ_DEVICE_COMPILE && defined(__CUDA_ARCH__)
  return atomicAdd(dest, value);
#elif defined(_OPENMP)
  T old;
#pragma omp atomic capture
  {
    old = *dest;
    *dest += value;
  }
  return old;
#else
  const T old = *dest;
  *dest += value;
  return old;
#endif
}

}  // namespace ejecta
