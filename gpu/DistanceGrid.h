#pragma once
// Signed-distance fields of sliding surfaces as dense sample grids, read by the node kernel on the CPU
// and the GPU. The solver links no OpenVDB: the assemble stage resamples each level set into a box of
// samples around the surface's sliding nodes (docs/solver.md, "slidingSurfaces").
#include <cstdint>

#include "hexflesh/solver/SmallMatrix.h"
#include "hexflesh/util/HostDevice.h"

namespace hexflesh::solver {

/// A dense grid of signed distances (mm, negative inside). Sample (i, j, k) sits at
/// origin + (i, j, k) ∘ spacing and is stored at values[(i · ny + j) · nz + k].
struct DistanceGridView {
  Vec3 origin;
  Vec3 spacing;
  std::int32_t counts[3] = {0, 0, 0};
  const float* values = nullptr;
};

/// Where a sliding node sits in its surface's grid: the sample cell of its reference position and the
/// offset from that cell's lowest sample (mm, within one spacing). Positions are taken relative to the
/// cell, not as absolute coordinates: at 60 mm from the origin a float resolves only 4e-6 mm, at a
/// fraction of a cell it resolves 1e-8 mm, and the projection must not add noise larger than that.
struct SlidingAnchor {
  std::int32_t cell[3] = {0, 0, 0};
  std::int32_t surface = 0;
};

/// Trilinear interpolation of the distance at anchor cell + `offset` (mm) and its exact gradient.
/// Outside the grid the border cell is extended linearly, so the value keeps growing away from the
/// surface and projection still points the right way.
HEXFLESH_HOST_DEVICE inline float sampleDistanceNear(const DistanceGridView& grid, const std::int32_t (&anchor)[3],
                                                     Vec3 offset, Vec3* gradient) {
  int cell[3];
  float t[3], complement[3];  // fractions from the cell's lower and upper samples, each from the offset
  HEXFLESH_UNROLL
  for (int axis = 0; axis < 3; ++axis) {
    // Clamped before the conversion, which a non-finite offset (a run blowing up, before its check
    // stops it) would make undefined; in range it changes nothing.
    const int shift = static_cast<int>(fminf(fmaxf(floorf(offset[axis] / grid.spacing[axis]), -1e9f), 1e9f));
    int index = anchor[axis] + shift;
    const int last = grid.counts[axis] - 2;
    index = index < 0 ? 0 : (index > last ? last : index);
    cell[axis] = index;
    const float lower = static_cast<float>(index - anchor[axis]) * grid.spacing[axis];
    t[axis] = (offset[axis] - lower) / grid.spacing[axis];
    complement[axis] = (lower + grid.spacing[axis] - offset[axis]) / grid.spacing[axis];
  }
  // a + t (b − a) from the nearer end: near the upper sample, b − (1 − t)(b − a) with 1 − t formed
  // from the offset, so a point just below a sample is not rounded to the float spacing of 1.
  auto lerp = [](float a, float b, float fraction, float rest) {
    return fraction <= 0.5f ? a + fraction * (b - a) : b - rest * (b - a);
  };
  const int ny = grid.counts[1], nz = grid.counts[2];
  const float* base = grid.values + (static_cast<std::int64_t>(cell[0]) * ny + cell[1]) * nz + cell[2];
  const std::int64_t strideX = static_cast<std::int64_t>(ny) * nz, strideY = nz;
  const float v000 = base[0], v001 = base[1], v010 = base[strideY], v011 = base[strideY + 1];
  const float v100 = base[strideX], v101 = base[strideX + 1], v110 = base[strideX + strideY],
              v111 = base[strideX + strideY + 1];
  // Interpolate along z, then y, then x, keeping the partial differences for the gradient.
  const float v00 = lerp(v000, v001, t[2], complement[2]), v01 = lerp(v010, v011, t[2], complement[2]);
  const float v10 = lerp(v100, v101, t[2], complement[2]), v11 = lerp(v110, v111, t[2], complement[2]);
  const float v0 = lerp(v00, v01, t[1], complement[1]), v1 = lerp(v10, v11, t[1], complement[1]);
  if (gradient) {
    const float dz00 = v001 - v000, dz01 = v011 - v010, dz10 = v101 - v100, dz11 = v111 - v110;
    const float dz0 = lerp(dz00, dz01, t[1], complement[1]), dz1 = lerp(dz10, dz11, t[1], complement[1]);
    (*gradient)[0] = (v1 - v0) / grid.spacing[0];
    (*gradient)[1] = lerp(v01 - v00, v11 - v10, t[0], complement[0]) / grid.spacing[1];
    (*gradient)[2] = lerp(dz0, dz1, t[0], complement[0]) / grid.spacing[2];
  }
  return lerp(v0, v1, t[0], complement[0]);
}

/// The distance at an absolute position `p` (mm), for tools and tests.
HEXFLESH_HOST_DEVICE inline float sampleDistance(const DistanceGridView& grid, Vec3 p, Vec3* gradient) {
  const std::int32_t origin[3] = {0, 0, 0};
  return sampleDistanceNear(grid, origin, p - grid.origin, gradient);
}

/// The correction δ that moves a sliding node with reference offset `offset` in its anchor cell and
/// displacement `u` onto the level set {distance = target}: Newton steps along the gradient. δ is
/// returned on its own, never as a position minus the reference position, so the tangential
/// displacement is not rounded. Newton stops once within `tolerance` (0: exactly on it) or after four
/// steps, enough for float precision on any smooth surface sampled finely enough.
HEXFLESH_HOST_DEVICE inline Vec3 slidingCorrection(const DistanceGridView& grid, const SlidingAnchor& anchor,
                                                   Vec3 offset, Vec3 u, float target, float tolerance) {
  Vec3 correction;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Vec3 gradient;
    const float residual = sampleDistanceNear(grid, anchor.cell, offset + (u + correction), &gradient) - target;
    if (fabsf(residual) <= tolerance) break;
    const float norm2 = dot(gradient, gradient);
    if (!(norm2 > 1e-12f)) break;  // flat field: nothing to project along
    correction = correction - (residual / norm2) * gradient;
  }
  return correction;
}

}  // namespace hexflesh::solver
