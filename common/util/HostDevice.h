#pragma once
// One macro marks code that nvcc compiles for both the CPU and the GPU, so every kernel is written once
// (the pbrt-v4 way). Elsewhere it expands to nothing.
#if defined(__CUDACC__)
#define HEXFLESH_HOST_DEVICE __host__ __device__
#else
#define HEXFLESH_HOST_DEVICE
#endif

// Forces inlining into the caller. The SIMD element pass instantiates the kernels' templates with
// Highway vectors inside functions compiled for one instruction set each; an out-of-line copy would be
// compiled without that instruction set and pass the vectors by another calling convention (silently
// wrong values). Inlined, the templates take their caller's instruction set.
#if defined(__CUDACC__)
#define HEXFLESH_FORCE_INLINE __forceinline__
#elif defined(__GNUC__)
#define HEXFLESH_FORCE_INLINE inline __attribute__((always_inline))
#else
#define HEXFLESH_FORCE_INLINE inline
#endif
