#include "hexflesh/fibres/ComputeFibres.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <optional>

#include "hexflesh/nurbs/NurbsFibreDirection.h"
#include "hexflesh/sampling/SampleLines.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/voxel/ElementLookup.h"

namespace hexflesh {
namespace {

/// One (element, muscle) pair being averaged.
struct ElementFibre {
  std::int32_t element;
  int muscle;
  UnitDirectionMean convergedMean, boundaryMean;
  std::int32_t samples = 0, converged = 0;
  bool started = false;
};

struct ColumnFibres {
  std::vector<ElementFibre> fibres;
  std::vector<FibreStatistics> stats;
};

}  // namespace

std::vector<MuscleFibres> computeMuscleFibres(const RayScene& scene, const LevelRules& rules,
                                              const VoxeliseSetup& setup, const VoxelModel& model,
                                              const std::vector<MuscleVolume>& muscles,
                                              const NurbsInverseOptions& options, std::vector<FibreStatistics>* stats) {
  const GridFrame& frame = setup.frame;
  const RayAxes axes = chooseRayAxes(frame);
  const ElementLookup lookup(model);
  VolumeMask muscleMask = 0;
  std::vector<int> muscleOfVolume(model.volumeCount(), -1);
  for (std::size_t m = 0; m < muscles.size(); ++m) {
    muscleMask |= VolumeMask{1} << muscles[m].volume;
    muscleOfVolume.at(static_cast<std::size_t>(muscles[m].volume)) = int(m);
  }

  const TileColumns tileColumns(setup, axes);
  std::vector<ColumnFibres> columns(tileColumns.size());
  // Only columns of tiles with some muscle in them have samples to invert.
  std::vector<std::uint8_t> hasMuscle(columns.size(), 0);
  const std::size_t volumes = model.volumeCount();
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row)
    for (const auto& muscle : muscles)
      if (model.voxels.volumeWeights[row * volumes + std::size_t(muscle.volume)] > 0) {
        hasMuscle[tileColumns.columnOf(model.voxels.index[row])] = 1;
      }
  Progress progress("fibres: inverting", columns.size());
  // Columns differ a lot in work (most have no muscle): hand them out one by one.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, columns.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t column = range.begin(); column != range.end(); ++column) {
          ColumnFibres& out = columns[column];
          out.stats.resize(muscles.size());
          if (!hasMuscle[column]) continue;
          // The (element, muscle) pairs of this column, found through the column's voxels; an element lies
          // in one column only.
          const std::int32_t tileB = tileColumns.tileB(column), tileC = tileColumns.tileC(column);
          const std::int32_t a0 = setup.box.firstVoxel(axes.a), lengthA = setup.box.endVoxel(axes.a, frame) - a0;
          std::vector<std::int32_t> slot(std::size_t(lengthA) * kTileSize * kTileSize * muscles.size(), -1);
          const auto slotOf = [&](std::int32_t ia, std::int32_t ib, std::int32_t ic, std::int32_t element,
                                  int muscle) -> ElementFibre& {
            const std::size_t cell = (std::size_t(ia - a0) * kTileSize + std::size_t(ib % kTileSize)) * kTileSize +
                                     std::size_t(ic % kTileSize);
            std::int32_t& index = slot[cell * muscles.size() + std::size_t(muscle)];
            if (index < 0) {
              index = std::int32_t(out.fibres.size());
              out.fibres.push_back(ElementFibre{element, muscle, {}, {}});
            }
            return out.fibres[std::size_t(index)];
          };
          // The previous inversion on the current line, per muscle, while it can warm-start the next sample.
          struct Previous {
            std::optional<NurbsInverse> inverse;
            std::int64_t sample = -2;  ///< index along the line
          };
          std::vector<Previous> previous(muscles.size());
          std::array<int, 4> line{-1, -1, -1, -1};
          const int n = frame.samplesPerAxis;
          walkSampleLines(scene, rules, setup, axes, tileB, tileC,
                          [&](std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
                            if (!(run.owners & muscleMask)) return;
                            if (line != std::array<int, 4>{ib, sb, ic, sc}) {
                              line = {ib, sb, ic, sc};
                              for (auto& p : previous) p = Previous{};
                            }
                            std::array<std::int32_t, 3> voxel;
                            voxel[axes.a] = run.voxel;
                            voxel[axes.b] = ib;
                            voxel[axes.c] = ic;
                            const std::int32_t element = lookup.element(voxel);
                            if (element < 0) return;
                            Eigen::Vector3d x;
                            x[axes.b] = frame.sampleCoordinate(axes.b, ib, sb);
                            x[axes.c] = frame.sampleCoordinate(axes.c, ic, sc);
                            for (VolumeMask rest = run.owners & muscleMask; rest; rest &= rest - 1) {
                              const int m = muscleOfVolume[std::size_t(__builtin_ctzll(rest))];
                              const MuscleVolume& muscle = muscles[std::size_t(m)];
                              ElementFibre& fibre = slotOf(run.voxel, ib, ic, element, m);
                              FibreStatistics& counters = out.stats[std::size_t(m)];
                              for (int s = run.first; s < run.first + run.count; ++s) {
                                x[axes.a] = frame.sampleCoordinate(axes.a, run.voxel, s);
                                const std::int64_t along = std::int64_t(run.voxel) * n + s;
                                Previous& before = previous[std::size_t(m)];
                                // Warm starts stay within a tile along the rays, so chunk edges change nothing.
                                const bool warm = before.inverse && before.sample + 1 == along &&
                                                  along % (std::int64_t(kTileSize) * n) != 0;
                                const NurbsInverse inverse =
                                    warm ? invertNurbsVolumeFrom(muscle.lattice, x, *before.inverse, options)
                                         : invertNurbsVolume(muscle.lattice, x, options);
                                counters.coldStarts += !warm;
                                ++counters.inversions;
                                counters.newtonIterations += inverse.iterations;
                                ++fibre.samples;
                                Eigen::Vector3d direction;
                                const bool hasDirection = nurbsFibreDirection(muscle.nurbs, inverse, direction);
                                if (hasDirection && !fibre.started) {
                                  fibre.convergedMean = UnitDirectionMean(direction);
                                  fibre.boundaryMean = UnitDirectionMean(direction);
                                  fibre.started = true;
                                }
                                if (inverse.converged()) {
                                  ++counters.converged;
                                  ++fibre.converged;
                                  if (hasDirection) fibre.convergedMean.add(direction);
                                } else if (inverse.status == NurbsInverseStatus::Outside) {
                                  ++counters.outside;
                                  if (hasDirection) fibre.boundaryMean.add(direction);
                                } else {
                                  ++counters.notConverged;
                                }
                                before.inverse = inverse;
                                before.sample = along;
                              }
                            }
                          });
          progress.advance();
        }
      },
      tbb::simple_partitioner());
  progress.finish();

  std::vector<MuscleFibres> result(muscles.size());
  std::vector<FibreStatistics> totals(muscles.size());
  std::vector<const ElementFibre*> all;
  for (const auto& column : columns) {
    for (const auto& fibre : column.fibres) all.push_back(&fibre);
    for (std::size_t m = 0; m < muscles.size(); ++m) {
      FibreStatistics& t = totals[m];
      const FibreStatistics& c = column.stats[m];
      t.inversions += c.inversions;
      t.converged += c.converged;
      t.outside += c.outside;
      t.notConverged += c.notConverged;
      t.newtonIterations += c.newtonIterations;
      t.coldStarts += c.coldStarts;
    }
  }
  std::sort(all.begin(), all.end(), [](const ElementFibre* a, const ElementFibre* b) {
    return a->element != b->element ? a->element < b->element : a->muscle < b->muscle;
  });
  for (const ElementFibre* fibre : all) {
    MuscleFibres& out = result[std::size_t(fibre->muscle)];
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    FibreSource source = FibreSource::None;
    if (fibre->convergedMean.mean(direction))
      source = FibreSource::Converged;
    else if (fibre->boundaryMean.mean(direction))
      source = FibreSource::Boundary;
    else
      direction.setZero();
    totals[std::size_t(fibre->muscle)].elementsFromBoundary += source == FibreSource::Boundary;
    totals[std::size_t(fibre->muscle)].elementsWithoutDirection += source == FibreSource::None;
    const std::size_t row = std::size_t(model.elements.voxel[std::size_t(fibre->element)]);
    out.element.push_back(fibre->element);
    out.weight.push_back(
        model.voxels.volumeWeights[row * volumes + std::size_t(muscles[std::size_t(fibre->muscle)].volume)]);
    out.direction.push_back(direction);
    out.source.push_back(source);
    out.samples.push_back(fibre->samples);
    out.converged.push_back(fibre->converged);
  }
  if (stats) *stats = totals;
  return result;
}

}  // namespace hexflesh
