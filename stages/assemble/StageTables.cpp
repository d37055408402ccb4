#include "hexflesh/assemble/StageTables.h"

#include <fmt/core.h>

#include <cmath>

#include "hexflesh/util/Error.h"
#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/Provenance.h"

namespace hexflesh {
namespace {

template <typename T, std::size_t K>
std::vector<std::array<T, K>> readRows(const TableFile& file, const std::string& name, std::size_t rows) {
  std::vector<std::uint64_t> shape;
  const std::vector<T> flat = file.read<T>(name, &shape);
  if (shape.size() != 2 || shape[0] != rows || shape[1] != K)
    throw Error(fmt::format("{}: '{}' should be {} x {}", file.path().string(), name, rows, K));
  std::vector<std::array<T, K>> out(rows);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t k = 0; k < K; ++k) out[r][k] = flat[r * K + k];
  return out;
}

template <typename T>
std::vector<T> readColumn(const TableFile& file, const std::string& name, std::size_t rows) {
  std::vector<std::uint64_t> shape;
  std::vector<T> values = file.read<T>(name, &shape);
  if (shape.size() != 1 || values.size() != rows)
    throw Error(fmt::format("{}: '{}' should hold {} values", file.path().string(), name, rows));
  return values;
}

/// Requires that `name` (rows × 3 grid indices) lists `expected` row by row.
void requireSameIndices(const TableFile& file, const std::string& name,
                        const std::vector<std::array<std::int32_t, 3>>& expected, const char* what) {
  const auto rows = readRows<std::int32_t, 3>(file, name, expected.size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (rows[r] != expected[r])
      throw Error(
          fmt::format("{}: '{}' row {} is ({}, {}, {}) but elements.h5 has {} ({}, {}, {}) there; the tables "
                      "are of different runs",
                      file.path().string(), name, r, rows[r][0], rows[r][1], rows[r][2], what, expected[r][0],
                      expected[r][1], expected[r][2]));
}

std::vector<std::array<std::int32_t, 3>> elementIndices(const VoxelModel& elements) {
  std::vector<std::array<std::int32_t, 3>> index;
  index.reserve(elements.elements.voxel.size());
  for (const std::int32_t row : elements.elements.voxel) index.push_back(elements.voxels.index[std::size_t(row)]);
  return index;
}

}  // namespace

TableFile openCurrentTable(const std::filesystem::path& folder, const std::string& name, const std::string& format,
                           const std::string& stage, const std::string& key) {
  const std::filesystem::path path = folder / name;
  if (!std::filesystem::exists(path))
    throw Error(
        fmt::format("{}: missing; run hexflesh-{} with the same --model and --work first", path.string(), stage));
  TableFile file(path, TableFile::Mode::Read);
  if (!file.hasAttribute("/", "format") || file.stringAttribute("/", "format") != format)
    throw Error(fmt::format("{}: not a {} table (root attribute 'format' is not '{}')", path.string(), stage, format));
  if (file.intAttribute("/", "format_version").at(0) != 1)
    throw Error(
        fmt::format("{}: format version {} is not 1", path.string(), file.intAttribute("/", "format_version").at(0)));
  const Provenance provenance = readProvenance(file);
  if (!provenance.chunk.empty())
    throw Error(fmt::format("{}: made for chunk {} only; assemble reads whole-model tables (merge the chunks first)",
                            path.string(), provenance.chunk));
  if (provenance.inputHash != key)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-{} again",
                    path.string(), stage));
  return file;
}

void requireSameFrame(const TableFile& file, const GridFrame& frame) {
  const GridFrame own = readGridFrame(file, "grid");
  if (own.origin != frame.origin || own.voxelSize != frame.voxelSize || own.voxels != frame.voxels ||
      own.samplesPerAxis != frame.samplesPerAxis)
    throw Error(fmt::format("{}: its grid frame differs from elements.h5's", file.path().string()));
}

MaterialTable readCurrentMaterials(const std::filesystem::path& folder, const std::string& layersKey,
                                   const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, "materials.h5", "hexflesh-materials", "layers", layersKey);
  requireSameFrame(file, elements.frame);
  const std::size_t count = elements.elements.voxel.size();
  MaterialTable table;
  table.names = file.readStrings("materials/names");
  const std::size_t m = table.names.size();
  table.shearModulus = readColumn<double>(file, "materials/shear_modulus", m);
  table.bulkModulus = readColumn<double>(file, "materials/bulk_modulus", m);
  table.density = readColumn<double>(file, "materials/density", m);
  table.layerNames = file.readStrings("layers/names");
  table.layerMaterial = readColumn<std::int32_t>(file, "layers/material", table.layerNames.size());
  for (const std::int32_t column : table.layerMaterial)
    if (column < 0 || std::size_t(column) >= m)
      throw Error(fmt::format("{}: layers/material names column {} of {}", file.path().string(), column, m));
  requireSameIndices(file, "elements/index", elementIndices(elements), "element");
  std::vector<std::uint64_t> shape;
  table.weights = file.read<double>("elements/material_weights", &shape);
  if (shape.size() != 2 || shape[0] != count || shape[1] != m)
    throw Error(fmt::format("{}: 'elements/material_weights' should be {} x {}", file.path().string(), count, m));
  table.elementMu = readColumn<double>(file, "elements/shear_modulus", count);
  table.elementKappa = readColumn<double>(file, "elements/bulk_modulus", count);
  table.elementDensity = readColumn<double>(file, "elements/density", count);
  table.epidermisType = readColumn<std::uint8_t>(file, "elements/epidermis_type", count);
  return table;
}

FibreTable readCurrentFibres(const std::filesystem::path& folder, const std::string& fibresKey,
                             const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, "fibres.h5", "hexflesh-fibres", "fibres", fibresKey);
  requireSameFrame(file, elements.frame);
  const std::size_t count = elements.elements.voxel.size();
  const auto names = file.readStrings("muscles/names");
  const auto stresses = readColumn<double>(file, "muscles/max_active_stress", names.size());
  FibreTable table;
  for (std::size_t m = 0; m < names.size(); ++m) {
    FibreTable::Muscle muscle;
    muscle.name = names[m];
    muscle.maxActiveStress = stresses[m];
    const std::string group = "muscles/" + names[m];
    muscle.element = file.read<std::int32_t>(group + "/element");
    const std::size_t k = muscle.element.size();
    muscle.weight = readColumn<double>(file, group + "/weight", k);
    muscle.direction = readRows<double, 3>(file, group + "/direction", k);
    muscle.source = readColumn<std::uint8_t>(file, group + "/source", k);
    const auto index = readRows<std::int32_t, 3>(file, group + "/element_index", k);
    for (std::size_t r = 0; r < k; ++r) {
      const std::int32_t e = muscle.element[r];
      if (e < 0 || std::size_t(e) >= count || (r > 0 && e <= muscle.element[r - 1]))
        throw Error(fmt::format("{}: '{}/element' row {} is {}: element ids must ascend within 0..{}",
                                file.path().string(), group, r, e, count - 1));
      if (index[r] != elements.voxels.index[std::size_t(elements.elements.voxel[std::size_t(e)])])
        throw Error(fmt::format("{}: '{}/element_index' row {} is not the grid index of element {} in elements.h5",
                                file.path().string(), group, r, e));
    }
    table.muscles.push_back(std::move(muscle));
  }
  return table;
}

BoundaryTable readCurrentBoundary(const std::filesystem::path& folder, const std::string& boundaryKey,
                                  const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, "boundary.h5", "hexflesh-boundary", "boundary", boundaryKey);
  requireSameFrame(file, elements.frame);
  const std::size_t nodes = elements.nodeIndex.size();
  BoundaryTable table;
  table.restrictionNames = file.readStrings("restrictions/names");
  const std::size_t r = table.restrictionNames.size();
  table.restrictionKind = readColumn<std::uint8_t>(file, "restrictions/kind", r);
  table.rigidRegionNames = file.readStrings("rigid_regions/names");
  requireSameIndices(file, "nodes/index", elements.nodeIndex, "node");
  table.nodeKind = readColumn<std::uint8_t>(file, "nodes/kind", nodes);
  table.nodeRestriction = readColumn<std::int32_t>(file, "nodes/restriction", nodes);
  table.nodeRigidRegion = readColumn<std::int32_t>(file, "nodes/rigid_region", nodes);
  table.signedDistance = readColumn<double>(file, "nodes/signed_distance", nodes);
  const auto fail = [&](std::size_t n, const std::string& what) {
    throw Error(fmt::format("{}: node {}: {}", file.path().string(), n, what));
  };
  for (std::size_t n = 0; n < nodes; ++n) {
    const std::uint8_t kind = table.nodeKind[n];
    const std::int32_t restriction = table.nodeRestriction[n], region = table.nodeRigidRegion[n];
    if (kind > 2) fail(n, fmt::format("nodes/kind is {}, not 0, 1 or 2", int(kind)));
    if (restriction < -1 || restriction >= std::int32_t(r))
      fail(n, fmt::format("nodes/restriction is {}", restriction));
    if (region < -1 || region >= std::int32_t(table.rigidRegionNames.size()))
      fail(n, fmt::format("nodes/rigid_region is {}", region));
    if (kind == 2 && (restriction < 0 || table.restrictionKind[std::size_t(restriction)] != 2))
      fail(n, "sliding, but its restriction is not a sliding surface");
    if (kind == 2 && !std::isfinite(table.signedDistance[n])) fail(n, "nodes/signed_distance is not finite");
    if (kind == 1 && region < 0 && (restriction < 0 || table.restrictionKind[std::size_t(restriction)] != 1))
      fail(n, "rigid, but neither a rigid region nor a rigid surface holds it");
  }
  return table;
}

}  // namespace hexflesh
