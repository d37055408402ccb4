#include "hexflesh/tables/ElementsTable.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"
#include "hexflesh/voxel/TileNumbering.h"

namespace hexflesh {
namespace {

/// Writes rows of N values as a #rows × N table, straight from the rows' contiguous storage.
template <typename T, std::size_t N>
void writeRows(TableFile& file, const std::string& name, const std::vector<std::array<T, N>>& rows) {
  static_assert(sizeof(std::array<T, N>) == N * sizeof(T), "rows are contiguous");
  file.write(name, rows.empty() ? nullptr : rows.front().data(), rows.size() * N, {rows.size(), N});
}

std::vector<std::int64_t> boxAttribute(const std::array<std::int32_t, 3>& corner) {
  return {corner[0], corner[1], corner[2]};
}

std::array<std::int32_t, 3> boxCorner(const TableFile& file, const char* name) {
  const auto values = file.intAttribute("grid", name);
  if (values.size() != 3)
    throw Error(fmt::format("{}: grid attribute '{}' must hold 3 values", file.path().string(), name));
  return {std::int32_t(values[0]), std::int32_t(values[1]), std::int32_t(values[2])};
}

}  // namespace

void writeVoxelModel(const std::filesystem::path& path, const VoxelModel& model, const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  writeTableFormat(file, kElementsFormat);
  writeProvenance(file, provenance);
  writeGridFrame(file, "grid", model.frame);
  file.setAttribute("grid", "min_inside_fraction", model.minInsideFraction);
  file.setAttribute("grid", "box_lo", boxAttribute(model.box.lo));
  file.setAttribute("grid", "box_hi", boxAttribute(model.box.hi));
  file.setAttribute("grid", "owned_lo", boxAttribute(model.owned.lo));
  file.setAttribute("grid", "owned_hi", boxAttribute(model.owned.hi));
  file.writeStrings("volumes/names", model.volumeNames);
  file.write("volumes/by_winding", model.volumeByWinding, {model.volumeCount()});

  const std::uint64_t occupied = model.voxels.index.size(), volumes = model.volumeCount();
  writeRows(file, "voxels/index", model.voxels.index);
  file.write("voxels/inside_samples", model.voxels.insideSamples, {occupied});
  file.write("voxels/volume_weights", model.voxels.volumeWeights, {occupied, volumes});
  file.write("voxels/element", model.voxels.element, {occupied});

  // Per-element fractions and weights are the rows of /voxels that /elements/voxel points to; only
  // the grid indices are repeated, since nearly every reader wants them.
  const std::uint64_t elements = model.elements.voxel.size();
  std::vector<std::array<std::int32_t, 3>> index;
  index.reserve(elements);
  for (std::int32_t row : model.elements.voxel) index.push_back(model.voxels.index[row]);
  file.write("elements/voxel", model.elements.voxel, {elements});
  writeRows(file, "elements/index", index);
  writeRows(file, "elements/nodes", model.elements.nodes);
  file.write("elements/owned", model.elements.owned, {elements});
  writeRows(file, "nodes/index", model.nodeIndex);
  // What each owned tile holds, so that chunks can number their rows as the whole grid would
  // (TileNumbering) without reading each other's tables.
  const TileCounts counts = countOwnedTiles(model);
  const auto extent = [](const TileBox& box) {
    return std::vector<std::uint64_t>{std::uint64_t(box.hi[0] - box.lo[0]), std::uint64_t(box.hi[1] - box.lo[1]),
                                      std::uint64_t(box.hi[2] - box.lo[2])};
  };
  file.write("tiles/elements", counts.elements, extent(counts.elementTiles));
  file.write("tiles/nodes", counts.nodes, extent(counts.nodeTiles));
  file.close();
}

namespace {

/// `folder`/elements.h5, which must exist; the error tells the user what to run.
std::filesystem::path existingElementsFile(const std::filesystem::path& folder) {
  const std::filesystem::path file = folder / "elements.h5";
  if (!std::filesystem::exists(file))
    throw Error(
        fmt::format("{}: missing; run hexflesh-voxelise with the same --model and --work first", file.string()));
  requireRecordedOutput(file, kElementsFormat.stage);
  return file;
}

void requireInputs(const std::filesystem::path& file, const Provenance& provenance, const std::string& voxeliseKey) {
  if (provenance.inputHash != voxeliseKey)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-voxelise again",
                    file.string()));
}

/// `/elements/index`, which must be `elements` × 3, flat.
std::vector<std::int32_t> readElementIndexRows(const TableFile& file, std::size_t elements) {
  std::vector<std::uint64_t> shape;
  std::vector<std::int32_t> index = file.read<std::int32_t>("elements/index", &shape);
  if (shape.size() != 2 || shape[0] != elements || shape[1] != 3)
    throw Error(fmt::format("{}: 'elements/index' should be {} x 3", file.path().string(), elements));
  return index;
}

/// The rows of a #rows × ... dataset, which must have at least one dimension.
std::size_t rowCount(const TableFile& file, const std::string& name) {
  const std::vector<std::uint64_t> shape = file.shape(name);
  if (shape.empty()) throw Error(fmt::format("{}: '{}' should be a table, not a scalar", file.path().string(), name));
  return shape[0];
}

}  // namespace

void validateVoxelModel(const VoxelModel& model, const std::filesystem::path& path, VoxelTables tables) {
  const auto fail = [&](const std::string& dataset, const std::string& what) {
    throw Error(
        fmt::format("{}: '{}' {}; the table is damaged or was not written by hexflesh-voxelise: run "
                    "hexflesh-voxelise again (--force)",
                    path.string(), dataset, what));
  };
  const GridFrame& frame = model.frame;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(frame.origin[a]) || !(frame.voxelSize[a] > 0) || !std::isfinite(frame.voxelSize[a]))
      fail("grid", "has a frame whose origin or voxel size is not a finite positive length");
    if (frame.voxels[a] < 1) fail("grid", fmt::format("has {} voxels along axis {}", frame.voxels[a], a));
  }
  for (const std::uint8_t byWinding : model.volumeByWinding)
    if (byWinding > 1)
      fail("volumes/by_winding", fmt::format("holds {}, neither 0 (parity) nor 1 (winding)", byWinding));
  if (frame.samplesPerAxis < 1 || frame.samplesPerAxis > kMaxSamplesPerAxis)
    fail("grid", fmt::format("has {} samples per axis", frame.samplesPerAxis));
  if (!(model.minInsideFraction >= 0 && model.minInsideFraction < 1))
    fail("grid", "has a min_inside_fraction outside [0, 1)");
  const std::array<std::int32_t, 3> tiles = frame.tileCounts();
  for (int a = 0; a < 3; ++a) {
    if (model.box.lo[a] < 0 || model.box.lo[a] > model.box.hi[a] || model.box.hi[a] > tiles[a])
      fail("grid", fmt::format("has a tile box outside the grid's {} x {} x {} tiles", tiles[0], tiles[1], tiles[2]));
    if (model.owned.lo[a] < model.box.lo[a] || model.owned.lo[a] > model.owned.hi[a] ||
        model.owned.hi[a] > model.box.hi[a])
      fail("grid", "has an owned box outside its tile box");
  }

  const std::size_t occupied = model.voxels.index.size(), elements = model.elements.voxel.size();
  const std::uint32_t samples =
      static_cast<std::uint32_t>(frame.samplesPerAxis * frame.samplesPerAxis * frame.samplesPerAxis);
  std::uint64_t previous = 0;
  for (std::size_t o = 0; o < occupied; ++o) {
    const auto& v = model.voxels.index[o];
    for (int a = 0; a < 3; ++a)
      if (v[a] < model.box.firstVoxel(a) || v[a] >= model.box.endVoxel(a, frame))
        fail("voxels/index",
             fmt::format("row {} is voxel ({}, {}, {}), outside the table's tile box", o, v[0], v[1], v[2]));
    const std::uint64_t key = tileOrderKey(tiles, v[0], v[1], v[2]);
    if (o > 0 && key <= previous)
      fail("voxels/index", fmt::format("row {} is not in tile order after row {}", o, o - 1));
    previous = key;
    if (model.voxels.insideSamples[o] > samples)
      fail("voxels/inside_samples",
           fmt::format("row {} counts {} of {} samples", o, model.voxels.insideSamples[o], samples));
    const std::int32_t element = model.voxels.element[o];
    if (element < -1 || element >= std::int64_t(elements))
      fail("voxels/element", fmt::format("row {} names element {} of {}", o, element, elements));
  }
  for (std::size_t w = 0; w < model.voxels.volumeWeights.size(); ++w) {
    const double weight = model.voxels.volumeWeights[w];
    if (!(weight >= 0 && weight <= 1))
      fail("voxels/volume_weights",
           fmt::format("row {} holds {}, not a weight in [0, 1]", w / model.volumeCount(), weight));
  }
  for (std::size_t e = 0; e < elements; ++e) {
    const std::int32_t row = model.elements.voxel[e];
    if (row < 0 || std::size_t(row) >= occupied)
      fail("elements/voxel", fmt::format("row {} names voxel row {} of {}", e, row, occupied));
    if (model.voxels.element[std::size_t(row)] != std::int32_t(e))
      fail("voxels/element", fmt::format("row {} names element {}, but element {} is that voxel's", row,
                                         model.voxels.element[std::size_t(row)], e));
    if (model.elements.owned[e] > 1)
      fail("elements/owned", fmt::format("row {} is {}, not 0 or 1", e, model.elements.owned[e]));
  }
  if (tables == VoxelTables::WithoutNodes) return;
  const std::size_t nodes = model.nodeIndex.size();
  for (std::size_t n = 0; n < nodes; ++n)
    for (int a = 0; a < 3; ++a)
      if (model.nodeIndex[n][a] < 0 || model.nodeIndex[n][a] > frame.voxels[a])
        fail("nodes/index", fmt::format("row {} lies outside the grid's node lattice", n));
  for (std::size_t e = 0; e < elements; ++e) {
    const auto& v = model.voxels.index[std::size_t(model.elements.voxel[e])];
    for (int c = 0; c < 8; ++c) {
      const std::int32_t node = model.elements.nodes[e][c];
      if (node < 0 || std::size_t(node) >= nodes)
        fail("elements/nodes", fmt::format("row {} names node {} of {}", e, node, nodes));
      for (int a = 0; a < 3; ++a)
        if (model.nodeIndex[std::size_t(node)][a] != v[a] + kHexCorners[c][a])
          fail("elements/nodes",
               fmt::format("row {} corner {} is node {}, which is not that corner of voxel ({}, {}, {})", e, c, node,
                           v[0], v[1], v[2]));
    }
  }
}

VoxelModel readVoxelModel(const std::filesystem::path& path, Provenance* provenance, VoxelTables tables) {
  const TableFile file(path, TableFile::Mode::Read);
  requireTableFormat(file, kElementsFormat);
  if (provenance) *provenance = readProvenance(file);
  VoxelModel model;
  model.frame = readGridFrame(file, "grid");
  model.minInsideFraction = file.doubleAttribute("grid", "min_inside_fraction").at(0);
  model.box = {boxCorner(file, "box_lo"), boxCorner(file, "box_hi")};
  model.owned = {boxCorner(file, "owned_lo"), boxCorner(file, "owned_hi")};
  model.volumeNames = file.readStrings("volumes/names");
  model.volumeByWinding = readColumn<std::uint8_t>(file, "volumes/by_winding", model.volumeCount());

  const std::size_t occupied = rowCount(file, "voxels/index");
  model.voxels.index = readRows<std::int32_t, 3>(file, "voxels/index", occupied);
  model.voxels.insideSamples = readColumn<std::uint32_t>(file, "voxels/inside_samples", occupied);
  if (tables != VoxelTables::WithoutVolumeWeights)
    model.voxels.volumeWeights = file.read<double>("voxels/volume_weights");
  model.voxels.element = readColumn<std::int32_t>(file, "voxels/element", occupied);
  const std::size_t elements = rowCount(file, "elements/voxel");
  model.elements.voxel = readColumn<std::int32_t>(file, "elements/voxel", elements);
  model.elements.owned = readColumn<std::uint8_t>(file, "elements/owned", elements);
  if (tables != VoxelTables::WithoutVolumeWeights &&
      model.voxels.volumeWeights.size() != occupied * model.volumeCount())
    throw Error(fmt::format("{}: 'voxels/volume_weights' should hold {} x {} weights", path.string(), occupied,
                            model.volumeCount()));
  if (tables != VoxelTables::WithoutNodes) {
    model.elements.nodes = readRows<std::int32_t, 8>(file, "elements/nodes", elements);
    model.nodeIndex = readRows<std::int32_t, 3>(file, "nodes/index", rowCount(file, "nodes/index"));
  }
  validateVoxelModel(model, path, tables);
  // elements/index repeats the voxels' grid indices for the readers that take nothing else
  // (readCurrentElementIndex); it must repeat them exactly.
  const std::vector<std::int32_t> index = readElementIndexRows(file, elements);
  for (std::size_t e = 0; e < elements; ++e)
    for (int a = 0; a < 3; ++a)
      if (index[3 * e + std::size_t(a)] != model.voxels.index[std::size_t(model.elements.voxel[e])][a])
        throw Error(
            fmt::format("{}: 'elements/index' row {} is not the grid index of the element's voxel; the table "
                        "is damaged: run hexflesh-voxelise again (--force)",
                        path.string(), e));
  return model;
}

VoxelModel readCurrentVoxelModel(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                 VoxelTables tables) {
  const std::filesystem::path file = existingElementsFile(folder);
  Provenance provenance;
  VoxelModel model = readVoxelModel(file, &provenance, tables);
  requireInputs(file, provenance, voxeliseKey);
  return model;
}

TileCounts readCurrentTileCounts(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                 GridFrame& frame) {
  const TableFile file(existingElementsFile(folder), TableFile::Mode::Read);
  requireTableFormat(file, kElementsFormat);
  requireInputs(file.path(), readProvenance(file), voxeliseKey);
  frame = readGridFrame(file, "grid");
  TileCounts counts;
  counts.elementTiles = TileBox{boxCorner(file, "owned_lo"), boxCorner(file, "owned_hi")};
  counts.nodeTiles = ownedNodeTiles(frame, counts.elementTiles);
  const TileBox grid = wholeGrid(frame);
  for (int a = 0; a < 3; ++a)
    if (counts.elementTiles.lo[a] < grid.lo[a] || counts.elementTiles.hi[a] > grid.hi[a] || counts.elementTiles.empty())
      throw Error(
          fmt::format("{}: its owned box lies outside the grid's tiles; the table is damaged: run "
                      "hexflesh-voxelise again (--force)",
                      file.path().string()));
  const auto readCounts = [&](const char* name, const TileBox& box) {
    std::vector<std::uint64_t> shape;
    std::vector<std::int32_t> values = file.read<std::int32_t>(name, &shape);
    const std::vector<std::uint64_t> expected{std::uint64_t(box.hi[0] - box.lo[0]),
                                              std::uint64_t(box.hi[1] - box.lo[1]),
                                              std::uint64_t(box.hi[2] - box.lo[2])};
    if (shape != expected || std::any_of(values.begin(), values.end(),
                                         [](std::int32_t v) { return v < 0 || v > kTileSize * kTileSize * kTileSize; }))
      throw Error(
          fmt::format("{}: '{}' should hold a count in [0, 512] for each of the {} x {} x {} owned tiles; the "
                      "table is damaged: run hexflesh-voxelise again (--force)",
                      file.path().string(), name, expected[0], expected[1], expected[2]));
    return values;
  };
  counts.elements = readCounts("tiles/elements", counts.elementTiles);
  counts.nodes = readCounts("tiles/nodes", counts.nodeTiles);
  return counts;
}

std::vector<std::int32_t> readCurrentElementIndex(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                                  GridFrame& frame) {
  const TableFile file(existingElementsFile(folder), TableFile::Mode::Read);
  requireTableFormat(file, kElementsFormat);
  requireInputs(file.path(), readProvenance(file), voxeliseKey);
  frame = readGridFrame(file, "grid");
  std::vector<std::int32_t> index = readElementIndexRows(file, rowCount(file, "elements/index"));
  // What the other readers check of the whole table (validateVoxelModel), for the part read here:
  // every element inside the grid, in tile order.
  const std::array<std::int32_t, 3> tiles = frame.tileCounts();
  std::uint64_t previous = 0;
  for (std::size_t e = 0; 3 * e < index.size(); ++e) {
    for (int a = 0; a < 3; ++a)
      if (index[3 * e + std::size_t(a)] < 0 || index[3 * e + std::size_t(a)] >= frame.voxels[a])
        throw Error(
            fmt::format("{}: 'elements/index' row {} lies outside the grid; the table is damaged: run "
                        "hexflesh-voxelise again (--force)",
                        file.path().string(), e));
    const std::uint64_t key = tileOrderKey(tiles, index[3 * e], index[3 * e + 1], index[3 * e + 2]);
    if (e > 0 && key <= previous)
      throw Error(
          fmt::format("{}: 'elements/index' row {} is not in tile order; the table is damaged: run "
                      "hexflesh-voxelise again (--force)",
                      file.path().string(), e));
    previous = key;
  }
  return index;
}

}  // namespace hexflesh
