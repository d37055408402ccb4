#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/grid/TileBox.h"

namespace hexflesh {

/// Corner c of a hexahedron is node (i, j, k) + kHexCorners[c] of its voxel: the VTK / Abaqus C3D8
/// order (bottom face counter-clockwise seen from above, then the top face), so exported meshes
/// need no reordering.
inline constexpr std::int32_t kHexCorners[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

/// The result of voxelisation (section 4.1): occupied voxels, elements and nodes of a box of tiles.
/// All tables are in tile order (tileOrderKey), hence independent of threads and chunking.
struct VoxelModel {
  GridFrame frame;
  double minInsideFraction = 0.5;
  std::vector<std::string> volumeNames;
  /// Per volume, 1 where voxelise decided its inside by winding numbers, 0 by ray parity: the later
  /// stages that walk the same sample lines take this decision instead of checking the meshes again.
  std::vector<std::uint8_t> volumeByWinding;
  TileBox box;    ///< the tiles computed: the chunk and its halo, or the whole grid
  TileBox owned;  ///< the tiles this run is responsible for (the chunk without halo)

  /// Voxels of the box with at least one sample inside a level-0 volume.
  struct Voxels {
    std::vector<std::array<std::int32_t, 3>> index;  ///< #O grid indices (i, j, k)
    std::vector<std::uint32_t> insideSamples;        ///< #O n(e): samples inside the union of level-0 volumes
    std::vector<double> volumeWeights;               ///< #O × #volumes, equation 2; each row sums to 1
    std::vector<std::int32_t> element;               ///< #O element id, or −1 if not an element
  } voxels;

  /// Elements: the occupied voxels with more than minInsideFraction of their samples inside.
  struct Elements {
    std::vector<std::int32_t> voxel;                 ///< #E row of `voxels`
    std::vector<std::array<std::int32_t, 8>> nodes;  ///< #E node ids in kHexCorners order
    std::vector<std::uint8_t> owned;                 ///< #E 1 if its tile lies in `owned`
  } elements;

  /// Nodes: the corners of the elements.
  std::vector<std::array<std::int32_t, 3>> nodeIndex;  ///< #N node grid indices

  std::size_t volumeCount() const { return volumeNames.size(); }
  /// #E the grid index of every element, in element order.
  std::vector<std::array<std::int32_t, 3>> elementIndices() const {
    std::vector<std::array<std::int32_t, 3>> indices;
    indices.reserve(elements.voxel.size());
    for (const std::int32_t row : elements.voxel) indices.push_back(voxels.index[std::size_t(row)]);
    return indices;
  }
  double fraction(std::size_t occupied) const {
    const int n = frame.samplesPerAxis;
    return voxels.insideSamples[occupied] / double(n * n * n);
  }
};

}  // namespace hexflesh

namespace hexflesh {

/// Occupied voxels in any order, as one column of tiles of a voxelisation finds them or as one chunk
/// brings them to a merge.
struct OccupiedVoxels {
  std::vector<std::array<std::int32_t, 3>> index;  ///< #O grid indices
  std::vector<std::uint32_t> insideSamples;        ///< #O
  std::vector<double> volumeWeights;               ///< #O × #volumes
};

/// Orders occupied voxels (given in parts, taken over and freed as they are copied) in tile order,
/// selects the elements (more than minInsideFraction of the samples inside) and numbers their nodes
/// in tile order. Every voxel must lie inside `box` and appear once.
VoxelModel assembleVoxelModel(const GridFrame& frame, double minInsideFraction,
                              const std::vector<std::string>& volumeNames, const TileBox& box, const TileBox& owned,
                              std::vector<OccupiedVoxels> parts);

/// Stitches chunk results into the model one unchunked run makes: each chunk contributes the occupied
/// voxels of its owned tiles (its halo is recomputed by its neighbours), then assembleVoxelModel
/// numbers everything again over the whole grid. Throws Error if the chunks disagree on the frame or
/// the volumes, or if their owned boxes overlap or leave tiles uncovered.
VoxelModel mergeVoxelModels(const std::vector<VoxelModel>& chunks);

}  // namespace hexflesh
