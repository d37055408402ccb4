#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/layers/EpidermisTypes.h"
#include "hexflesh/layers/SkinDistance.h"
#include "hexflesh/model/LayerMaterialSetup.h"
#include "hexflesh/sampling/VoxeliseVolumes.h"

namespace hexflesh {

/// Counters of one computation.
struct LayerStatistics {
  std::vector<std::int64_t> layerSamples;  ///< per layer, the samples inside it (before 1/n sharing)
  std::int64_t carrierSamples = 0;         ///< samples the carrying volume owns (alone or shared)
  std::int64_t depthQueries = 0;           ///< samples whose depth was sampled one by one
  std::int64_t uniformVoxels = 0;          ///< voxels whose samples all share one layer set
  double deepestDepth = 0;                 ///< deepest carrier depth seen (at the centre of voxels not sampled
                                           ///< one by one), mm, capped at the band
  std::int64_t typeOne = 0, typeTwo = 0, typeThree = 0;
};

/// Element materials from layers and the epidermis (paper section 4.2, equation 2, Figure 6).
///
/// Walks the same sample lines as voxelisation (walkSampleLines). Each sample's owners (level rules)
/// share it evenly, 1/n(s) each; an owner other than the carrying volume gives its share to its own
/// material, so a muscle inside the dermis keeps the muscle. The carrying volume's share goes to
/// the layers whose depth range holds the sample's depth below the outer surface
/// (start ≤ depth < start + thickness), 1/k to each of k overlapping layers, or to the carrying
/// volume's material where no layer holds it. Element weights are the mean over the element's samples
/// inside the model (equation 2). Then types 1 and 3 (classifyEpidermis) take the epidermal weight
/// t / e_avg (e_avg the mean voxel edge; capped at 1) and scale their other weights by 1 − t / e_avg.
/// μ, κ and ρ are blended linearly by weight; E = 9κμ / (3κ + μ) and ν = (3κ − 2μ) / (2(3κ + μ)).
///
/// A voxel whose centre depth is farther from every layer boundary than the L1 distance from its
/// centre to its outermost sample has all its samples in the same layers (each partial derivative
/// of the trilinear depth is a mean of differences of a distance, at most 1), and is counted without
/// sampling each depth. Work is split per column of tiles; any thread count and any
/// chunking give the same bits for owned elements.
/// @param[in] model        the voxelise stage's output for setup.box
/// @param[in] distance     depth below the outer surface; its band must exceed the deepest layer
/// @param[in] intersected  intersectedVoxels of the outer surface over setup.box
/// @param[out] stats       counters, if not null
LayerMaterials computeLayerMaterials(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                                     const VoxelModel& model, const LayerMaterialSetup& layers,
                                     const SkinDistance& distance,
                                     const std::vector<std::array<std::int32_t, 3>>& intersected,
                                     LayerStatistics* stats = nullptr);

}  // namespace hexflesh
