#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// The generation stages that run per chunk and whose outputs hexflesh-merge stitches, in the order
/// they must be merged (every later stage maps its rows through the merged elements.h5).
enum class ChunkedStage { Voxelise, Layers, Fibres, Boundary };
inline constexpr ChunkedStage kChunkedStages[] = {ChunkedStage::Voxelise, ChunkedStage::Layers, ChunkedStage::Fibres,
                                                  ChunkedStage::Boundary};

/// "voxelise", "layers", "fibres" or "boundary".
std::string stageName(ChunkedStage stage);

/// The distance grid files the boundary stage writes beside boundary.h5: <surface>.sdf.vdb for each
/// sliding surface of `spec`, in model.yaml order.
std::vector<std::string> slidingGridFiles(const BoundarySpec& spec);
/// The files a run of `stage` (a chunked stage, bind or assemble) leaves in its folder, manifest aside:
/// what a merge records, and pipelines/Snakefile's OUTPUTS. Throws Error for another stage.
std::vector<std::string> stageOutputFiles(const ModelDescription& model, const std::string& stage);
/// The inverse of stageName; throws Error listing the stages for another name.
ChunkedStage parseChunkedStage(const std::string& name);

/// What a merge reads and writes.
struct MergeRequest {
  std::filesystem::path work;  ///< the work folder: chunk outputs in <work>/chunk-K-of-N/, merged ones in <work>
  int chunks = 1;              ///< N, the chunk count the chunked runs used
  double fibresTolerance = 0;  ///< mm, the --tolerance the fibres chunks ran with (it enters their key)
  bool force = false;          ///< merge again even if <work> holds the merged outputs of these inputs
};

/// Whether the model has `stage` at all: layers needs a `layers:` section, fibres a muscle volume,
/// boundary a `boundary:` section (voxelise always runs).
bool stageApplies(const ModelDescription& model, ChunkedStage stage);

/// The cache key of `stage` for chunk `chunk` (ChunkSpec{} for the whole grid): the key the stage's
/// own run writes into its manifest and its tables' `input_hash`.
std::string chunkedStageKey(const ModelDescription& model, ChunkedStage stage, const ChunkSpec& chunk,
                            double fibresTolerance);

/// Stitches the outputs of `stage` in <work>/chunk-K-of-N/ (K = 0 … N−1) into the outputs one
/// unchunked run of the stage writes into <work>, the same data and the same `input_hash` (the
/// whole-grid key), and records the stage's manifest there, so that a later stage and a rerun of the
/// unchunked stage take them as current:
///  - voxelise: elements.h5 from the owned tiles' occupied voxels, numbered again over the whole grid
///    (mergeVoxelModels), and voxels.vdb from it;
///  - layers: materials.h5, each element's row from the chunk that owns its tile; skin.sdf.vdb;
///  - fibres: fibres.h5, per muscle the rows of owned elements, renumbered and in ascending id;
///  - boundary: boundary.h5, each node's row from a chunk that owns an element around it (chunks
///    that both own one must agree); the <surface>.sdf.vdb grids as the union of the chunks' bands.
/// Grids are merged leaf by leaf: a leaf only one chunk holds is taken whole, a leaf several hold
/// takes every chunk's active values. Layers, fibres and boundary read the merged elements.h5, so
/// voxelise is merged first. Outputs are written atomically; nothing is done if <work> already holds
/// this stage's merged outputs of the same inputs (unless request.force).
/// Throws Error naming the stage and the chunk when a chunk folder is missing, a chunk's run is
/// incomplete or was made from other inputs (its key differs from chunkedStageKey), or when the
/// chunks do not cover the grid; with more chunks than tiles, the error of splitIntoChunks.
void mergeChunks(const ModelDescription& model, ChunkedStage stage, const MergeRequest& request);

}  // namespace hexflesh
