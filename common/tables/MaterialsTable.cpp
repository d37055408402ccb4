#include "hexflesh/tables/MaterialsTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

void writeLayerMaterials(const std::filesystem::path& path, const VoxelModel& model, const LayerMaterialSetup& setup,
                         const LayerMaterials& materials, const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  writeTableFormat(file, kMaterialsFormat);
  writeProvenance(file, provenance);
  writeGridFrame(file, "grid", model.frame);

  const std::uint64_t m = setup.materials.size();
  std::vector<std::string> names;
  std::vector<double> e, nu, rho, mu, kappa;
  for (const auto& material : setup.materials) {
    names.push_back(material.name);
    e.push_back(material.youngsModulus);
    nu.push_back(material.poissonRatio);
    rho.push_back(material.density);
    mu.push_back(material.shearModulus());
    kappa.push_back(material.bulkModulus());
  }
  file.writeStrings("materials/names", names);
  file.write("materials/youngs_modulus", e, {m});
  file.write("materials/poisson_ratio", nu, {m});
  file.write("materials/density", rho, {m});
  file.write("materials/shear_modulus", mu, {m});
  file.write("materials/bulk_modulus", kappa, {m});

  std::vector<std::string> layerNames;
  std::vector<std::int32_t> layerMaterial;
  std::vector<double> start, thickness;
  for (const auto& layer : setup.layers) {
    layerNames.push_back(layer.name);
    layerMaterial.push_back(layer.material);
    start.push_back(layer.startDepth);
    thickness.push_back(layer.endDepth - layer.startDepth);
  }
  file.createGroup("layers");
  file.writeStrings("layers/names", layerNames);
  file.write("layers/material", layerMaterial, {layerMaterial.size()});
  file.write("layers/start_depth", start, {start.size()});
  file.write("layers/thickness", thickness, {thickness.size()});
  file.setAttribute("layers", "carrier_volume", model.volumeNames.at(std::size_t(setup.carrier)));
  file.setAttribute(
      "layers", "epidermis_material",
      setup.epidermisMaterial >= 0 ? setup.materials[std::size_t(setup.epidermisMaterial)].name : std::string());
  file.setAttribute("layers", "epidermis_thickness", setup.epidermisThickness);

  const std::uint64_t count = model.elements.voxel.size();
  std::vector<std::int32_t> index;
  index.reserve(count * 3);
  for (const auto& v : model.elementIndices()) index.insert(index.end(), v.begin(), v.end());
  std::vector<std::uint8_t> type;
  type.reserve(count);
  for (const EpidermisType t : materials.epidermisType) type.push_back(static_cast<std::uint8_t>(t));
  file.write("elements/index", index, {count, 3});
  file.write("elements/owned", model.elements.owned, {count});
  file.write("elements/material_weights", materials.weights, {count, m}, count > 0 && m > 0);
  file.write("elements/shear_modulus", materials.shearModulus, {count});
  file.write("elements/bulk_modulus", materials.bulkModulus, {count});
  file.write("elements/density", materials.density, {count});
  file.write("elements/youngs_modulus", materials.youngsModulus, {count});
  file.write("elements/poisson_ratio", materials.poissonRatio, {count});
  file.write("elements/epidermis_type", type, {count});
  file.close();
}

MaterialsTable readMaterialsTable(const TableFile& file) {
  requireTableFormat(file, kMaterialsFormat);
  MaterialsTable table;
  table.materialNames = file.readStrings("materials/names");
  const std::size_t m = table.materialNames.size();
  table.materialShearModulus = readColumn<double>(file, "materials/shear_modulus", m);
  table.materialBulkModulus = readColumn<double>(file, "materials/bulk_modulus", m);
  table.materialDensity = readColumn<double>(file, "materials/density", m);
  table.layerNames = file.readStrings("layers/names");
  table.layerMaterial = readColumn<std::int32_t>(file, "layers/material", table.layerNames.size());
  for (const std::int32_t column : table.layerMaterial)
    if (column < 0 || std::size_t(column) >= m)
      throw Error(fmt::format("{}: layers/material names column {} of {}", file.path().string(), column, m));
  table.carrierVolume = file.stringAttribute("layers", "carrier_volume");
  table.epidermisMaterial = file.stringAttribute("layers", "epidermis_material");
  table.elementIndex = readIndexRows(file, "elements/index");
  const std::size_t count = table.elementIndex.size();
  table.owned = readColumn<std::uint8_t>(file, "elements/owned", count);
  LayerMaterials& elements = table.elements;
  std::vector<std::uint64_t> shape;
  elements.weights = file.read<double>("elements/material_weights", &shape);
  if (elements.weights.size() != count * m || (count > 0 && m > 0 && (shape.size() != 2 || shape[0] != count)))
    throw Error(fmt::format("{}: 'elements/material_weights' should be {} x {}", file.path().string(), count, m));
  elements.shearModulus = readColumn<double>(file, "elements/shear_modulus", count);
  elements.bulkModulus = readColumn<double>(file, "elements/bulk_modulus", count);
  elements.density = readColumn<double>(file, "elements/density", count);
  elements.youngsModulus = readColumn<double>(file, "elements/youngs_modulus", count);
  elements.poissonRatio = readColumn<double>(file, "elements/poisson_ratio", count);
  const auto types = readColumn<std::uint8_t>(file, "elements/epidermis_type", count);
  elements.epidermisType.reserve(count);
  for (std::size_t e = 0; e < count; ++e) {
    const auto type = static_cast<EpidermisType>(types[e]);
    if (type != EpidermisType::None && type != EpidermisType::Intersected && type != EpidermisType::Adjacent)
      throw Error(fmt::format("{}: 'elements/epidermis_type' row {} is {}, not 0, 1 or 3", file.path().string(), e,
                              int(types[e])));
    elements.epidermisType.push_back(type);
  }
  return table;
}

MaterialsTable readCurrentMaterials(const std::filesystem::path& folder, const std::string& layersKey,
                                    const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, kMaterialsFormat, layersKey);
  requireSameFrame(file, elements.frame);
  MaterialsTable table = readMaterialsTable(file);
  requireSameIndices(file, "elements/index", table.elementIndex, elements.elementIndices(), "element");
  return table;
}

}  // namespace hexflesh
