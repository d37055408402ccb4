#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/EpidermisTypes.h"
#include "hexflesh/Materials.h"
#include "hexflesh/ModelDescription.h"
#include "hexflesh/SkinDistance.h"
#include "hexflesh/VoxeliseVolumes.h"

namespace hexflesh {

/// A layer as the computation sees it: a depth range and the column of its material.
struct LayerBand {
  std::string name;
  int material = 0;        ///< index into LayerMaterialSetup::materials
  double startDepth = 0;   ///< mm
  double endDepth = 0;     ///< mm, startDepth + thickness (exclusive)
};

/// What computeLayerMaterials needs besides the geometry: the materials (the columns of the weight
/// table), each volume's material, the carrying volume, the layers and the epidermis.
struct LayerMaterialSetup {
  std::vector<Material> materials;     ///< #M
  std::vector<int> volumeMaterial;     ///< #volumes, index into materials
  int carrier = 0;                     ///< volume index of the level-0 volume that carries the layers
  std::vector<LayerBand> layers;       ///< ≤ 64
  int epidermisMaterial = -1;          ///< index into materials, or −1 for no epidermis
  double epidermisThickness = 0;       ///< t, mm
  /// Deepest depth any layer reaches, mm (the distance grid's band must exceed it).
  double deepestLayerEnd() const;
};

/// The setup of a model description's `layers:` section: every material of the description (Table 1
/// defaults and the file's own) as the columns, in the description's order. Throws Error naming the
/// file if it has no `layers:` section.
LayerMaterialSetup makeLayerMaterialSetup(const ModelDescription& description);

/// Per element materials: weights of every material and the blended parameters.
struct LayerMaterials {
  std::vector<double> weights;               ///< #E × #M, each row sums to 1
  std::vector<EpidermisType> epidermisType;  ///< #E
  std::vector<double> shearModulus, bulkModulus, density;  ///< #E, weight-blended μ, κ (MPa), ρ (g/mm³)
  std::vector<double> youngsModulus, poissonRatio;         ///< #E, E and ν of the blended μ, κ
};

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
