#pragma once
// One macro marks code that nvcc compiles for both the CPU and the GPU, so every kernel is written once
// (the pbrt-v4 way). Elsewhere it expands to nothing.
#if defined(__CUDACC__)
#define HEXFLESH_HOST_DEVICE __host__ __device__
#else
#define HEXFLESH_HOST_DEVICE
#endif
