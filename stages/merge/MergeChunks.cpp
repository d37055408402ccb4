#include "hexflesh/merge/MergeChunks.h"

#include <fmt/core.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "hexflesh/Version.h"
#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/inputs/BoundaryInputs.h"
#include "hexflesh/inputs/FibresInputs.h"
#include "hexflesh/inputs/LayersInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/stage/StageCache.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/tables/FibresTable.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/StageLock.h"
#include "hexflesh/vdb/MergeGridFiles.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {
namespace {

using Index3 = std::array<std::int32_t, 3>;

std::uint64_t packIndex(const Index3& v) {
  return (std::uint64_t(std::uint32_t(v[0])) << 42) | (std::uint64_t(std::uint32_t(v[1])) << 21) |
         std::uint64_t(std::uint32_t(v[2]));
}

/// Row of every grid index in a list of them (element or node indices of the merged model).
std::unordered_map<std::uint64_t, std::int32_t> rowsByIndex(const std::vector<Index3>& indices) {
  std::unordered_map<std::uint64_t, std::int32_t> rows;
  rows.reserve(indices.size());
  for (std::size_t r = 0; r < indices.size(); ++r) rows.emplace(packIndex(indices[r]), std::int32_t(r));
  return rows;
}

/// One chunk of a stage being merged: where it is and the key its run must have recorded.
struct ChunkInput {
  ChunkSpec spec;
  std::filesystem::path folder;
  std::string key;
  std::string label;  ///< "chunk K/N of stage S (<folder>)", for messages
};

/// The chunk folders of `stage`, each checked to hold a complete run made from these inputs.
std::vector<ChunkInput> chunkInputs(const ModelDescription& model, ChunkedStage stage, const MergeRequest& request) {
  // More chunks than tiles is a mistake of the request, not of a chunk: say so before naming a
  // missing chunk folder (the voxelise stage refuses such a --chunk too). Any chunk's grid frame will do.
  for (int k = 0; k < request.chunks; ++k) {
    const std::filesystem::path elements = request.work / ChunkSpec{k, request.chunks}.name() / "elements.h5";
    if (!std::filesystem::exists(elements)) continue;
    try {
      splitIntoChunks(readGridFrame(TableFile(elements, TableFile::Mode::Read), "grid"), request.chunks);
    } catch (const Error& error) {
      throw Error(fmt::format("stage {}, --chunks {}: {}", stageName(stage), request.chunks, error.what()));
    }
    break;
  }
  std::vector<ChunkInput> chunks;
  for (int k = 0; k < request.chunks; ++k) {
    ChunkInput chunk;
    chunk.spec = ChunkSpec{k, request.chunks};
    chunk.folder = request.work / chunk.spec.name();
    chunk.key = chunkedStageKey(model, stage, chunk.spec, request.fibresTolerance);
    const std::string name = stageName(stage);
    chunk.label = fmt::format("chunk {}/{} of stage {} ({})", k, request.chunks, name, chunk.folder.string());
    if (!std::filesystem::is_directory(chunk.folder))
      throw Error(fmt::format("{}: the chunk folder is missing; run hexflesh-{} --chunk {}/{} first", chunk.label, name,
                              k, request.chunks));
    std::string changed;  // which output no longer holds the bytes its run recorded
    if (!StageCache(chunk.folder, name, chunk.key).upToDate(&changed))
      throw Error(
          changed.empty()
              ? fmt::format("{}: no complete run of these inputs (the manifest {}.manifest.json is missing, or was "
                            "made from another model description, chunk count or program version); run "
                            "hexflesh-{} --chunk {}/{} again",
                            chunk.label, name, name, k, request.chunks)
              : fmt::format("{}: {}; run hexflesh-{} --chunk {}/{} again", chunk.label, changed, name, k,
                            request.chunks));
    chunks.push_back(std::move(chunk));
  }
  return chunks;
}

/// Opens a chunk's table and checks that its `input_hash` is the chunk's key (the manifest could be
/// current while the table was replaced by hand).
TableFile openChunkTable(const ChunkInput& chunk, const std::string& name) {
  TableFile file(chunk.folder / name, TableFile::Mode::Read);
  if (readProvenance(file).inputHash != chunk.key)
    throw Error(
        fmt::format("{}: {} was made from other inputs (its input_hash is not this chunk's key)", chunk.label, name));
  return file;
}

/// A chunk's table read through its home (`read`, e.g. readMaterialsTable), with the chunk named in
/// any error.
template <typename Read>
auto readChunkTable(const ChunkInput& chunk, const std::string& name, Read read) {
  const TableFile file = openChunkTable(chunk, name);
  try {
    return read(file);
  } catch (const Error& error) {
    throw Error(fmt::format("{}: {}", chunk.label, error.what()));
  }
}

/// The chunks' versions of one grid file, merged (mergeFloatGridFiles).
openvdb::GridPtrVec mergeFloatGrids(const std::vector<ChunkInput>& chunks, const std::string& name,
                                    const std::string& key) {
  std::vector<GridFileVersion> versions;
  for (const ChunkInput& chunk : chunks) versions.push_back({chunk.folder / name, chunk.label});
  return mergeFloatGridFiles(versions, key);
}

/// The merged elements.h5 the later stages' merges map their rows through.
VoxelModel mergedVoxelModel(const ModelDescription& model, const MergeRequest& request) {
  try {
    return readCurrentVoxelModel(request.work, hashVoxeliseInputs(model, ChunkSpec{}));
  } catch (const Error& error) {
    throw Error(fmt::format("{} (merge the voxelise stage first: hexflesh-merge --stage voxelise)", error.what()));
  }
}

/// Fills each merged row once from the chunk that owns it, so that a gap (a row no chunk owns) or an
/// overlap is caught instead of written.
class RowCoverage {
 public:
  explicit RowCoverage(std::size_t rows) : chunk_(rows, -1) {}
  /// True the first time `row` is claimed; false if `chunk` claims it again after another chunk.
  bool claim(std::size_t row, int chunk) {
    if (chunk_[row] >= 0) return false;
    chunk_[row] = chunk;
    return true;
  }
  int owner(std::size_t row) const { return chunk_[row]; }
  void requireComplete(const std::string& stage, const std::string& what, const std::vector<Index3>& indices) const {
    const auto gap = std::find(chunk_.begin(), chunk_.end(), -1);
    if (gap == chunk_.end()) return;
    const Index3& v = indices[std::size_t(gap - chunk_.begin())];
    throw Error(fmt::format("stage {}: {} {} of {} (grid index {}, {}, {}) is owned by no chunk", stage,
                            std::count(chunk_.begin(), chunk_.end(), -1), what, chunk_.size(), v[0], v[1], v[2]));
  }

 private:
  std::vector<int> chunk_;
};

/// Where `chunk`'s row of element `index` goes in the merged model; throws if the merged model lacks it.
std::int32_t mergedRow(const std::unordered_map<std::uint64_t, std::int32_t>& rows, const Index3& index,
                       const ChunkInput& chunk, const char* what) {
  const auto found = rows.find(packIndex(index));
  if (found == rows.end())
    throw Error(fmt::format("{}: {} ({}, {}, {}) is not in the merged elements.h5", chunk.label, what, index[0],
                            index[1], index[2]));
  return found->second;
}

void mergeVoxelise(const std::vector<ChunkInput>& chunks, const std::string& key, AtomicOutput& output,
                   const std::filesystem::path& work) {
  std::vector<VoxelModel> models;
  for (const ChunkInput& chunk : chunks) {
    try {
      models.push_back(readCurrentVoxelModel(chunk.folder, chunk.key, VoxelTables::WithoutNodes));
    } catch (const Error& error) {
      throw Error(fmt::format("{}: {}", chunk.label, error.what()));
    }
  }
  VoxelModel merged;
  try {
    merged = mergeVoxelModels(models);
  } catch (const Error& error) {
    throw Error(fmt::format("stage voxelise, {} chunks in {}: {}", chunks.size(), work.string(), error.what()));
  }
  models.clear();
  const Provenance provenance{"voxelise", kVersion, key, ""};
  writeVoxelModel(output.add(work / "elements.h5"), merged, provenance);
  writeVoxelGrids(output.add(work / "voxels.vdb"), merged, key);
  logInfo("voxelise: {} elements, {} nodes from {} chunks", merged.elements.voxel.size(), merged.nodeIndex.size(),
          chunks.size());
}

void mergeLayers(const ModelDescription& description, const MergeRequest& request,
                 const std::vector<ChunkInput>& chunks, const std::string& key, AtomicOutput& output) {
  const VoxelModel model = mergedVoxelModel(description, request);
  const LayerMaterialSetup setup = makeLayerMaterialSetup(description);
  const std::vector<Index3> indices = model.elementIndices();
  const auto rows = rowsByIndex(indices);
  const std::size_t count = indices.size(), m = setup.materials.size();
  LayerMaterials materials;
  materials.weights.resize(count * m);
  materials.epidermisType.resize(count);
  for (auto* column : {&materials.shearModulus, &materials.bulkModulus, &materials.density, &materials.youngsModulus,
                       &materials.poissonRatio})
    column->resize(count);
  RowCoverage coverage(count);
  for (const ChunkInput& chunk : chunks) {
    const MaterialsTable table = readChunkTable(chunk, "materials.h5", readMaterialsTable);
    const std::vector<Index3>& index = table.elementIndex;
    const std::size_t n = index.size();
    const LayerMaterials& rowsOfChunk = table.elements;
    if (table.materialNames.size() != m)
      throw Error(fmt::format("{}: materials.h5 has {} materials, the model description {}", chunk.label,
                              table.materialNames.size(), m));
    for (std::size_t r = 0; r < n; ++r) {
      if (!table.owned[r]) continue;
      const std::size_t row = std::size_t(mergedRow(rows, index[r], chunk, "element"));
      if (!coverage.claim(row, chunk.spec.index))
        throw Error(fmt::format("{}: element ({}, {}, {}) is also owned by chunk {}", chunk.label, index[r][0],
                                index[r][1], index[r][2], coverage.owner(row)));
      std::copy_n(rowsOfChunk.weights.begin() + r * m, m, materials.weights.begin() + row * m);
      materials.shearModulus[row] = rowsOfChunk.shearModulus[r];
      materials.bulkModulus[row] = rowsOfChunk.bulkModulus[r];
      materials.density[row] = rowsOfChunk.density[r];
      materials.youngsModulus[row] = rowsOfChunk.youngsModulus[r];
      materials.poissonRatio[row] = rowsOfChunk.poissonRatio[r];
      materials.epidermisType[row] = rowsOfChunk.epidermisType[r];
    }
  }
  coverage.requireComplete("layers", "element(s)", indices);
  const Provenance provenance{"layers", kVersion, key, ""};
  writeLayerMaterials(output.add(request.work / "materials.h5"), model, setup, materials, provenance);
  writeGridFile(output.add(request.work / "skin.sdf.vdb"), mergeFloatGrids(chunks, "skin.sdf.vdb", key));
  logInfo("layers: {} elements from {} chunks", count, chunks.size());
}

void mergeFibres(const ModelDescription& description, const MergeRequest& request,
                 const std::vector<ChunkInput>& chunks, const std::string& key, AtomicOutput& output) {
  const VoxelModel model = mergedVoxelModel(description, request);
  const auto rows = rowsByIndex(model.elementIndices());
  const std::vector<TileBox> owned = splitIntoChunks(model.frame, request.chunks);

  std::vector<FibreMuscle> muscles;
  std::vector<MuscleFibres> fibres;
  for (const ChunkInput& chunk : chunks) {
    const FibresTable table = readChunkTable(chunk, "fibres.h5", readFibresTable);
    if (muscles.empty()) {
      for (const FibresTable::Muscle& muscle : table.muscles) muscles.push_back(muscle.muscle);
      fibres.resize(muscles.size());
    }
    if (table.muscles.size() != muscles.size())
      throw Error(fmt::format("{}: fibres.h5 lists {} muscles, chunk 0 lists {}", chunk.label, table.muscles.size(),
                              muscles.size()));
    const TileBox& box = owned[std::size_t(chunk.spec.index)];
    for (std::size_t m = 0; m < muscles.size(); ++m) {
      const FibresTable::Muscle& chunkMuscle = table.muscles[m];
      if (chunkMuscle.muscle.name != muscles[m].name)
        throw Error(fmt::format("{}: fibres.h5 muscle {} is '{}', chunk 0 has '{}'", chunk.label, m,
                                chunkMuscle.muscle.name, muscles[m].name));
      const MuscleFibres& from = chunkMuscle.fibres;
      MuscleFibres& muscle = fibres[m];
      for (std::size_t r = 0; r < from.element.size(); ++r) {
        const Index3& v = chunkMuscle.elementIndex[r];
        if (!box.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) continue;
        muscle.element.push_back(mergedRow(rows, v, chunk, "element"));
        muscle.weight.push_back(from.weight[r]);
        muscle.direction.push_back(from.direction[r]);
        muscle.source.push_back(from.source[r]);
        muscle.samples.push_back(from.samples[r]);
        muscle.converged.push_back(from.converged[r]);
      }
    }
  }
  // Owned boxes are disjoint, so each element comes once; the chunks' rows only need putting back
  // into ascending element id.
  for (MuscleFibres& muscle : fibres) {
    std::vector<std::size_t> order(muscle.element.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return muscle.element[a] < muscle.element[b]; });
    MuscleFibres sorted;
    for (const std::size_t r : order) {
      sorted.element.push_back(muscle.element[r]);
      sorted.weight.push_back(muscle.weight[r]);
      sorted.direction.push_back(muscle.direction[r]);
      sorted.source.push_back(muscle.source[r]);
      sorted.samples.push_back(muscle.samples[r]);
      sorted.converged.push_back(muscle.converged[r]);
    }
    muscle = std::move(sorted);
  }
  const Provenance provenance{"fibres", kVersion, key, ""};
  writeMuscleFibres(output.add(request.work / "fibres.h5"), model, muscles, fibres, provenance);
  logInfo("fibres: {} muscles from {} chunks", muscles.size(), chunks.size());
}

void mergeBoundary(const ModelDescription& description, const MergeRequest& request,
                   const std::vector<ChunkInput>& chunks, const std::string& key, AtomicOutput& output) {
  const VoxelModel model = mergedVoxelModel(description, request);
  const auto rows = rowsByIndex(model.nodeIndex);
  const std::size_t count = model.nodeIndex.size();
  BoundaryNodes nodes;
  nodes.owned.assign(count, 1);  // every node of the whole model belongs to an owned element
  nodes.kind.resize(count);
  nodes.restriction.resize(count);
  nodes.rigidRegion.resize(count);
  nodes.signedDistance.resize(count);
  nodes.anchor.resize(count);
  nodes.anchorStiffness.resize(count);
  RowCoverage coverage(count);
  for (const ChunkInput& chunk : chunks) {
    const BoundaryTable table = readChunkTable(chunk, "boundary.h5", readBoundaryTable);
    const std::vector<Index3>& index = table.nodeIndex;
    const std::size_t n = index.size();
    const BoundaryNodes& from = table.nodes;
    for (std::size_t r = 0; r < n; ++r) {
      if (!from.owned[r]) continue;
      const std::size_t row = std::size_t(mergedRow(rows, index[r], chunk, "node"));
      if (coverage.claim(row, chunk.spec.index)) {
        nodes.kind[row] = from.kind[r];
        nodes.restriction[row] = from.restriction[r];
        nodes.rigidRegion[row] = from.rigidRegion[r];
        nodes.signedDistance[row] = from.signedDistance[r];
        nodes.anchor[row] = from.anchor[r];
        nodes.anchorStiffness[row] = from.anchorStiffness[r];
      } else if (nodes.kind[row] != from.kind[r] || nodes.restriction[row] != from.restriction[r] ||
                 nodes.rigidRegion[row] != from.rigidRegion[r] || nodes.signedDistance[row] != from.signedDistance[r] ||
                 nodes.anchor[row] != from.anchor[r] || nodes.anchorStiffness[row] != from.anchorStiffness[r]) {
        // Both chunks own an element around this node; the row is a function of the node's index
        // and the inputs, so a difference means the chunks were not computed alike.
        throw Error(fmt::format("{}: node ({}, {}, {}) differs from chunk {}'s row for it", chunk.label, index[r][0],
                                index[r][1], index[r][2], coverage.owner(row)));
      }
    }
  }
  coverage.requireComplete("boundary", "node(s)", model.nodeIndex);
  const Provenance provenance{"boundary", kVersion, key, ""};
  writeBoundaryNodes(output.add(request.work / "boundary.h5"), model, *description.boundary, nodes, provenance);
  for (const std::string& name : slidingGridFiles(*description.boundary))
    writeGridFile(output.add(request.work / name), mergeFloatGrids(chunks, name, key));
  logInfo("boundary: {} nodes from {} chunks", count, chunks.size());
}

}  // namespace

std::vector<std::string> stageOutputFiles(const ModelDescription& model, const std::string& stage) {
  if (stage == "voxelise") return {"elements.h5", "voxels.vdb"};
  if (stage == "layers") return {"materials.h5", "skin.sdf.vdb"};
  if (stage == "fibres") return {"fibres.h5"};
  if (stage == "boundary") {
    std::vector<std::string> files = {"boundary.h5"};
    for (const std::string& grid : slidingGridFiles(*model.boundary)) files.push_back(grid);
    return files;
  }
  if (stage == "bind") return {"binding.h5"};
  if (stage == "assemble") return {"model.h5", "model.xdmf", "model.inp"};
  throw Error(fmt::format("no stage {}", stage));
}

std::vector<std::string> slidingGridFiles(const BoundarySpec& spec) {
  std::vector<std::string> files;
  for (const auto& restriction : spec.restrictions)
    if (restriction.kind == RestrictionKind::Sliding) files.push_back(restriction.surface + ".sdf.vdb");
  return files;
}

std::string stageName(ChunkedStage stage) {
  switch (stage) {
    case ChunkedStage::Voxelise:
      return "voxelise";
    case ChunkedStage::Layers:
      return "layers";
    case ChunkedStage::Fibres:
      return "fibres";
    case ChunkedStage::Boundary:
      return "boundary";
  }
  throw Error("unknown chunked stage");
}

ChunkedStage parseChunkedStage(const std::string& name) {
  for (const ChunkedStage stage : kChunkedStages)
    if (stageName(stage) == name) return stage;
  throw Error(fmt::format("'{}' is not a chunked stage (voxelise, layers, fibres, boundary)", name));
}

bool stageApplies(const ModelDescription& model, ChunkedStage stage) {
  switch (stage) {
    case ChunkedStage::Voxelise:
      return true;
    case ChunkedStage::Layers:
      return model.layers.has_value();
    case ChunkedStage::Fibres:
      return std::any_of(model.volumes.begin(), model.volumes.end(),
                         [](const VolumeSpec& v) { return v.muscle.has_value(); });
    case ChunkedStage::Boundary:
      return model.boundary.has_value();
  }
  throw Error("unknown chunked stage");
}

std::string chunkedStageKey(const ModelDescription& model, ChunkedStage stage, const ChunkSpec& chunk,
                            double fibresTolerance) {
  switch (stage) {
    case ChunkedStage::Voxelise:
      return hashVoxeliseInputs(model, chunk);
    case ChunkedStage::Layers:
      return hashLayersInputs(model, chunk);
    case ChunkedStage::Fibres:
      return hashFibresInputs(model, chunk, fibresTolerance);
    case ChunkedStage::Boundary:
      return hashBoundaryInputs(model, chunk);
  }
  throw Error("unknown chunked stage");
}

void mergeChunks(const ModelDescription& model, ChunkedStage stage, const MergeRequest& request) {
  const std::string name = stageName(stage);
  if (request.chunks < 1)
    throw Error(fmt::format("stage {}: --chunks must be at least 1, not {}", name, request.chunks));
  const std::string key = chunkedStageKey(model, stage, ChunkSpec{}, request.fibresTolerance);
  // The merged outputs are the stage's own in the work folder: an unchunked run of the stage and the
  // merge take the same lock there.
  const StageLock lock(request.work, name);
  removeStaleTemporaries(request.work);
  const StageCache cache(request.work, name, key);
  if (!request.force && cache.upToDate()) {
    logInfo("{}: merged outputs in {} are up to date (inputs unchanged); nothing to do", name, request.work.string());
    return;
  }
  const std::vector<ChunkInput> chunks = chunkInputs(model, stage, request);
  cache.invalidate();
  AtomicOutput output;
  switch (stage) {
    case ChunkedStage::Voxelise:
      mergeVoxelise(chunks, key, output, request.work);
      break;
    case ChunkedStage::Layers:
      mergeLayers(model, request, chunks, key, output);
      break;
    case ChunkedStage::Fibres:
      mergeFibres(model, request, chunks, key, output);
      break;
    case ChunkedStage::Boundary:
      mergeBoundary(model, request, chunks, key, output);
      break;
  }
  output.commit();
  cache.record(stageOutputFiles(model, name));
}

}  // namespace hexflesh
