#include "hexflesh/report/ReportInputs.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <regex>
#include <sstream>

#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh::report {
namespace {

namespace fs = std::filesystem;

void requireFile(const fs::path& path, const char* stage) {
  if (!fs::is_regular_file(path))
    throw Error(fmt::format("{}: missing; run {} first (pipelines/hexflesh run MODEL.yaml does every stage)",
                            path.string(), stage));
}

/// The table's root `input_hash` must be the key model.h5 records for the stage that wrote it.
void requireSameInputs(const TableFile& table, const TableFile& model, const char* modelAttribute, const char* stage) {
  const std::string expected = model.stringAttribute("/", modelAttribute);
  const std::string found = readProvenance(table).inputHash;
  if (found != expected)
    throw Error(
        fmt::format("{}: made from other inputs than {} (input_hash {}, model.h5 records {}); run {} and "
                    "hexflesh-assemble again",
                    table.path().string(), model.path().string(), found, expected, stage));
}

std::string modificationDate(const fs::path& path) {
  // file_time_type has no portable conversion to time_t in C++17; shift by the two clocks' now().
  const auto written = fs::last_write_time(path);
  const auto system = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      written - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
  const std::time_t seconds = std::chrono::system_clock::to_time_t(system);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[16];
  std::strftime(text, sizeof(text), "%Y-%m-%d", &utc);
  return text;
}

ElementCategories materialCategories(const std::vector<std::string>& names, const std::vector<std::int32_t>& dominant) {
  // Only the materials some element is made of, in the file's column order.
  std::vector<std::int32_t> column(names.size(), -1);
  for (std::int32_t m : dominant) column.at(m) = 0;
  ElementCategories categories;
  for (std::size_t m = 0; m < names.size(); ++m)
    if (column[m] == 0) {
      column[m] = static_cast<std::int32_t>(categories.names.size());
      categories.names.push_back(names[m]);
      categories.colourKeys.push_back(names[m]);
    }
  categories.ofElement.reserve(dominant.size());
  for (std::int32_t m : dominant) categories.ofElement.push_back(column[m]);
  return categories;
}

std::optional<SimulationFrames> readSimulation(const fs::path& work, const fs::path& modelPath,
                                               const solver::SolverModel& model) {
  const fs::path path = work / "sim" / "sim.h5";
  if (!fs::exists(path)) return std::nullopt;
  requireRecordedOutput(path, "simulate");
  const TableFile sim(path, TableFile::Mode::Read);
  if (!sim.hasAttribute("/", "format") || sim.stringAttribute("/", "format") != "hexflesh-sim")
    throw Error(
        fmt::format("{}: not a hexflesh-simulate output (root attribute format is not 'hexflesh-sim')", path.string()));
  const std::string modelHash = hashFile(modelPath);
  if (sim.stringAttribute("/", "modelFileHash") != modelHash)
    throw Error(fmt::format("{}: simulates another model than {} (modelFileHash differs); run hexflesh-simulate again",
                            path.string(), modelPath.string()));
  SimulationFrames frames;
  std::vector<std::uint64_t> shape;
  std::vector<float> displacement = sim.read<float>("frames/displacement", &shape);
  const std::size_t n = model.nodeCount(), e = model.elementCount();
  if (shape.size() != 3 || shape[0] == 0 || shape[1] != n || shape[2] != 3)
    throw Error(fmt::format("{}: frames/displacement is not frames × {} × 3", path.string(), n));
  std::vector<std::uint64_t> stressShape;
  std::vector<float> vonMises = sim.read<float>("frames/vonMises", &stressShape);
  if (stressShape.size() != 2 || stressShape[0] != shape[0] || stressShape[1] != e)
    throw Error(fmt::format("{}: frames/vonMises is not {} × {}", path.string(), shape[0], e));
  std::vector<double> time = sim.read<double>("frames/time");
  if (time.size() != shape[0]) throw Error(fmt::format("{}: frames/time has not {} rows", path.string(), shape[0]));
  frames.frames = static_cast<std::int64_t>(shape[0]);
  frames.firstTime = time.front();
  frames.lastTime = time.back();
  frames.times = std::move(time);
  frames.displacement = std::move(displacement);
  frames.vonMises = std::move(vonMises);
  frames.timeStep = sim.doubleAttribute("/", "timeStep").at(0);
  frames.criticalTimeStep = sim.doubleAttribute("/", "criticalTimeStep").at(0);
  frames.steps = static_cast<std::int64_t>(sim.doubleAttribute("/", "steps").at(0));
  frames.backend = sim.stringAttribute("/", "backend");
  const fs::path log = work / "logs" / "simulate.log";
  if (fs::exists(log)) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    frames.msPerStep = msPerStepFromLog(text.str());
  }
  return frames;
}

}  // namespace

std::vector<solver::Vec4> SimulationFrames::displacementOf(std::int64_t f) const {
  const std::size_t n = displacement.size() / (3 * static_cast<std::size_t>(frames));
  const float* u = displacement.data() + 3 * n * static_cast<std::size_t>(f);
  std::vector<solver::Vec4> nodes(n);
  for (std::size_t i = 0; i < n; ++i) {
    nodes[i].x = u[3 * i];
    nodes[i].y = u[3 * i + 1];
    nodes[i].z = u[3 * i + 2];
  }
  return nodes;
}

std::vector<float> SimulationFrames::vonMisesOf(std::int64_t f) const {
  const std::size_t e = vonMises.size() / static_cast<std::size_t>(frames);
  return {vonMises.begin() + e * f, vonMises.begin() + e * (f + 1)};
}

std::optional<double> msPerStepFromLog(const std::string& log) {
  static const std::regex line(R"(\(([0-9.eE+-]+) ms/step, outputs included\))");
  std::optional<double> value;
  // The last run's line counts (a log may hold several).
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it)
    value = std::stod((*it)[1].str());
  return value;
}

ElementCategories dominantLayers(const std::vector<double>& materialWeights,
                                 const std::vector<std::string>& materialNames,
                                 const std::vector<double>& carrierWeight, const std::string& carrierName,
                                 const std::vector<std::string>& layerNames,
                                 const std::vector<std::int32_t>& layerMaterials, std::int32_t epidermisMaterial) {
  const std::size_t m = materialNames.size(), e = carrierWeight.size();
  ElementCategories categories;
  // Category columns: the epidermis, the layers, the carrier's rest, other volumes.
  std::vector<std::int32_t> shareMaterial;
  if (epidermisMaterial >= 0) {
    categories.names.push_back("epidermis (" + materialNames.at(epidermisMaterial) + ")");
    categories.colourKeys.push_back(materialNames.at(epidermisMaterial));
    shareMaterial.push_back(epidermisMaterial);
  }
  for (std::size_t l = 0; l < layerNames.size(); ++l) {
    const std::string& material = materialNames.at(layerMaterials.at(l));
    categories.names.push_back(layerNames[l] == material ? material : layerNames[l] + " (" + material + ")");
    categories.colourKeys.push_back(materialNames.at(layerMaterials[l]));
    shareMaterial.push_back(layerMaterials[l]);
  }
  const std::size_t rest = categories.names.size();
  categories.names.push_back(carrierName + " below the layers");
  categories.colourKeys.push_back("below the layers");
  categories.names.push_back("other volumes");
  categories.colourKeys.push_back("other volumes");
  categories.ofElement.resize(e);
  std::vector<double> share(categories.names.size());
  for (std::size_t element = 0; element < e; ++element) {
    double left = carrierWeight[element];
    std::vector<bool> counted(m, false);
    for (std::size_t c = 0; c < shareMaterial.size(); ++c) {
      const std::int32_t material = shareMaterial[c];
      share[c] = counted[material] ? 0.0 : std::min(left, materialWeights[element * m + material]);
      counted[material] = true;
      left -= share[c];
    }
    share[rest] = std::max(0.0, left);
    share[rest + 1] = 1.0 - carrierWeight[element];
    // Ties go to the first category (the outermost), so the pictures do not depend on rounding order.
    categories.ofElement[element] =
        static_cast<std::int32_t>(std::max_element(share.begin(), share.end()) - share.begin());
  }
  return categories;
}

ReportInputs readReportInputs(const fs::path& work) {
  if (!fs::is_directory(work))
    throw Error(fmt::format("{}: no such work folder (pipelines/hexflesh run MODEL.yaml --work {} makes one)",
                            work.string(), work.string()));
  ReportInputs inputs;
  inputs.work = work;
  const fs::path modelPath = work / "model.h5";
  requireFile(modelPath, "hexflesh-assemble");
  const fs::path summaryPath = work / "summary.json";
  requireFile(summaryPath, "hexflesh-assemble");
  {
    std::ifstream in(summaryPath);
    inputs.summary = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (inputs.summary.is_discarded() || !inputs.summary.is_object())
      throw Error(fmt::format("{}: not a JSON object", summaryPath.string()));
    for (const char* key : {"model", "nodes", "elements", "element_size_mm", "samples_per_axis", "stages"})
      if (!inputs.summary.contains(key)) throw Error(fmt::format("{}: '{}' missing", summaryPath.string(), key));
  }
  inputs.name = inputs.summary["model"].get<std::string>();
  inputs.model = solver::readModel(modelPath);
  inputs.assembledOn = modificationDate(modelPath);
  const std::size_t n = inputs.model.nodeCount(), e = inputs.model.elementCount();
  if (inputs.summary["nodes"].get<std::int64_t>() != std::int64_t(n) ||
      inputs.summary["elements"].get<std::int64_t>() != std::int64_t(e))
    throw Error(
        fmt::format("{}: counts ({} nodes, {} elements) are not model.h5's ({} nodes, {} elements); run "
                    "hexflesh-assemble again",
                    summaryPath.string(), inputs.summary["nodes"].dump(), inputs.summary["elements"].dump(), n, e));

  const TableFile modelFile(modelPath, TableFile::Mode::Read);
  if (!modelFile.exists("display/elements/dominant_material"))
    throw Error(fmt::format("{}: no display/ datasets (not written by hexflesh-assemble); run hexflesh-assemble",
                            modelPath.string()));
  inputs.nodePositions.resize(n);
  for (std::size_t i = 0; i < n; ++i) inputs.nodePositions[i] = inputs.model.nodePosition(i);
  const std::vector<std::string> materialNames = modelFile.readStrings("display/materials/names");
  const std::vector<std::int32_t> dominant = modelFile.read<std::int32_t>("display/elements/dominant_material");
  if (dominant.size() != e)
    throw Error(fmt::format("{}: display/elements/dominant_material has not {} rows", modelPath.string(), e));
  for (std::int32_t m : dominant)
    if (m < 0 || m >= std::int32_t(materialNames.size()))
      throw Error(
          fmt::format("{}: display/elements/dominant_material {} is not a material column", modelPath.string(), m));
  inputs.materials = materialCategories(materialNames, dominant);
  inputs.restrictionNames = modelFile.readStrings("display/restrictions/names");
  inputs.nodeRestriction = modelFile.read<std::int32_t>("display/nodes/restriction");
  if (inputs.nodeRestriction.size() != n)
    throw Error(fmt::format("{}: display/nodes/restriction has not {} rows", modelPath.string(), n));

  const std::vector<std::string> layerNames = modelFile.readStrings("display/layers/names");
  if (!layerNames.empty()) {
    const fs::path materialsPath = work / "materials.h5", elementsPath = work / "elements.h5";
    requireFile(materialsPath, "hexflesh-layers");
    requireFile(elementsPath, "hexflesh-voxelise");
    std::string carrier, epidermis;
    {
      const TableFile materials(materialsPath, TableFile::Mode::Read);
      requireSameInputs(materials, modelFile, "layers_input_hash", "hexflesh-layers");
      const MaterialsTable table = readMaterialsTable(materials);
      carrier = table.carrierVolume;
      epidermis = table.epidermisMaterial;
    }
    requireSameInputs(TableFile(elementsPath, TableFile::Mode::Read), modelFile, "voxelise_input_hash",
                      "hexflesh-voxelise");
    const VoxelModel elements = readVoxelModel(elementsPath, nullptr, VoxelTables::WithoutNodes);
    const auto volume = std::find(elements.volumeNames.begin(), elements.volumeNames.end(), carrier);
    if (volume == elements.volumeNames.end())
      throw Error(fmt::format("{}: the carrying volume '{}' is not among {}'s volumes", materialsPath.string(), carrier,
                              elementsPath.string()));
    if (elements.elements.voxel.size() != e)
      throw Error(fmt::format("{}: elements/voxel has not {} rows", elementsPath.string(), e));
    const std::size_t v = elements.volumeCount(), column = std::size_t(volume - elements.volumeNames.begin());
    std::vector<double> carrierWeight(e);
    for (std::size_t element = 0; element < e; ++element)
      carrierWeight[element] =
          elements.voxels.volumeWeights.at(std::size_t(elements.elements.voxel[element]) * v + column);
    std::int32_t epidermisColumn = -1;
    if (!epidermis.empty()) {
      const auto it = std::find(materialNames.begin(), materialNames.end(), epidermis);
      if (it == materialNames.end())
        throw Error(fmt::format("{}: epidermis material '{}' is not among model.h5's materials", materialsPath.string(),
                                epidermis));
      epidermisColumn = static_cast<std::int32_t>(it - materialNames.begin());
    }
    const std::vector<float> storedWeights = modelFile.read<float>("display/elements/material_weights");
    const std::vector<double> materialWeights(storedWeights.begin(), storedWeights.end());
    if (materialWeights.size() != e * materialNames.size())
      throw Error(fmt::format("{}: display/elements/material_weights is not {} × {}", modelPath.string(), e,
                              materialNames.size()));
    inputs.layers = dominantLayers(materialWeights, materialNames, carrierWeight, carrier, layerNames,
                                   modelFile.read<std::int32_t>("display/layers/material"), epidermisColumn);
  }
  inputs.simulation = readSimulation(work, modelPath, inputs.model);
  return inputs;
}

}  // namespace hexflesh::report
