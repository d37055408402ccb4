#pragma once
// The CPU backend's element and node passes on several elements (nodes) at once: computeElementForcesOf
// (ElementKernel.h), nodeAcceleration and dampedIncrement (StepKernels.h) instantiated with Highway
// vectors, one lane per element or node, compiled for AVX2 and AVX-512 and chosen at run time. The same
// IEEE operations in the same order as elementPass and nodePass, so the state is bitwise the scalar
// passes' (and the CUDA backend's).
#include <cstdint>
#include <string>

#include "hexflesh/solver/SolverArrays.h"

namespace hexflesh::solver {

/// The instruction sets the CPU backend's passes can run on.
enum class SimdPath { Scalar, Avx2, Avx512 };

/// "scalar", "avx2" or "avx512", as HEXFLESH_SIMD names them.
const char* simdPathName(SimdPath path);

/// Whether this build and this CPU can run `path` (Scalar always).
bool simdPathSupported(SimdPath path);

/// The widest path this CPU runs.
SimdPath widestSimdPath();

/// The path `setting` (HEXFLESH_SIMD's value; null or "auto" for widestSimdPath()) names: "avx512",
/// "avx2" or "scalar". Throws Error naming HEXFLESH_SIMD for another value, and for a path this CPU
/// cannot run.
SimdPath parseSimdPath(const char* setting);

/// parseSimdPath of the environment variable HEXFLESH_SIMD.
SimdPath simdPathFromEnvironment();

/// Elements or nodes per batch of `path`: 16 for AVX-512, 8 for AVX2, 1 for Scalar.
int simdLanes(SimdPath path);

/// elementPass (StepKernels.h) of the elements [first, first + batches · simdLanes(path)) on `path`, a
/// batch at a time. Diagnostic steps (loads.diagnostics) are left to elementPass: they need expm1f and
/// log1pf, which have no SIMD form that rounds as the scalar ones do.
void simdElementPass(SimdPath path, const SolverArrays& a, const StepLoads& loads, std::int32_t first,
                     std::int32_t batches);

/// nodePass (StepKernels.h) of the nodes [first, first + batches · simdLanes(path)) on `path`, a batch
/// at a time; the sliding nodes' projections onto their surfaces one node at a time. Diagnostic steps
/// are left to nodePass.
void simdNodePass(SimdPath path, const SolverArrays& a, const StepLoads& loads, std::int32_t first,
                  std::int32_t batches);

}  // namespace hexflesh::solver
