#include "hexflesh/sampling/VoxeliseVolumes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/core.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "hexflesh/sampling/PlaceGrid.h"
#include "hexflesh/sampling/SampleLines.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {
namespace {

/// Occupied voxels of one column of tiles, in the column's own (a, b, c) order.
struct ColumnResult {
  OccupiedVoxels voxels;
  std::int64_t crossings = 0, insideSamplesTotal = 0;
};

/// Walks every sample line of one column of tiles and sums samples and weights per voxel.
ColumnResult traceColumn(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                         const RayAxes& axes, std::int32_t tileB, std::int32_t tileC) {
  const GridFrame& frame = setup.frame;
  const std::size_t volumes = setup.volumeNames.size();
  const std::int32_t a0 = setup.box.firstVoxel(axes.a), a1 = setup.box.endVoxel(axes.a, frame);
  const std::int32_t b0 = tileB * kTileSize, b1 = std::min(b0 + kTileSize, frame.voxels[axes.b]);
  const std::int32_t c0 = tileC * kTileSize, c1 = std::min(c0 + kTileSize, frame.voxels[axes.c]);
  const std::int32_t lengthA = a1 - a0, widthB = b1 - b0, widthC = c1 - c0;
  const std::size_t cells = std::size_t(lengthA) * widthB * widthC;
  // Reused per thread and kept zero between columns (the emission below clears what it reads): fresh
  // allocations, or clearing them whole, would cost more than the tracing.
  thread_local std::vector<std::uint32_t> count;
  thread_local std::vector<double> weight;
  if (count.size() < cells) count.resize(cells, 0);
  if (weight.size() < cells * volumes) weight.resize(cells * volumes, 0.0);
  const auto cell = [&](std::int32_t ia, std::int32_t ib, std::int32_t ic) {
    return (std::size_t(ia - a0) * widthB + (ib - b0)) * widthC + (ic - c0);
  };

  ColumnResult result;
  result.crossings = walkSampleLines(scene, rules, setup, axes, tileB, tileC,
                                     [&](std::int32_t ib, int, std::int32_t ic, int, const SampleRun& run) {
                                       const std::size_t at = cell(run.voxel, ib, ic);
                                       count[at] += run.count;
                                       // Equation 1: each owner gets 1/n(s) of each sample.
                                       const double share = double(run.count) / __builtin_popcountll(run.owners);
                                       for (VolumeMask rest = run.owners; rest; rest &= rest - 1)
                                         weight[at * volumes + __builtin_ctzll(rest)] += share;
                                     });

  for (std::int32_t ia = a0; ia < a1; ++ia)
    for (std::int32_t ib = b0; ib < b1; ++ib)
      for (std::int32_t ic = c0; ic < c1; ++ic) {
        const std::size_t at = cell(ia, ib, ic);
        if (!count[at]) continue;
        std::array<std::int32_t, 3> index;
        index[axes.a] = ia;
        index[axes.b] = ib;
        index[axes.c] = ic;
        result.voxels.index.push_back(index);
        result.voxels.insideSamples.push_back(count[at]);
        result.insideSamplesTotal += count[at];
        // Equation 2: w(e, v) = (1 / n(e)) Σ_s w(s, v).
        for (std::size_t v = 0; v < volumes; ++v) {
          result.voxels.volumeWeights.push_back(weight[at * volumes + v] / count[at]);
          weight[at * volumes + v] = 0.0;
        }
        count[at] = 0;
      }
  return result;
}

/// Rays start below the whole scene and measure their hits in float: a mesh of any level that reaches
/// so far from the grid that a float distance over the scene's extent is coarser than a sixteenth of a
/// sample's spacing (2^20 spacings; a stray vertex at 1e30) would classify samples by rounding, or
/// make Embree refuse the ray. Refused, naming the mesh that reaches farthest.
void requireResolvableScene(const std::vector<const SurfaceMesh*>& meshes, const Eigen::Vector3d& sceneLow,
                            const Eigen::Vector3d& sceneHigh, const GridFrame& frame) {
  constexpr double kMostSampleSpacings = double(1 << 20);
  for (int a = 0; a < 3; ++a) {
    const double spacing = frame.voxelSize[a] / frame.samplesPerAxis;
    if ((sceneHigh[a] - sceneLow[a]) / spacing <= kMostSampleSpacings) continue;
    const double gridLow = frame.origin[a], gridHigh = frame.planeCoordinate(a, frame.voxels[a]);
    const SurfaceMesh* farthest = nullptr;
    double reach = -1;
    for (const SurfaceMesh* mesh : meshes)
      for (const auto& p : mesh->vertices) {
        const double beyond = std::max(gridLow - p[a], p[a] - gridHigh);
        if (beyond > reach) reach = beyond, farthest = mesh;
      }
    throw Error(fmt::format(
        "{} ('{}'): reaches {:.6g} mm beyond the grid along axis {}; the meshes then span {:.6g} mm, more than "
        "2^20 sample spacings of {:.6g} mm, which the rays cannot resolve: a vertex far off (check the mesh's "
        "units and stray vertices), or use larger voxels",
        farthest->file.string(), farthest->name, reach, a, sceneHigh[a] - sceneLow[a], spacing));
  }
}

}  // namespace

VoxeliseSetup planVoxelise(const std::vector<const SurfaceMesh*>& meshes, const std::vector<VolumeBounds>& volumes,
                           const GridSpec& grid, const ChunkSpec& chunk, const RunLimits& limits) {
  if (volumes.size() > 64) throw Error(fmt::format("{} volumes given; at most 64 are supported", volumes.size()));
  VoxeliseSetup setup;
  setup.minInsideFraction = grid.minInsideFraction;
  setup.surfaceVolumes.assign(meshes.size(), 0);
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), high = -low;
  Eigen::Vector3d sceneLow = low, sceneHigh = high;
  for (const SurfaceMesh* mesh : meshes)
    for (const auto& p : mesh->vertices) {
      sceneLow = sceneLow.cwiseMin(p);
      sceneHigh = sceneHigh.cwiseMax(p);
    }
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    setup.volumeNames.push_back(volumes[v].name);
    for (int s : volumes[v].surfaces) {
      setup.surfaceVolumes.at(static_cast<std::size_t>(s)) |= VolumeMask{1} << v;
      if (volumes[v].level != 0) continue;
      for (const auto& p : meshes[s]->vertices) {
        low = low.cwiseMin(p);
        high = high.cwiseMax(p);
      }
    }
  }
  if (!(low.array() <= high.array()).all()) throw Error("no level-0 volume to voxelise");
  setup.frame = placeGrid(low, high, grid);
  requireResolvableScene(meshes, sceneLow, sceneHigh, setup.frame);
  // Float-representable, so the distance of a sample from the start means the same in double as in
  // Embree's float rays.
  const double margin = 1.0 + 0.01 * (sceneHigh - sceneLow).maxCoeff();
  for (int a = 0; a < 3; ++a) setup.rayStart[a] = double(float(std::min(sceneLow[a], setup.frame.origin[a]) - margin));
  const std::vector<TileBox> chunks = splitIntoChunks(setup.frame, chunk.count);
  setup.owned = chunks[static_cast<std::size_t>(chunk.index)];
  setup.box = chunk.whole() ? setup.owned : setup.owned.grown(kChunkHaloTiles, setup.frame);
  requireWithinLimits(setup.frame, setup.box, limits);
  return setup;
}

VoxelModel voxeliseVolumes(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                           VoxeliseStatistics* stats) {
  const GridFrame& frame = setup.frame;
  const RayAxes axes = chooseRayAxes(frame);
  const int n = frame.samplesPerAxis;

  // 1. Trace: one task per column of tiles along the ray axis.
  Stopwatch traceClock;
  const TileColumns tileColumns(setup, axes);
  std::vector<ColumnResult> columns(tileColumns.size());
  Progress progress("voxelise: tracing", columns.size());
  tbb::parallel_for(std::size_t{0}, columns.size(), [&](std::size_t column) {
    columns[column] = traceColumn(scene, rules, setup, axes, tileColumns.tileB(column), tileColumns.tileC(column));
    progress.advance();
  });
  progress.finish();
  const double traceSeconds = traceClock.seconds();

  // 2. Number occupied voxels, elements and nodes in tile order.
  Stopwatch numberClock;
  std::vector<OccupiedVoxels> parts(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) parts[c] = std::move(columns[c].voxels);
  VoxelModel model =
      assembleVoxelModel(frame, setup.minInsideFraction, setup.volumeNames, setup.box, setup.owned, std::move(parts));
  model.volumeByWinding.assign(setup.volumeNames.size(), 0);
  for (std::size_t s = 0; s < setup.surfaceVolumes.size(); ++s)
    if (setup.windings && setup.windings->decides(s))
      for (VolumeMask rest = setup.surfaceVolumes[s]; rest; rest &= rest - 1)
        model.volumeByWinding[std::size_t(__builtin_ctzll(rest))] = 1;

  if (stats) {
    stats->rayAxis = axes.a;
    std::array<std::int64_t, 3> extent;
    for (int a = 0; a < 3; ++a) extent[a] = setup.box.endVoxel(a, frame) - setup.box.firstVoxel(a);
    stats->rays = extent[axes.b] * extent[axes.c] * n * n;
    stats->samples = extent[0] * extent[1] * extent[2] * n * n * n;
    stats->crossings = stats->insideSamples = 0;
    for (const auto& c : columns) {
      stats->crossings += c.crossings;
      stats->insideSamples += c.insideSamplesTotal;
    }
    stats->traceSeconds = traceSeconds;
    stats->numberSeconds = numberClock.seconds();
  }
  return model;
}

}  // namespace hexflesh
