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

}  // namespace

LayerMaterials computeLayerMaterials(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                                     const VoxelModel& model, const LayerMaterialSetup& layers,
                                     const SkinDistance& distance,
                                     const std::vector<std::array<std::int32_t, 3>>& intersected,
                                     LayerStatistics* stats) {
  const GridFrame& frame = setup.frame;
  const RayAxes axes = chooseRayAxes(frame);
  const std::size_t materials = layers.materials.size();
  const std::size_t elementCount = model.elements.voxel.size();
  const ElementLookup lookup(model);

  // Half the extent of a voxel's samples about its centre.
  std::array<double, 3> sampleReach;
  for (int axis = 0; axis < 3; ++axis) sampleReach[axis] = (0.5 - 0.5 / frame.samplesPerAxis) * frame.voxelSize[axis];
  const double deepestEnd = layers.deepestLayerEnd();
  const VolumeMask carrierBit = VolumeMask{1} << layers.carrier;

  const TileColumns tileColumns(setup, axes);
  std::vector<ColumnResult> columns(tileColumns.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, columns.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t column = range.begin(); column != range.end(); ++column) {
          ColumnResult& out = columns[column];
          out.stats.layerSamples.assign(layers.layers.size(), 0);
          const std::int32_t tileB = tileColumns.tileB(column), tileC = tileColumns.tileC(column);
          const std::int32_t a0 = setup.box.firstVoxel(axes.a), lengthA = setup.box.endVoxel(axes.a, frame) - a0;
          std::vector<std::int32_t> slot(std::size_t(lengthA) * kTileSize * kTileSize, -1);  // −2: not an element
          SkinDistance::Cursor cursor(distance);
          // Per cell: 0 not yet looked at, 1 all samples share `cellMask`, 2 each sample on its own.
          std::vector<std::uint8_t> cellState(slot.size(), 0);
          std::vector<std::uint64_t> cellMask(slot.size(), 0);
          walkSampleLines(scene, rules, setup, axes, tileB, tileC,
                          [&](std::int32_t ib, int sb, std::int32_t ic, int sc, const SampleRun& run) {
                            const std::size_t cell =
                                (std::size_t(run.voxel - a0) * kTileSize + std::size_t(ib % kTileSize)) * kTileSize +
                                std::size_t(ic % kTileSize);
                            std::int32_t& local = slot[cell];
                            std::array<std::int32_t, 3> voxel;
                            voxel[axes.a] = run.voxel;
                            voxel[axes.b] = ib;
                            voxel[axes.c] = ic;
                            if (local == -1) {
                              const std::int32_t element = lookup.element(voxel);
                              if (element < 0) {
                                local = -2;
                              } else {
                                local = std::int32_t(out.elements.size());
                                out.elements.push_back(element);
                                out.sums.resize(out.sums.size() + materials, 0.0);
                              }
                            }
                            if (local < 0) return;
                            double* sums = &out.sums[std::size_t(local) * materials];
                            const double share = 1.0 / double(__builtin_popcountll(run.owners));
                            for (VolumeMask rest = run.owners & ~carrierBit; rest; rest &= rest - 1)
                              sums[layers.volumeMaterial[std::size_t(__builtin_ctzll(rest))]] += run.count * share;
                            if (!(run.owners & carrierBit)) return;
                            out.stats.carrierSamples += run.count;
                            const int carrierMaterial = layers.volumeMaterial[std::size_t(layers.carrier)];
                            if (layers.layers.empty()) {
                              sums[carrierMaterial] += run.count * share;
                              return;
                            }
                            const auto add = [&](std::uint64_t mask, int count) {
                              if (!mask) {
                                sums[carrierMaterial] += count * share;
                                return;
                              }
                              const double each = share / double(__builtin_popcountll(mask));
                              for (std::uint64_t rest = mask; rest; rest &= rest - 1) {
                                const int l = __builtin_ctzll(rest);
                                sums[layers.layers[std::size_t(l)].material] += count * each;
                                out.stats.layerSamples[std::size_t(l)] += count;
                              }
                            };
                            if (!cellState[cell]) {
                              Eigen::Vector3d centre;
                              for (int axis = 0; axis < 3; ++axis)
                                centre[axis] = frame.planeCoordinate(axis, voxel[axis]) + 0.5 * frame.voxelSize[axis];
                              double low = 0, high = 0, d = distance.bandWidth();
                              bool clear = false;
                              if (cursor.depthBounds(centre, sampleReach, low, high)) {
                                d = cursor.depth(centre);
                                clear = true;
                                for (const auto& layer : layers.layers)
                                  clear = clear && !(low <= layer.startDepth && layer.startDepth <= high) &&
                                          !(low <= layer.endDepth && layer.endDepth <= high);
                              } else {
                                clear = cursor.deeperThan(centre, sampleReach, deepestEnd);
                              }
                              cellState[cell] = clear ? 1 : 2;
                              cellMask[cell] = layersAt(layers.layers, d);
                              if (clear) out.stats.deepestDepth = std::max(out.stats.deepestDepth, d);
                              out.stats.uniformVoxels += clear;
                            }
                            if (cellState[cell] == 1) {
                              add(cellMask[cell], run.count);
                              return;
                            }
                            Eigen::Vector3d x;
                            x[axes.b] = frame.sampleCoordinate(axes.b, ib, sb);
                            x[axes.c] = frame.sampleCoordinate(axes.c, ic, sc);
                            for (int s = run.first; s < run.first + run.count; ++s) {
                              x[axes.a] = frame.sampleCoordinate(axes.a, run.voxel, s);
                              const double d = cursor.depth(x);
                              out.stats.deepestDepth = std::max(out.stats.deepestDepth, d);
                              ++out.stats.depthQueries;
                              add(layersAt(layers.layers, d), 1);
                            }
                          });
        }
      },
      tbb::simple_partitioner());

  LayerMaterials result;
  result.weights.assign(elementCount * materials, 0.0);
  LayerStatistics totals;
  totals.layerSamples.assign(layers.layers.size(), 0);
  for (const ColumnResult& column : columns) {
    for (std::size_t k = 0; k < column.elements.size(); ++k) {
      const std::size_t element = std::size_t(column.elements[k]);
      const double inside = model.voxels.insideSamples[std::size_t(model.elements.voxel[element])];
      for (std::size_t m = 0; m < materials; ++m)
        result.weights[element * materials + m] = column.sums[k * materials + m] / inside;
    }
    for (std::size_t l = 0; l < layers.layers.size(); ++l) totals.layerSamples[l] += column.stats.layerSamples[l];
    totals.carrierSamples += column.stats.carrierSamples;
    totals.depthQueries += column.stats.depthQueries;
    totals.uniformVoxels += column.stats.uniformVoxels;
    totals.deepestDepth = std::max(totals.deepestDepth, column.stats.deepestDepth);
  }

  // The epidermis (Figure 6).
  result.epidermisType = classifyEpidermis(model, intersected, &totals.typeTwo);
  const double edge = (frame.voxelSize[0] + frame.voxelSize[1] + frame.voxelSize[2]) / 3.0;
  const double epidermal = std::min(1.0, layers.epidermisThickness / edge);
  for (std::size_t e = 0; e < elementCount; ++e) {
    const EpidermisType type = result.epidermisType[e];
    totals.typeOne += type == EpidermisType::Intersected;
    totals.typeThree += type == EpidermisType::Adjacent;
    if (type == EpidermisType::None || layers.epidermisMaterial < 0) continue;
    double* w = &result.weights[e * materials];
    for (std::size_t m = 0; m < materials; ++m) w[m] *= 1.0 - epidermal;
    w[layers.epidermisMaterial] += epidermal;
  }

  // Blended parameters.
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
  if (stats) *stats = totals;
  return result;
}

}  // namespace hexflesh
