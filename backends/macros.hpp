/// \file
/// Portability macros: EJ_HD marks functions callable on host and device.
#pragma once

#if defined(__CUDACC__)
#define EJ_HD __host__ __device__
#define EJ_DEVICE_COMPILE 1
#else
#define EJ_HD
#define EJ_DEVICE_COMPILE 0
#endif

/// Inline host+device function.
#define EJ_INLINE EJ_HD inline

/// Inline host+device function that must be inlined: small geometric helpers whose arguments
/// are compile-time node indices, which only become constants after inlining.
#if defined(__CUDACC__)
#define EJ_FORCEINLINE __host__ __device__ __forceinline__
#elif defined(__GNUC__)
#define EJ_FORCEINLINE inline __attribute__((always_inline))
#else
#define EJ_FORCEINLINE inline
#endif
