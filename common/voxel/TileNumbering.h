#pragma once
// Global element and node ids from per-tile counts, so that each chunk of a chunked run can number
// its own rows as the unchunked run numbers them, without the other chunks' rows (docs/formats.md,
// elements.h5 /tiles).
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/grid/TileBox.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// The node tiles a run owns: the tiles of its owned elements and, along an axis where those reach the
/// grid's last tile, the node lattice's tile beyond it (the nodes of the grid's far face). Chunks whose
/// owned boxes tile the grid own every node tile once.
TileBox ownedNodeTiles(const GridFrame& frame, const TileBox& owned);

/// How many elements each owned tile of a run holds, and how many nodes each owned node tile.
struct TileCounts {
  TileBox elementTiles;                ///< the run's owned tiles
  TileBox nodeTiles;                   ///< ownedNodeTiles(frame, elementTiles)
  std::vector<std::int32_t> elements;  ///< per tile of elementTiles, x-major, z fastest (tile order)
  std::vector<std::int32_t> nodes;     ///< per tile of nodeTiles, the same order
};

/// The counts of `model`'s owned tiles.
TileCounts countOwnedTiles(const VoxelModel& model);

/// The first global element id of every tile and the first global node id of every node tile, as an
/// unchunked run numbers them: elements and nodes are in tile order (tileOrderKey), so a tile's first id
/// is the count of everything in the tiles before it.
class TileNumbering {
 public:
  /// From the counts of runs whose owned boxes cover every tile of `frame` once; throws Error naming the
  /// tile that two runs own or none does.
  TileNumbering(const GridFrame& frame, const std::vector<TileCounts>& runs);

  std::int64_t elementCount() const { return elementStart_.back(); }
  std::int64_t nodeCount() const { return nodeStart_.back(); }
  /// First global id of tile (ti, tj, tk)'s elements; of the tile after the last, elementCount().
  std::int64_t firstElement(std::int32_t ti, std::int32_t tj, std::int32_t tk) const;
  std::int64_t firstNode(std::int32_t ti, std::int32_t tj, std::int32_t tk) const;

  /// The global id of each element of `model` in its owned tiles, −1 for the others.
  std::vector<std::int32_t> elementIds(const VoxelModel& model) const;
  /// The same for a run's element grid indices alone (`index`: #E × 3, flat, in tile order) and its
  /// owned tiles.
  std::vector<std::int32_t> elementIds(const std::vector<std::int32_t>& index, const TileBox& owned) const;
  /// The global id of each node of `model` in the node tiles from model.owned.lo to model.owned.hi
  /// (inclusive) per axis, which hold every corner of the owned elements and whose nodes the run's box
  /// holds completely; −1 for the others. Throws Error where the run holds another number of nodes in
  /// such a tile than the counts say (chunks computed from other inputs).
  std::vector<std::int32_t> nodeIds(const VoxelModel& model) const;

 private:
  std::array<std::int32_t, 3> tiles_, nodeTiles_;
  std::vector<std::int64_t> elementStart_, nodeStart_;  ///< per tile in tile order, then the total
};

}  // namespace hexflesh
