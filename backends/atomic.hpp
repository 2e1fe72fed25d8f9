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

}  // namespace ejecta
