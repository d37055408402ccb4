#pragma once
// One chunk's rows of the model joined from chunks (assemble --chunk K/N writes model.part.h5,
// assemble --join N maps the parts into model.h5; docs/assemble.md, "Chunks").
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/assemble/AssembleModel.h"
#include "hexflesh/voxel/TileNumbering.h"

namespace hexflesh {

/// model.part.h5's name in a chunk's folder.
inline constexpr const char* kModelPartFile = "model.part.h5";
/// Its root attribute `format` (a part is not a model the solver may read).
inline constexpr const char* kModelPartFormat = "hexflesh-model-part";

/// A run of a part's rows that are consecutive in the joined model too: rows [partFirst, partFirst + rows)
/// of the part are rows [first, first + rows) of the model. An element run also counts the fibres and
/// muscle pairs of its elements; a node run, its anchored nodes.
struct PartRun {
  std::int64_t first = 0, rows = 0, partFirst = 0;
  std::int64_t fibres = 0, musclePairs = 0;  ///< element runs
  std::int64_t anchors = 0;                  ///< node runs
};

/// A chunk's rows of the joined model: its owned elements (those of its owned tiles) and its owned
/// nodes (those of its owned node tiles, ownedNodeTiles), with every id (corner nodes, the elements of
/// fibres and muscle pairs, anchored nodes) the joined model's, as TileNumbering gives them.
struct ModelPart {
  AssembledModel rows;                   ///< the part's rows; solver.elasticAnchorStiffness empty (see anchors)
  std::vector<std::int32_t> anchorNode;  ///< the anchored nodes' global ids, ascending
  std::vector<double> anchorStiffness;   ///< their springs, N/mm
  std::vector<PartRun> elementRuns, nodeRuns;
  /// per sliding surface, the bounds (lo, hi) of the part's nodes that slide on it; NaN where none does
  std::vector<std::array<double, 6>> slidingBounds;
  std::int64_t modelElements = 0, modelNodes = 0;  ///< the joined model's counts
  std::int64_t rigidNodes = 0, slidingNodes = 0;   ///< of the part's nodes
  /// The part's share of solver::estimateCriticalTimeStep: the smallest L_e / c_e of its elements, ms,
  /// and the largest k/m of its anchored nodes that are not rigid, 1/ms² (masses from the chunk's
  /// elements, which hold every element around them).
  double elementStep = 0, largestAnchorRate = 0;
};

/// Takes the part of `chunk` (assembleChunkModel of the chunk's tables and `voxels`) that the chunk owns,
/// numbered by `numbering`. Throws Error where an owned element's corner has no global id (the chunks
/// were computed from other inputs).
ModelPart extractModelPart(const AssembledModel& chunk, const VoxelModel& voxels, const TileNumbering& numbering);

/// Writes model.part.h5: model.h5's datasets (solver::writeModel's and the display's) for the part's
/// rows, its runs (`part/element_runs`, `part/node_runs`), the sliding bounds (`part/sliding_bounds`),
/// the joined model's counts and the provenance; root `format` is kModelPartFormat.
void writeModelPart(const std::filesystem::path& path, const ModelPart& part, const Provenance& provenance,
                    const std::string& parametersJson);

/// A model.part.h5 as the join reads it: its runs and sliding bounds, the joined model's counts and how
/// many fibres lack a direction.
struct ModelPartIndex {
  std::vector<PartRun> elementRuns, nodeRuns;
  std::vector<std::array<double, 6>> slidingBounds;
  std::int64_t modelElements = 0, modelNodes = 0, partElements = 0, partNodes = 0;
  std::int64_t fibresWithoutDirection = 0, rigidNodes = 0, slidingNodes = 0;
  double elementStep = 0, largestAnchorRate = 0;
};
/// Reads the part index of an open model.part.h5; throws Error naming the file and the dataset when it
/// is not one or its runs do not add up.
ModelPartIndex readModelPartIndex(const TableFile& file);

}  // namespace hexflesh
