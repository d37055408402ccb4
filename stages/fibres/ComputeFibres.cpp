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

/// What every column's inversions share.
struct FibreSampling {
  const VoxeliseSetup& setup;
  const RayAxes axes;
  const std::vector<MuscleVolume>& muscles;
  const NurbsInverseOptions& options;
  const ElementLookup& lookup;
  const TileColumns& columns;
  VolumeMask muscleMask = 0;        ///< the muscles' volumes
  std::vector<int> muscleOfVolume;  ///< #volumes, index into muscles or −1
};

/// The (element, muscle) pairs of one column of tiles, found through the column's voxels (an element
/// lies in one column only), with the fibre directions at their samples: each sample inside a muscle
/// is inverted in the muscle's NURBS volume, warm-started from the previous sample of its line.
class ColumnFibreSums {
 public:
  ColumnFibreSums(const FibreSampling& sampling, ColumnFibres& out)
      : s_(sampling),
        frame_(sampling.setup.frame),
        slot_(sampling.columns.cellsPerColumn() * sampling.muscles.size(), -1),
        previous_(sampling.muscles.size()),
        out_(out) {}

  /// One run of samples of the walk (walkSampleLines' visitor).
  void visit(std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
    const RayAxes& axes = s_.axes;
    if (!(run.owners & s_.muscleMask)) return;
    if (line_ != std::array<int, 4>{ib, sb, ic, sc}) {
      line_ = {ib, sb, ic, sc};
      for (auto& p : previous_) p = Previous{};
    }
    std::array<std::int32_t, 3> voxel;
    voxel[axes.a] = run.voxel;
    voxel[axes.b] = ib;
    voxel[axes.c] = ic;
    const std::int32_t element = s_.lookup.element(voxel);
    if (element < 0) return;
    Eigen::Vector3d x;
    x[axes.b] = frame_.sampleCoordinate(axes.b, ib, sb);
    x[axes.c] = frame_.sampleCoordinate(axes.c, ic, sc);
    for (VolumeMask rest = run.owners & s_.muscleMask; rest; rest &= rest - 1) {
      const int m = s_.muscleOfVolume[std::size_t(__builtin_ctzll(rest))];
      invertRun(run, x, slotOf(run.voxel, ib, ic, element, m), m);
    }
  }

 private:
  /// The previous inversion on the current line, per muscle, while it can warm-start the next sample.
  struct Previous {
    std::optional<NurbsInverse> inverse;
    std::int64_t sample = -2;  ///< index along the line
  };

  ElementFibre& slotOf(std::int32_t ia, std::int32_t ib, std::int32_t ic, std::int32_t element, int muscle) {
    const std::size_t cell = s_.columns.cellOf(ia, ib, ic);
    std::int32_t& index = slot_[cell * s_.muscles.size() + std::size_t(muscle)];
    if (index < 0) {
      index = std::int32_t(out_.fibres.size());
      out_.fibres.push_back(ElementFibre{element, muscle, {}, {}});
    }
    return out_.fibres[std::size_t(index)];
  }

  /// Inverts the run's samples (x holds their coordinates across the rays) in muscle m's volume and
  /// adds their directions to the pair's means: converged ones to one mean, those outside to the other.
  void invertRun(const SampleRun& run, Eigen::Vector3d& x, ElementFibre& fibre, int m) {
    const MuscleVolume& muscle = s_.muscles[std::size_t(m)];
    if (muscle.harmonic) return sampleField(run, x, fibre, m);
    const int n = frame_.samplesPerAxis;
    FibreStatistics& counters = out_.stats[std::size_t(m)];
    for (int s = run.first; s < run.first + run.count; ++s) {
      x[s_.axes.a] = frame_.sampleCoordinate(s_.axes.a, run.voxel, s);
      const std::int64_t along = std::int64_t(run.voxel) * n + s;
      Previous& before = previous_[std::size_t(m)];
      // Warm starts stay within a tile along the rays, so chunk edges change nothing.
      const bool warm = before.inverse && before.sample + 1 == along && along % (std::int64_t(kTileSize) * n) != 0;
      const NurbsInverse inverse = warm ? invertNurbsVolumeFrom(muscle.lattice, x, *before.inverse, s_.options)
                                        : invertNurbsVolume(muscle.lattice, x, s_.options);
      counters.coldStarts += !warm;
      ++counters.inversions;
      counters.newtonIterations += inverse.iterations;
      counters.maxNewtonIterations = std::max(counters.maxNewtonIterations, inverse.iterations);
      counters.rejected += inverse.status == NurbsInverseStatus::Outside && inverse.iterations == 0;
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

  /// As invertRun, from the muscle's harmonic field: a sample where the field has a direction counts as
  /// converged, one outside the field's cells as outside.
  void sampleField(const SampleRun& run, Eigen::Vector3d& x, ElementFibre& fibre, int m) {
    const HarmonicFibreField& field = *s_.muscles[std::size_t(m)].harmonic;
    FibreStatistics& counters = out_.stats[std::size_t(m)];
    for (int s = run.first; s < run.first + run.count; ++s) {
      x[s_.axes.a] = frame_.sampleCoordinate(s_.axes.a, run.voxel, s);
      ++counters.inversions;
      ++fibre.samples;
      Eigen::Vector3d direction;
      if (!field.direction(x, direction)) {
        ++counters.outside;
        continue;
      }
      if (!fibre.started) {
        fibre.convergedMean = UnitDirectionMean(direction);
        fibre.started = true;
      }
      ++counters.converged;
      ++fibre.converged;
      fibre.convergedMean.add(direction);
    }
  }

  const FibreSampling& s_;
  const GridFrame& frame_;
  std::vector<std::int32_t> slot_;  ///< per cell and muscle, the pair's row in out_.fibres, or −1
  std::vector<Previous> previous_;
  std::array<int, 4> line_{-1, -1, -1, -1};
  ColumnFibres& out_;
};

/// Which columns of tiles hold some muscle: only they have samples to invert.
std::vector<std::uint8_t> columnsWithMuscle(const TileColumns& tileColumns, const VoxelModel& model,
                                            const std::vector<MuscleVolume>& muscles) {
  std::vector<std::uint8_t> hasMuscle(tileColumns.size(), 0);
  const std::size_t volumes = model.volumeCount();
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row)
    for (const auto& muscle : muscles)
      if (model.voxels.volumeWeights[row * volumes + std::size_t(muscle.volume)] > 0)
        hasMuscle[tileColumns.columnOf(model.voxels.index[row])] = 1;
  return hasMuscle;
}

/// Every column's pairs in (element, muscle) order, each averaged into its muscle's table (equation 3),
/// and the columns' counters added up.
std::vector<MuscleFibres> gatherFibres(const std::vector<ColumnFibres>& columns, const VoxelModel& model,
                                       const std::vector<MuscleVolume>& muscles, std::vector<FibreStatistics>& totals) {
  std::vector<MuscleFibres> result(muscles.size());
  totals.assign(muscles.size(), FibreStatistics{});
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
      t.rejected += c.rejected;
      t.maxNewtonIterations = std::max(t.maxNewtonIterations, c.maxNewtonIterations);
    }
  }
  std::sort(all.begin(), all.end(), [](const ElementFibre* a, const ElementFibre* b) {
    return a->element != b->element ? a->element < b->element : a->muscle < b->muscle;
  });
  const std::size_t volumes = model.volumeCount();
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
  return result;
}

}  // namespace

std::vector<MuscleFibres> computeMuscleFibres(const RayScene& scene, const LevelRules& rules,
                                              const VoxeliseSetup& setup, const VoxelModel& model,
                                              const std::vector<MuscleVolume>& muscles,
                                              const NurbsInverseOptions& options, std::vector<FibreStatistics>* stats) {
  const ElementLookup lookup(model);
  const RayAxes axes = chooseRayAxes(setup.frame);
  const TileColumns tileColumns(setup, axes);
  FibreSampling sampling{setup,  axes,        muscles, options,
                         lookup, tileColumns, 0,       std::vector<int>(model.volumeCount(), -1)};
  for (std::size_t m = 0; m < muscles.size(); ++m) {
    sampling.muscleMask |= VolumeMask{1} << muscles[m].volume;
    sampling.muscleOfVolume.at(static_cast<std::size_t>(muscles[m].volume)) = int(m);
  }

  std::vector<ColumnFibres> columns(tileColumns.size());
  const std::vector<std::uint8_t> hasMuscle = columnsWithMuscle(tileColumns, model, muscles);
  Progress progress("fibres: inverting", columns.size());
  // Columns differ a lot in work (most have no muscle): hand them out one by one.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, columns.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t column = range.begin(); column != range.end(); ++column) {
          columns[column].stats.resize(muscles.size());
          if (!hasMuscle[column]) continue;
          ColumnFibreSums sums(sampling, columns[column]);
          walkSampleLines(scene, rules, setup, sampling.axes, tileColumns.tileB(column), tileColumns.tileC(column),
                          [&](std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
                            sums.visit(ib, sb, ic, sc, run);
                          });
          progress.advance();
        }
      },
      tbb::simple_partitioner());
  progress.finish();

  std::vector<FibreStatistics> totals;
  std::vector<MuscleFibres> result = gatherFibres(columns, model, muscles, totals);
  if (stats) *stats = totals;
  return result;
}

}  // namespace hexflesh
