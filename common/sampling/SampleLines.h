#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hexflesh/sampling/VoxeliseVolumes.h"
#include "hexflesh/sampling/WindingSamples.h"
#include "hexflesh/scene/RayScene.h"
#include "hexflesh/voxel/LevelRules.h"

namespace hexflesh {

/// The three grid axes seen from the rays: a along the rays, b and c across (b < c).
struct RayAxes {
  int a, b, c;
};

/// Rays run along the axis with the most voxels (the fewest rays); ties go to the lower axis.
inline RayAxes chooseRayAxes(const GridFrame& frame) {
  int a = 0;
  for (int axis = 1; axis < 3; ++axis)
    if (frame.voxels[axis] > frame.voxels[a]) a = axis;
  const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
  return {a, b, c};
}

/// The columns of tiles along the ray axis that the sample-line walks split their work into: one per
/// tile (tileB, tileC) of setup.box across the rays, numbered with tileC fastest. Each is a task of its
/// own, and what it finds is gathered in column order, so that no result depends on the threads.
struct TileColumns {
  TileColumns(const VoxeliseSetup& setup, const RayAxes& axes)
      : axes(axes),
        firstA(setup.box.firstVoxel(axes.a)),
        lengthA(setup.box.endVoxel(axes.a, setup.frame) - firstA),
        firstB(setup.box.lo[axes.b]),
        firstC(setup.box.lo[axes.c]),
        countB(setup.box.hi[axes.b] - firstB),
        countC(setup.box.hi[axes.c] - firstC) {}
  std::size_t size() const { return std::size_t(countB) * std::size_t(countC); }
  std::int32_t tileB(std::size_t column) const { return firstB + std::int32_t(column / std::size_t(countC)); }
  std::int32_t tileC(std::size_t column) const { return firstC + std::int32_t(column % std::size_t(countC)); }
  /// The column that holds voxel `v` (which must lie in the box).
  std::size_t columnOf(const std::array<std::int32_t, 3>& v) const {
    return std::size_t(v[axes.b] / kTileSize - firstB) * std::size_t(countC) +
           std::size_t(v[axes.c] / kTileSize - firstC);
  }

  /// The cells of one column, its voxels in the box: lengthA along the rays, one tile across.
  std::size_t cellsPerColumn() const { return std::size_t(lengthA) * kTileSize * kTileSize; }
  /// The cell of voxel (ia, ib, ic) within its column (ia along the rays, ib and ic across).
  std::size_t cellOf(std::int32_t ia, std::int32_t ib, std::int32_t ic) const {
    return (std::size_t(ia - firstA) * kTileSize + std::size_t(ib % kTileSize)) * kTileSize +
           std::size_t(ic % kTileSize);
  }

  RayAxes axes;
  std::int32_t firstA, lengthA;  ///< the box's voxels along the rays
  std::int32_t firstB, firstC, countB, countC;
};

/// Consecutive samples of one voxel on one sample line that have the same owners (Figure 5: between
/// two crossings, every sample is inside the same volumes).
struct SampleRun {
  std::int32_t voxel;  ///< voxel index along the ray axis
  int first, count;    ///< samples first … first + count − 1 of the voxel along the ray axis
  VolumeMask owners;   ///< never 0: runs outside the model are not reported
};

/// Walks the sample lines of one column of tiles across the rays (tiles tileB, tileC), over the
/// voxels of setup.box along the ray axis, and calls visit(ib, sb, ic, sc, run) for each run of
/// samples inside the model: ib, ic are the line's voxel indices across the rays, sb, sc its sample
/// indices within them. Lines come in a fixed order (ib, sb, ic, sc), runs in ray order, so whatever
/// a visitor sums is the same for any thread count; and a line's runs depend only on its crossings,
/// which do not depend on the chunk. Returns the number of crossings found.
template <typename Visit>
std::int64_t walkSampleLines(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                             const RayAxes& axes, std::int32_t tileB, std::int32_t tileC, Visit&& visit) {
  const GridFrame& frame = setup.frame;
  const int n = frame.samplesPerAxis;
  const std::int32_t a0 = setup.box.firstVoxel(axes.a), a1 = setup.box.endVoxel(axes.a, frame);
  const std::int32_t b0 = tileB * kTileSize, b1 = std::min(b0 + kTileSize, frame.voxels[axes.b]);
  const std::int32_t c0 = tileC * kTileSize, c1 = std::min(c0 + kTileSize, frame.voxels[axes.c]);
  const double rayStart = setup.rayStart[axes.a];
  const SurfaceWindings* windings = setup.windings && setup.windings->any() ? setup.windings : nullptr;
  const std::int64_t kFirst = std::int64_t(a0) * n, kEnd = std::int64_t(a1) * n;
  thread_local std::vector<Crossing> crossings;
  // Per sample of the line within the box: the volumes of the winding surfaces that enclose it, and
  // where that changes (so that the walk can still jump over what lies outside the model).
  thread_local std::vector<VolumeMask> windingMask;
  thread_local std::vector<std::uint8_t> insideSurface;
  thread_local std::vector<std::int64_t> windingChanges;
  std::int64_t crossingCount = 0;
  for (std::int32_t ib = b0; ib < b1; ++ib)
    for (int sb = 0; sb < n; ++sb)
      for (std::int32_t ic = c0; ic < c1; ++ic)
        for (int sc = 0; sc < n; ++sc) {
          std::array<double, 3> origin;
          origin[axes.a] = rayStart;
          origin[axes.b] = frame.sampleCoordinate(axes.b, ib, sb);
          origin[axes.c] = frame.sampleCoordinate(axes.c, ic, sc);
          scene.crossings(origin, axes.a, crossings);
          crossingCount += static_cast<std::int64_t>(crossings.size());
          if (windings) {
            windingMask.assign(std::size_t(kEnd - kFirst), 0);
            for (std::size_t s = 0; s < windings->size(); ++s) {
              if (!windings->decides(s)) continue;
              insideSurface.assign(std::size_t(kEnd - kFirst), 0);
              const WindingLine line{frame, axes.a, origin, rayStart, crossings, std::int32_t(s)};
              windingInsideAlongLine(line, windings->tree(s), windings->rim(s), kFirst, kEnd, insideSurface.data());
              for (std::size_t k = 0; k < insideSurface.size(); ++k)
                if (insideSurface[k]) windingMask[k] ^= setup.surfaceVolumes[s];
            }
            windingChanges.clear();
            for (std::size_t k = 0; k < windingMask.size(); ++k)
              if (windingMask[k] != (k ? windingMask[k - 1] : VolumeMask{0})) windingChanges.push_back(kFirst + k);
          }

          VolumeMask enclosing = 0, fromWinding = 0, owners = 0;
          std::size_t next = 0, nextChange = 0;
          for (std::int32_t ia = a0; ia < a1; ++ia) {
            if (!owners) {
              // Outside the model: nothing to report until the next crossing or winding change. Jump
              // to the voxel before the one it lies in (so a rounding of the division cannot skip a
              // sample).
              const bool changeAhead = windings && nextChange < windingChanges.size();
              if (next == crossings.size() && !changeAhead) break;
              std::int32_t target = a1;
              if (next < crossings.size()) {
                const double voxels = (crossings[next].t + rayStart - frame.origin[axes.a]) / frame.voxelSize[axes.a];
                target = std::int32_t(std::min<double>(std::floor(voxels) - 1, a1));
              }
              if (changeAhead) target = std::min(target, std::int32_t(windingChanges[nextChange] / n));
              ia = std::max(ia, target);
              if (ia >= a1) break;
            }
            SampleRun run{ia, 0, 0, owners};
            for (int sa = 0; sa < n; ++sa) {
              const double t = frame.sampleCoordinate(axes.a, ia, sa) - rayStart;
              bool changed = false;
              if (next < crossings.size() && crossings[next].t < t) {
                while (next < crossings.size() && crossings[next].t < t) {
                  if (!windings || !windings->decides(std::size_t(crossings[next].surface)))
                    enclosing ^= setup.surfaceVolumes[crossings[next].surface];
                  ++next;
                }
                changed = true;
              }
              if (windings) {
                const std::int64_t k = std::int64_t(ia) * n + sa;
                while (nextChange < windingChanges.size() && windingChanges[nextChange] <= k) ++nextChange;
                const VolumeMask mask = windingMask[std::size_t(k - kFirst)];
                if (mask != fromWinding) fromWinding = mask, changed = true;
              }
              if (changed) owners = rules.owners(enclosing ^ fromWinding);
              if (owners != run.owners) {
                if (run.count) visit(ib, sb, ic, sc, run);
                run = {ia, sa, 0, owners};
              }
              if (owners) ++run.count;
            }
            if (run.count) visit(ib, sb, ic, sc, run);
          }
        }
  return crossingCount;
}

}  // namespace hexflesh
