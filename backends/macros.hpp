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

/// A loop whose iterations are independent but for the listed sums, which the host compiler
/// may split into vector lanes (OpenMP SIMD reduction): the order of the additions is then
/// fixed by the build, the same for every thread count. Nothing on the device.
#define EJ_PRAGMA(x) _Pragma(#x)
#if !defined(__CUDACC__) && defined(_OPENMP)
#define EJ_SIMD_SUM(...) EJ_PRAGMA(omp simd reduction(+ : __VA_ARGS__))
#else
#define EJ_SIMD_SUM(...)
#endif

/// A loop over independent lanes (one element per iteration, no sums across them): vectorised on
/// the host even where the compiler would rather unroll it. Each lane's arithmetic keeps its
/// written order, so the result is that of one lane at a time. Nothing on the device.
#if !defined(__CUDACC__) && defined(_OPENMP)
#define EJ_SIMD EJ_PRAGMA(omp simd)
#else
#define EJ_SIMD
#endif
