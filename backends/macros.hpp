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

#define EJ_PRAGMA(x) _Pragma(#x)

/// A loop over independent lanes (one element per iteration, no sums across them): vectorised on
/// the host even where the compiler would rather unroll it. Each lane's arithmetic keeps its
/// written order, so the result is that of one lane at a time. Nothing on the device.
#if !defined(__CUDACC__) && defined(_OPENMP)
#define EJ_SIMD EJ_PRAGMA(omp simd)
#else
#define EJ_SIMD
#endif

/// A host function compiled once per instruction set and chosen when the program loads (GCC's
/// target_clones: AVX-512, AVX2, and the build's baseline), for the portable build's hot
/// element pass (D-83). The build then turns off the contraction of a * b + c into one fused
/// multiply-add (-ffp-contract=off; the baseline has no such instruction), so that every copy
/// rounds as the baseline does: same bits on every machine. Only for code whose sums are split in
/// a fixed order (no OpenMP SIMD reduction: its split follows the vector width). Nothing on the
/// device, under Clang, or in a -march=native build.
#if defined(EJECTA_ISA_CLONES) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__CUDACC__) && defined(__x86_64__)
#define EJ_ISA_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
/// The SPH pair loops' copies: the x86-64-v4 level (AVX-512 with its VL, DQ and BW parts, which
/// GCC 12 needs to vectorise them; AVX2 alone cannot: no scatter for the loop's per-lane
/// temporaries) and the baseline. Their sums have a fixed lane split (kPairLanes, D-84).
#define EJ_ISA_CLONES_V4 __attribute__((target_clones("arch=x86-64-v4", "default")))
#else
#define EJ_ISA_CLONES
#define EJ_ISA_CLONES_V4
#endif
