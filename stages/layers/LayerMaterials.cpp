#include "hexflesh/layers/LayerMaterials.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "hexflesh/sampling/SampleLines.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/voxel/ElementLookup.h"

namespace hexflesh {
namespace {

/// Bit l set: layer l holds depth d.
std::uint64_t layersAt(const std::vector<LayerBand>& layers, double d) {
  std::uint64_t mask = 0;
  for (std::size_t l = 0; l < layers.size(); ++l)
    if (layers[l].startDepth <= d && d < layers[l].endDepth) mask |= std::uint64_t{1} << l;
  return mask;
}

struct ColumnResult {
  std::vector<std::int32_t> elements;  ///< elements of this column
  std::vector<double> sums;            ///< per element, #M sums of sample weights
  LayerStatistics stats;
};

/// What every column's sums share: the model, the layers, the distance and the fixed quantities of
/// the grid.
struct LayerSampling {
  const VoxeliseSetup& setup;
  const RayAxes axes;
  const LayerMaterialSetup& layers;
  const SkinDistance& distance;
  const ElementLookup& lookup;
  const TileColumns& columns;
  std::array<double, 3> sampleReach;  ///< half the extent of a voxel's samples about its centre, mm
  double deepestEnd;                  ///< deepest end of any layer, mm
  VolumeMask carrierBit;
};

/// The material sums of one column of tiles: each run of samples the walk reports is shared among its
/// owners, the carrier's share among the layers at the samples' depths (one depth for a whole voxel
/// whose samples all lie in the same layers, else each sample's own).
class ColumnLayerSums {
 public:
  ColumnLayerSums(const LayerSampling& sampling, ColumnResult& out)
      : s_(sampling),
        frame_(sampling.setup.frame),
        slot_(sampling.columns.cellsPerColumn(), -1),
        cellState_(slot_.size(), 0),
        cellMask_(slot_.size(), 0),
        cursor_(sampling.distance),
        out_(out) {
    out_.stats.layerSamples.assign(s_.layers.layers.size(), 0);
  }

  /// One run of samples of the walk (walkSampleLines' visitor).
  void visit(std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
    const RayAxes& axes = s_.axes;
    const std::size_t cell = s_.columns.cellOf(run.voxel, ib, ic);
    std::array<std::int32_t, 3> voxel;
    voxel[axes.a] = run.voxel;
    voxel[axes.b] = ib;
    voxel[axes.c] = ic;
    const std::int32_t local = slotOf(cell, voxel);
    if (local < 0) return;
    double* sums = &out_.sums[std::size_t(local) * s_.layers.materials.size()];
    const double share = 1.0 / double(__builtin_popcountll(run.owners));
    for (VolumeMask rest = run.owners & ~s_.carrierBit; rest; rest &= rest - 1)
      sums[s_.layers.volumeMaterial[std::size_t(__builtin_ctzll(rest))]] += run.count * share;
    if (!(run.owners & s_.carrierBit)) return;
    out_.stats.carrierSamples += run.count;
    if (s_.layers.layers.empty()) {
      sums[carrierMaterial()] += run.count * share;
      return;
    }
    if (!cellState_[cell]) classifyCell(cell, voxel);
    if (cellState_[cell] == 1) {
      addToLayers(sums, share, cellMask_[cell], run.count);
      return;
    }
    Eigen::Vector3d x;
    x[axes.b] = frame_.sampleCoordinate(axes.b, ib, sb);
    x[axes.c] = frame_.sampleCoordinate(axes.c, ic, sc);
    for (int sample = run.first; sample < run.first + run.count; ++sample) {
      x[axes.a] = frame_.sampleCoordinate(axes.a, run.voxel, sample);
      const double d = cursor_.depth(x);
      out_.stats.deepestDepth = std::max(out_.stats.deepestDepth, d);
      ++out_.stats.depthQueries;
      addToLayers(sums, share, layersAt(s_.layers.layers, d), 1);
    }
  }

 private:
  int carrierMaterial() const { return s_.layers.volumeMaterial[std::size_t(s_.layers.carrier)]; }

  /// The column's row of the voxel's element, made on first sight; −2 if the voxel is not an element.
  std::int32_t slotOf(std::size_t cell, const std::array<std::int32_t, 3>& voxel) {
    std::int32_t& local = slot_[cell];
    if (local == -1) {
      const std::int32_t element = s_.lookup.element(voxel);
      if (element < 0) {
        local = -2;
      } else {
        local = std::int32_t(out_.elements.size());
        out_.elements.push_back(element);
        out_.sums.resize(out_.sums.size() + s_.layers.materials.size(), 0.0);
      }
    }
    return local;
  }

  /// `count` samples' shares to the layers of `mask`, 1/k each of k, or to the carrier's material.
  void addToLayers(double* sums, double share, std::uint64_t mask, int count) {
    if (!mask) {
      sums[carrierMaterial()] += count * share;
      return;
    }
    const double each = share / double(__builtin_popcountll(mask));
    for (std::uint64_t rest = mask; rest; rest &= rest - 1) {
      const int l = __builtin_ctzll(rest);
      sums[s_.layers.layers[std::size_t(l)].material] += count * each;
      out_.stats.layerSamples[std::size_t(l)] += count;
    }
  }

  /// Whether all of a voxel's samples lie in the same layers (state 1, their mask that of the centre),
  /// or must be looked at one by one (state 2).
  void classifyCell(std::size_t cell, const std::array<std::int32_t, 3>& voxel) {
    Eigen::Vector3d centre;
    for (int axis = 0; axis < 3; ++axis)
      centre[axis] = frame_.planeCoordinate(axis, voxel[axis]) + 0.5 * frame_.voxelSize[axis];
    double low = 0, high = 0, d = s_.distance.bandWidth();
    bool clear = false;
    if (cursor_.depthBounds(centre, s_.sampleReach, low, high)) {
      d = cursor_.depth(centre);
      clear = true;
      for (const auto& layer : s_.layers.layers)
        clear = clear && !(low <= layer.startDepth && layer.startDepth <= high) &&
                !(low <= layer.endDepth && layer.endDepth <= high);
    } else {
      clear = cursor_.deeperThan(centre, s_.sampleReach, s_.deepestEnd);
    }
    cellState_[cell] = clear ? 1 : 2;
    cellMask_[cell] = layersAt(s_.layers.layers, d);
    if (clear) out_.stats.deepestDepth = std::max(out_.stats.deepestDepth, d);
    out_.stats.uniformVoxels += clear;
  }

  const LayerSampling& s_;
  const GridFrame& frame_;
  std::vector<std::int32_t> slot_;       ///< per cell of the column, the element's row; −1 unseen, −2 none
  std::vector<std::uint8_t> cellState_;  ///< per cell: 0 not yet looked at, 1 uniform, 2 sample by sample
  std::vector<std::uint64_t> cellMask_;  ///< per uniform cell, the layers of all its samples
  SkinDistance::Cursor cursor_;
  ColumnResult& out_;
};

/// Element weights from the columns' sums (equation 2: over the element's samples inside the model),
/// and the columns' counters added up.
void gatherColumns(const std::vector<ColumnResult>& columns, const VoxelModel& model, std::size_t materials,
                   std::size_t layerCount, LayerMaterials& result, LayerStatistics& totals) {
  result.weights.assign(model.elements.voxel.size() * materials, 0.0);
  totals.layerSamples.assign(layerCount, 0);
  for (const ColumnResult& column : columns) {
    for (std::size_t k = 0; k < column.elements.size(); ++k) {
      const std::size_t element = std::size_t(column.elements[k]);
      const double inside = model.voxels.insideSamples[std::size_t(model.elements.voxel[element])];
      for (std::size_t m = 0; m < materials; ++m)
        result.weights[element * materials + m] = column.sums[k * materials + m] / inside;
    }
    for (std::size_t l = 0; l < layerCount; ++l) totals.layerSamples[l] += column.stats.layerSamples[l];
    totals.carrierSamples += column.stats.carrierSamples;
    totals.depthQueries += column.stats.depthQueries;
    totals.uniformVoxels += column.stats.uniformVoxels;
    totals.deepestDepth = std::max(totals.deepestDepth, column.stats.deepestDepth);
  }
}

/// The epidermis (Figure 6): types 1 and 3 take the epidermal weight t / e_avg and scale the others.
void applyEpidermis(const VoxelModel& model, const LayerMaterialSetup& layers,
                    const std::vector<std::array<std::int32_t, 3>>& intersected, LayerMaterials& result,
                    LayerStatistics& totals) {
  const std::size_t materials = layers.materials.size();
  result.epidermisType = classifyEpidermis(model, intersected, &totals.typeTwo);
  const auto& size = model.frame.voxelSize;
  const double edge = (size[0] + size[1] + size[2]) / 3.0;
  const double epidermal = std::min(1.0, layers.epidermisThickness / edge);
  for (std::size_t e = 0; e < result.epidermisType.size(); ++e) {
    const EpidermisType type = result.epidermisType[e];
    totals.typeOne += type == EpidermisType::Intersected;
    totals.typeThree += type == EpidermisType::Adjacent;
    if (type == EpidermisType::None || layers.epidermisMaterial < 0) continue;
    double* w = &result.weights[e * materials];
    for (std::size_t m = 0; m < materials; ++m) w[m] *= 1.0 - epidermal;
    w[layers.epidermisMaterial] += epidermal;
  }
}

/// μ, κ and ρ blended linearly by weight; E and ν from the blended μ and κ.
void blendParameters(const LayerMaterialSetup& layers, LayerMaterials& result) {
  const std::size_t materials = layers.materials.size(), elementCount = result.epidermisType.size();
  result.shearModulus.resize(elementCount);
  result.bulkModulus.resize(elementCount);
  result.density.resize(elementCount);
  result.youngsModulus.resize(elementCount);
  result.poissonRatio.resize(elementCount);
  for (std::size_t e = 0; e < elementCount; ++e) {
    double mu = 0, kappa = 0, rho = 0;
    for (std::size_t m = 0; m < materials; ++m) {
      const double w = result.weights[e * materials + m];
      if (w == 0) continue;
      mu += w * layers.materials[m].shearModulus();
      kappa += w * layers.materials[m].bulkModulus();
      rho += w * layers.materials[m].density;
    }
    result.shearModulus[e] = mu;
    result.bulkModulus[e] = kappa;
    result.density[e] = rho;
    result.youngsModulus[e] = 9.0 * kappa * mu / (3.0 * kappa + mu);
    result.poissonRatio[e] = (3.0 * kappa - 2.0 * mu) / (2.0 * (3.0 * kappa + mu));
  }
}

}  // namespace

LayerMaterials computeLayerMaterials(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                                     const VoxelModel& model, const LayerMaterialSetup& layers,
                                     const SkinDistance& distance,
                                     const std::vector<std::array<std::int32_t, 3>>& intersected,
                                     LayerStatistics* stats) {
  const GridFrame& frame = setup.frame;
  const ElementLookup lookup(model);
  const RayAxes axes = chooseRayAxes(frame);
  const TileColumns tileColumns(setup, axes);
  LayerSampling sampling{setup,
                         axes,
                         layers,
                         distance,
                         lookup,
                         tileColumns,
                         {},
                         layers.deepestLayerEnd(),
                         VolumeMask{1} << layers.carrier};
  for (int axis = 0; axis < 3; ++axis)
    sampling.sampleReach[axis] = (0.5 - 0.5 / frame.samplesPerAxis) * frame.voxelSize[axis];

  std::vector<ColumnResult> columns(tileColumns.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, columns.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t column = range.begin(); column != range.end(); ++column) {
          ColumnLayerSums sums(sampling, columns[column]);
          walkSampleLines(scene, rules, setup, sampling.axes, tileColumns.tileB(column), tileColumns.tileC(column),
                          [&](std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
                            sums.visit(ib, sb, ic, sc, run);
                          });
        }
      },
      tbb::simple_partitioner());

  LayerMaterials result;
  LayerStatistics totals;
  gatherColumns(columns, model, layers.materials.size(), layers.layers.size(), result, totals);
  applyEpidermis(model, layers, intersected, result, totals);
  blendParameters(layers, result);
  if (stats) *stats = totals;
  return result;
}

}  // namespace hexflesh
