#pragma once
// Signed-distance fields of sliding surfaces as sparse bricks of samples, read by the node kernel on
// the CPU and the GPU. The solver links no OpenVDB: model.h5 carries the occupied 8³ leaves of the
// boundary stage's narrow band (a NanoVDB leaf level), and a dense table of brick indices over their
// bounding box finds a sample's brick in one indirection (docs/solver.md, "slidingSurfaces").
#include <cstdint>

#include "hexflesh/solver/SmallMatrix.h"
#include "hexflesh/util/HostDevice.h"

namespace hexflesh::solver {

inline constexpr int kBrickEdge = 8;  ///< samples along a brick's edge (fieldSample's shifts assume 8)
inline constexpr int kBrickSamples = kBrickEdge * kBrickEdge * kBrickEdge;

/// A sparse grid of signed distances (mm, negative inside), in indices relative to the lowest sample
/// of its table's lowest brick: sample (i, j, k) lies in table brick (i, j, k) / 8, whose entry
/// brickTable[(x · counts[1] + y) · counts[2] + z] is −1 (no brick: the sample reads `background`)
/// or b, the sample being values[b · 512 + ((i mod 8) · 8 + j mod 8) · 8 + k mod 8].
struct DistanceFieldView {
  Vec3 spacing;                             ///< mm between samples
  std::int32_t brickCounts[3] = {0, 0, 0};  ///< table bricks per axis
  const std::int32_t* brickTable = nullptr;
  const float* values = nullptr;
  float background = 0;  ///< mm, the value of every sample outside the stored bricks
};

/// Where a sliding node sits in its surface's field: the sample cell of its reference position and the
/// offset from that cell's lowest sample (mm, within one spacing). Positions are taken relative to the
/// cell, not as absolute coordinates: at 60 mm from the origin a float resolves only 4e-6 mm, at a
/// fraction of a cell it resolves 1e-8 mm, and the projection must not add noise larger than that.
struct SlidingAnchor {
  std::int32_t cell[3] = {0, 0, 0};
  std::int32_t surface = 0;
};

/// The table entry of the brick holding relative sample (x, y, z): a brick index, or −1 for none.
HEXFLESH_HOST_DEVICE inline std::int32_t brickAt(const DistanceFieldView& field, unsigned x, unsigned y, unsigned z) {
  return field.brickTable[(static_cast<std::int64_t>(x >> 3) * field.brickCounts[1] + (y >> 3)) * field.brickCounts[2] +
                          (z >> 3)];
}

/// Where relative sample (x, y, z) sits in its brick's 512 values.
HEXFLESH_HOST_DEVICE inline unsigned offsetInBrick(unsigned x, unsigned y, unsigned z) {
  return ((x & 7u) << 6) | ((y & 7u) << 3) | (z & 7u);
}

/// The sample at relative index (i, j, k), each within the table's samples (so not negative).
HEXFLESH_HOST_DEVICE inline float fieldSample(const DistanceFieldView& field, int i, int j, int k) {
  const unsigned x = static_cast<unsigned>(i), y = static_cast<unsigned>(j), z = static_cast<unsigned>(k);
  const std::int32_t brick = brickAt(field, x, y, z);
  if (brick < 0) return field.background;
  return field.values[static_cast<std::int64_t>(brick) * kBrickSamples + offsetInBrick(x, y, z)];
}

/// Trilinear interpolation of the distance at anchor cell + `offset` (mm) and its exact gradient.
/// Outside the table's samples the border cell is extended linearly, so the value keeps growing away
/// from the surface and projection still points the right way.
HEXFLESH_HOST_DEVICE inline float sampleDistanceNear(const DistanceFieldView& field, const std::int32_t (&anchor)[3],
                                                     Vec3 offset, Vec3* gradient) {
  int cell[3];
  float t[3], complement[3];  // fractions from the cell's lower and upper samples, each from the offset
  HEXFLESH_UNROLL
  for (int axis = 0; axis < 3; ++axis) {
    // Clamped before the conversion, which a non-finite offset (a run blowing up, before its check
    // stops it) would make undefined; in range it changes nothing.
    const int shift = static_cast<int>(fminf(fmaxf(floorf(offset[axis] / field.spacing[axis]), -1e9f), 1e9f));
    int index = anchor[axis] + shift;
    const int last = field.brickCounts[axis] * kBrickEdge - 2;
    index = index < 0 ? 0 : (index > last ? last : index);
    cell[axis] = index;
    const float lower = static_cast<float>(index - anchor[axis]) * field.spacing[axis];
    t[axis] = (offset[axis] - lower) / field.spacing[axis];
    complement[axis] = (lower + field.spacing[axis] - offset[axis]) / field.spacing[axis];
  }
  // a + t (b − a) from the nearer end: near the upper sample, b − (1 − t)(b − a) with 1 − t formed
  // from the offset, so a point just below a sample is not rounded to the float spacing of 1.
  auto lerp = [](float a, float b, float fraction, float rest) {
    return fraction <= 0.5f ? a + fraction * (b - a) : b - rest * (b - a);
  };
  const int i = cell[0], j = cell[1], k = cell[2];
  float v000, v001, v010, v011, v100, v101, v110, v111;
  if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
    // The cell's eight samples lie in one brick (most cells): one lookup in the table, not eight.
    const unsigned x = static_cast<unsigned>(i), y = static_cast<unsigned>(j), z = static_cast<unsigned>(k);
    const std::int32_t brick = brickAt(field, x, y, z);
    if (brick < 0) {
      v000 = v001 = v010 = v011 = v100 = v101 = v110 = v111 = field.background;
    } else {
      const float* base = field.values + static_cast<std::int64_t>(brick) * kBrickSamples + offsetInBrick(x, y, z);
      v000 = base[0], v001 = base[1], v010 = base[8], v011 = base[9];
      v100 = base[64], v101 = base[65], v110 = base[72], v111 = base[73];
    }
  } else {
    v000 = fieldSample(field, i, j, k), v001 = fieldSample(field, i, j, k + 1);
    v010 = fieldSample(field, i, j + 1, k), v011 = fieldSample(field, i, j + 1, k + 1);
    v100 = fieldSample(field, i + 1, j, k), v101 = fieldSample(field, i + 1, j, k + 1);
    v110 = fieldSample(field, i + 1, j + 1, k), v111 = fieldSample(field, i + 1, j + 1, k + 1);
  }
  // Interpolate along z, then y, then x, keeping the partial differences for the gradient.
  const float v00 = lerp(v000, v001, t[2], complement[2]), v01 = lerp(v010, v011, t[2], complement[2]);
  const float v10 = lerp(v100, v101, t[2], complement[2]), v11 = lerp(v110, v111, t[2], complement[2]);
  const float v0 = lerp(v00, v01, t[1], complement[1]), v1 = lerp(v10, v11, t[1], complement[1]);
  if (gradient) {
    const float dz00 = v001 - v000, dz01 = v011 - v010, dz10 = v101 - v100, dz11 = v111 - v110;
    const float dz0 = lerp(dz00, dz01, t[1], complement[1]), dz1 = lerp(dz10, dz11, t[1], complement[1]);
    (*gradient)[0] = (v1 - v0) / field.spacing[0];
    (*gradient)[1] = lerp(v01 - v00, v11 - v10, t[0], complement[0]) / field.spacing[1];
    (*gradient)[2] = lerp(dz0, dz1, t[0], complement[0]) / field.spacing[2];
  }
  return lerp(v0, v1, t[0], complement[0]);
}

/// The correction δ that moves a sliding node with reference offset `offset` in its anchor cell and
/// displacement `u` onto the level set {distance = target}: Newton steps along the gradient. δ is
/// returned on its own, never as a position minus the reference position, so the tangential
/// displacement is not rounded. Newton stops once within `tolerance` (0: exactly on it) or after four
/// steps, enough for float precision on any smooth surface sampled finely enough.
HEXFLESH_HOST_DEVICE inline Vec3 slidingCorrection(const DistanceFieldView& field, const SlidingAnchor& anchor,
                                                   Vec3 offset, Vec3 u, float target, float tolerance) {
  Vec3 correction;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Vec3 gradient;
    const float residual = sampleDistanceNear(field, anchor.cell, offset + (u + correction), &gradient) - target;
    if (fabsf(residual) <= tolerance) break;
    const float norm2 = dot(gradient, gradient);
    if (!(norm2 > 1e-12f)) break;  // flat field (beyond the stored bricks): nothing to project along
    correction = correction - (residual / norm2) * gradient;
  }
  return correction;
}

}  // namespace hexflesh::solver
