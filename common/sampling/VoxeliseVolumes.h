#pragma once
#include <vector>

#include "hexflesh/grid/RunLimits.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/scene/RayScene.h"
#include "hexflesh/voxel/LevelRules.h"
#include "hexflesh/voxel/VoxelModel.h"
#include "hexflesh/winding/SurfaceWindings.h"

namespace hexflesh {

/// What voxeliseVolumes needs besides the scene.
struct VoxeliseSetup {
  GridFrame frame;
  double minInsideFraction = 0.5;
  std::vector<std::string> volumeNames;
  std::vector<VolumeMask> surfaceVolumes;  ///< per scene surface: the volumes it bounds
  TileBox box;                             ///< tiles to compute (chunk plus halo, or whole grid)
  TileBox owned;                           ///< tiles owned (chunk without halo)
  /// Where every ray starts along each axis: below the scene's bounds, the same for every chunk, so
  /// that a line's crossings (and hence every result) do not depend on the chunking.
  std::array<double, 3> rayStart{0, 0, 0};
  /// The surfaces whose inside the winding number decides (inside: winding or auto); none if null.
  /// Not owned: it outlives the walks.
  const SurfaceWindings* windings = nullptr;
};

/// A volume as voxelisation sees it: its level and the surfaces (indices into the mesh list) that bound it.
struct VolumeBounds {
  std::string name;
  int level = 0;
  std::vector<int> surfaces;
};

/// Tiles of halo around a chunk: one leaf tile is more than the one voxel that the neighbour tests of
/// the later stages (epidermis type 3, outermost nodes) look across, and keeps boxes leaf-aligned.
inline constexpr std::int32_t kChunkHaloTiles = 1;

/// Everything voxeliseVolumes needs that follows from the meshes, the volumes and the grid spec: the
/// grid over the level-0 volumes (placeGrid), the volumes each surface bounds, the chunk's tiles and
/// halo, and the rays' start below every surface. Throws Error when the chunk's tiles exceed `limits`
/// (requireWithinLimits), or when the meshes, of any level, reach so far beyond the grid that a ray's
/// float distances could not tell its samples apart.
/// @param[in] meshes   every surface, in scene order
/// @param[in] volumes  #volumes ≤ 64, each naming its bounding surfaces by index into `meshes`
VoxeliseSetup planVoxelise(const std::vector<const SurfaceMesh*>& meshes, const std::vector<VolumeBounds>& volumes,
                           const GridSpec& grid, const ChunkSpec& chunk, const RunLimits& limits = {});

/// Counters of one voxelisation.
struct VoxeliseStatistics {
  std::int64_t rays = 0, crossings = 0, samples = 0, insideSamples = 0;
  int rayAxis = 0;
  double traceSeconds = 0, numberSeconds = 0;
};

/// Voxelises the volumes of `scene` on the tiles of setup.box (section 4.1, Figures 3–5).
///
/// Rays run along the grid axis with the most voxels, one per line of samples (n per voxel along each
/// of the two other axes), and each sample's enclosing volumes follow from the parity of crossings
/// before it, or, for the surfaces in setup.windings, from their winding numbers (WindingSamples.h); LevelRules give
/// its owners and weights (equation 1), summed per voxel in a fixed order (equation 2). Work is split per column of
/// tiles along the ray axis (TBB, any thread count, same bits). Then elements and nodes are numbered in tile order.
/// @param[in]  scene   the surfaces, indexed as in setup.surfaceVolumes
/// @param[in]  rules   level rules over setup.volumeNames
/// @param[out] stats   counters and phase times, if not null
VoxelModel voxeliseVolumes(const RayScene& scene, const LevelRules& rules, const VoxeliseSetup& setup,
                           VoxeliseStatistics* stats = nullptr);

}  // namespace hexflesh
