#include "hexflesh/tables/ElementsTable.h"

#include <fmt/core.h>

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/util/Error.h"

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
  file.close();
}

namespace {

/// `folder`/elements.h5, which must exist; the error tells the user what to run.
std::filesystem::path existingElementsFile(const std::filesystem::path& folder) {
  const std::filesystem::path file = folder / "elements.h5";
  if (!std::filesystem::exists(file))
    throw Error(
        fmt::format("{}: missing; run hexflesh-voxelise with the same --model and --work first", file.string()));
  return file;
}

void requireInputs(const std::filesystem::path& file, const Provenance& provenance, const std::string& voxeliseKey) {
  if (provenance.inputHash != voxeliseKey)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-voxelise again",
                    file.string()));
}

}  // namespace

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

  const std::size_t occupied = file.shape("voxels/index").at(0);
  model.voxels.index = readRows<std::int32_t, 3>(file, "voxels/index", occupied);
  model.voxels.insideSamples = file.read<std::uint32_t>("voxels/inside_samples");
  model.voxels.volumeWeights = file.read<double>("voxels/volume_weights");
  model.voxels.element = file.read<std::int32_t>("voxels/element");
  const std::size_t elements = file.shape("elements/voxel").at(0);
  model.elements.voxel = file.read<std::int32_t>("elements/voxel");
  model.elements.owned = file.read<std::uint8_t>("elements/owned");
  if (tables == VoxelTables::All) {
    model.elements.nodes = readRows<std::int32_t, 8>(file, "elements/nodes", elements);
    const std::size_t nodes = file.shape("nodes/index").at(0);
    model.nodeIndex = readRows<std::int32_t, 3>(file, "nodes/index", nodes);
  }
  if (model.voxels.insideSamples.size() != occupied || model.voxels.element.size() != occupied ||
      model.voxels.volumeWeights.size() != occupied * model.volumeCount() || model.elements.owned.size() != elements)
    throw Error(fmt::format("{}: voxel and element tables disagree in length", path.string()));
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

std::vector<std::int32_t> readCurrentElementIndex(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                                  GridFrame& frame) {
  const TableFile file(existingElementsFile(folder), TableFile::Mode::Read);
  requireTableFormat(file, kElementsFormat);
  requireInputs(file.path(), readProvenance(file), voxeliseKey);
  frame = readGridFrame(file, "grid");
  std::vector<std::uint64_t> shape;
  std::vector<std::int32_t> index = file.read<std::int32_t>("elements/index", &shape);
  if (shape.size() != 2 || shape[1] != 3)
    throw Error(fmt::format("{}: 'elements/index' should be E x 3", file.path().string()));
  return index;
}

}  // namespace hexflesh
