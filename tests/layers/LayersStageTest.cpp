// The layers stage executable end to end: the skin block's layers, threads and chunks, the stage
// cache, bad inputs and the warning for a layer deeper than the tissue.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fmt/core.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/tables/ElementsTable.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::scratchFolder;
using test::stageCommand;

const std::string kData = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/";
const std::string kSkinBlock = kData + "model.yaml";

struct Materials {
  std::vector<std::string> names;
  std::vector<std::int32_t> index;
  std::vector<std::uint8_t> type, owned;
  std::vector<double> weights, mu, kappa, density, e, nu;
  std::size_t column(const std::string& name) const {
    return std::size_t(std::find(names.begin(), names.end(), name) - names.begin());
  }
};

Materials readMaterials(const std::filesystem::path& path) {
  const TableFile file(path, TableFile::Mode::Read);
  return {file.readStrings("materials/names"),
          file.read<std::int32_t>("elements/index"),
          file.read<std::uint8_t>("elements/epidermis_type"),
          file.read<std::uint8_t>("elements/owned"),
          file.read<double>("elements/material_weights"),
          file.read<double>("elements/shear_modulus"),
          file.read<double>("elements/bulk_modulus"),
          file.read<double>("elements/density"),
          file.read<double>("elements/youngs_modulus"),
          file.read<double>("elements/poisson_ratio")};
}

TEST(LayersStage, SkinBlockHasThePapersLayers) {
  const auto work = scratchFolder();
  ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
  const auto run = runCommand(stageCommand("layers", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  ASSERT_TRUE(std::filesystem::exists(work / "skin.sdf.vdb"));
  ASSERT_TRUE(std::filesystem::exists(work / "layers.report.json"));
  const Materials m = readMaterials(work / "materials.h5");
  const VoxelModel model = readVoxelModel(work / "elements.h5", nullptr, VoxelTables::WithoutNodes);
  const std::size_t columns = m.names.size(), sc = m.column("stratum_corneum"), dermis = m.column("dermis"),
                    hypodermis = m.column("hypodermis"), muscle = m.column("muscle");
  ASSERT_EQ(m.type.size(), 129600u);
  // Sample planes of row k at z = 0.5k + (s + ½)/8, depth 4.5 − z; the dermis holds 0.02 ≤ depth < 1.82.
  // Rows 6–8 lie wholly in it, row 5 has 3 of 4 planes in it (depths 1.5625 … 1.8125), row 4 none.
  // Row 8 elements are cut by the top face (type 1): 0.02 / 0.5 = 0.04 stratum corneum, the rest × 0.96.
  // Away from the square's edges (within half a voxel of them the distance is to the edge).
  const double expectedDermis[9] = {0, 0, 0, 0, 0, 0.75, 1, 1, 0.96};
  for (std::size_t e = 0; e < m.type.size(); ++e) {
    const std::int32_t i = m.index[3 * e], j = m.index[3 * e + 1], k = m.index[3 * e + 2];
    const double* w = &m.weights[e * columns];
    double sum = 0;
    for (std::size_t c = 0; c < columns; ++c) sum += w[c];
    ASSERT_NEAR(sum, 1.0, 1e-12);
    ASSERT_EQ(int(m.type[e]), k == 8 ? 1 : 0);
    ASSERT_NEAR(w[sc], k == 8 ? 0.04 : 0.0, 1e-15);
    // The muscle (level 1, at depth ≥ 2 mm) keeps exactly its volume weight.
    const double muscleWeight = model.voxels.volumeWeights[2 * std::size_t(model.elements.voxel[e]) + 1];
    ASSERT_NEAR(w[muscle], muscleWeight, 1e-12);
    if (i < 1 || j < 1 || i > 118 || j > 118) continue;
    ASSERT_NEAR(w[dermis], expectedDermis[k], 1e-12) << "row " << k;
    ASSERT_NEAR(w[hypodermis], 1 - expectedDermis[k] - w[sc] - muscleWeight, 1e-12) << "row " << k;
  }
  // The blended parameters of a top element: linear in μ, κ, ρ; E and ν follow from μ and κ.
  const auto muOf = [](double e, double nu) { return e / (2 * (1 + nu)); };
  const auto kappaOf = [](double e, double nu) { return e / (3 * (1 - 2 * nu)); };
  for (std::size_t e = 0; e < m.type.size(); ++e) {
    if (m.index[3 * e] != 60 || m.index[3 * e + 1] != 60 || m.index[3 * e + 2] != 8) continue;
    const double mu = 0.04 * muOf(48, 0.49) + 0.96 * muOf(0.0814, 0.49);
    const double kappa = 0.04 * kappaOf(48, 0.49) + 0.96 * kappaOf(0.0814, 0.49);
    EXPECT_NEAR(m.mu[e], mu, 1e-12 * mu);
    EXPECT_NEAR(m.kappa[e], kappa, 1e-12 * kappa);
    EXPECT_NEAR(m.density[e], 1.0e-3, 1e-15);
    EXPECT_NEAR(m.e[e], 9 * kappa * mu / (3 * kappa + mu), 1e-12 * m.e[e]);
    EXPECT_NEAR(m.nu[e], 0.49, 1e-12);  // every material has ν = 0.49, so the blend has too
  }
  // Unchanged inputs: nothing to do.
  const auto again = runCommand(stageCommand("layers", work));
  EXPECT_EQ(again.exitCode, 0);
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
}

TEST(LayersStage, ThreadsAndChunksGiveTheSameTables) {
  const auto folder = scratchFolder();
  for (const char* threads : {"1", "2"}) {
    const auto work = folder / threads;
    ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
    const auto run = runCommand(stageCommand("layers", work, std::string("--threads ") + threads));
    ASSERT_EQ(run.exitCode, 0) << run.output;
  }
  const Materials one = readMaterials(folder / "1/materials.h5"), two = readMaterials(folder / "2/materials.h5");
  EXPECT_EQ(one.weights, two.weights);
  EXPECT_EQ(one.type, two.type);
  EXPECT_EQ(one.mu, two.mu);
  EXPECT_EQ(runCommand("h5diff " + (folder / "1/materials.h5").string() + " " + (folder / "2/materials.h5").string())
                .exitCode,
            0);
  std::map<std::array<std::int32_t, 3>, std::size_t> whole;
  for (std::size_t e = 0; e < one.type.size(); ++e)
    whole[{one.index[3 * e], one.index[3 * e + 1], one.index[3 * e + 2]}] = e;
  const std::size_t columns = one.names.size();
  std::size_t compared = 0;
  for (int c = 0; c < 3; ++c) {
    const std::string spec = "--chunk " + std::to_string(c) + "/3";
    ASSERT_EQ(runCommand(stageCommand("voxelise", folder / "1", spec)).exitCode, 0);
    const auto run = runCommand(stageCommand("layers", folder / "1", spec));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const Materials chunk = readMaterials(folder / "1" / ("chunk-" + std::to_string(c) + "-of-3") / "materials.h5");
    for (std::size_t e = 0; e < chunk.type.size(); ++e) {
      if (!chunk.owned[e]) continue;
      const std::size_t w = whole.at({chunk.index[3 * e], chunk.index[3 * e + 1], chunk.index[3 * e + 2]});
      ++compared;
      ASSERT_EQ(chunk.type[e], one.type[w]);
      ASSERT_EQ(chunk.mu[e], one.mu[w]);
      ASSERT_EQ(chunk.kappa[e], one.kappa[w]);
      for (std::size_t m = 0; m < columns; ++m) ASSERT_EQ(chunk.weights[e * columns + m], one.weights[w * columns + m]);
    }
  }
  EXPECT_EQ(compared, one.type.size());
}

/// The skin block's model.yaml with `layers` replaced, and the mesh paths made absolute.
std::filesystem::path writeModel(const std::filesystem::path& folder, const std::string& layers,
                                 const std::string& extraVolume = "") {
  const std::string text =
      "units: {length: mm, time: ms, mass: g}\n"
      "surfaces:\n  skin: " +
      kData + "skin.ply\n  muscle: " + kData +
      "muscle.ply\n"
      "  skin_top: " +
      kData +
      "skin_top.ply\n"
      "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}\n"
      "  - {name: muscle, level: 1, surfaces: [muscle], material: muscle}\n" +
      extraVolume + "grid: {voxel_size: 0.5, samples_per_axis: 4}\n" + layers;
  const auto path = folder / "model.yaml";
  test::writeText(path, text);
  return path;
}

TEST(LayersStage, BadLayersAreErrorsNamingFileLineAndKey) {
  const auto folder = scratchFolder();
  const std::string head = "layers:\n  volume: skin\n  outer_surface: skin_top\n";
  const struct {
    std::string layers, expected;
  } cases[] = {
      {head + "  layers:\n    - {name: dermis, material: dermis, start_depth: 0.02, thickness: -1.8}\n",
       "model.yaml:14:70: layers.layers[0].thickness: must be positive"},
      {head + "  layers:\n    - {name: dermis, material: leather, start_depth: 0.02, thickness: 1.8}\n",
       "layers.layers[0].material: no material named 'leather'"},
      {head + "  epidermis: {material: scales, thickness: 0.02}\n  layers: []\n",
       "layers.epidermis.material: no material named 'scales'"},
      {"layers:\n  volume: skin\n  outer_surface: face\n  layers: []\n",
       "model.yaml:12:18: layers.outer_surface: no surface named 'face'"},
      {"layers:\n  volume: muscle\n  outer_surface: skin_top\n  layers: []\n",
       "layers.volume: volume 'muscle' is on level 1; layers are carried by a level-0 volume"},
      {"layers:\n  volume: bone\n  outer_surface: skin_top\n  layers: []\n", "layers.volume: no volume named 'bone'"},
      {head + "  layers: []\n  colour: red\n", "layers.colour: unknown key"},
  };
  for (const auto& c : cases) {
    const auto model = writeModel(folder, c.layers);
    const auto run = runCommand(stageCommand("layers", folder / "work", "", model.string()));
    EXPECT_EQ(run.exitCode, 1) << c.layers;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << run.output;
  }
}

/// Runs hexflesh-voxelise, then hexflesh-layers on `model` into `work`; the layers run's result.
test::CommandResult voxeliseThenLayers(const std::filesystem::path& work, const std::filesystem::path& model) {
  const auto voxelise = runCommand(stageCommand("voxelise", work, "", model.string()));
  EXPECT_EQ(voxelise.exitCode, 0) << voxelise.output;
  return runCommand(stageCommand("layers", work, "", model.string()));
}

TEST(LayersStage, ALayerDeeperThanTheTissueIsAWarningNamingIt) {
  const auto folder = scratchFolder();
  const auto model = writeModel(folder,
                                "layers:\n  volume: skin\n  outer_surface: skin_top\n  layers:\n"
                                "    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}\n"
                                "    - {name: fascia, material: tendon, start_depth: 6.0, thickness: 1.0}\n");
  const auto run = voxeliseThenLayers(folder / "work", model);
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("warning: layer 'fascia'"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("layer 'dermis'"), std::string::npos) << run.output;
  const Materials m = readMaterials(folder / "work/materials.h5");
  const std::size_t tendon = m.column("tendon");
  for (std::size_t e = 0; e < m.type.size(); ++e) ASSERT_EQ(m.weights[e * m.names.size() + tendon], 0.0);
}

// The stage walks voxelise's sample lines again, with the inside tests voxelise recorded in
// elements.h5 rather than its own check of the meshes. A sphere with a hole goes by winding numbers;
// walked by ray parity instead, the lines through the hole would count other samples inside. The
// reference is voxelise's own count: every sample of an element inside the one volume is a carrier sample.
TEST(LayersStage, WalksTheLinesWithTheInsideTestsVoxeliseRecorded) {
  const auto folder = scratchFolder();
  SurfaceMesh sphere = test::makeSphere({0, 0, 0}, 5.0, 4);
  sphere.triangles.erase(sphere.triangles.begin() + 17);
  test::writeObj(sphere, (folder / "holed.obj").string());
  const auto model = folder / "model.yaml";
  test::writeText(model,
                  "units: {length: mm, time: ms, mass: g}\nsurfaces:\n  skin: holed.obj\n"
                  "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}\n"
                  "grid: {voxel_size: 0.5, samples_per_axis: 4}\n"
                  "layers:\n  volume: skin\n  outer_surface: skin\n  layers:\n"
                  "    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}\n");
  const auto run = voxeliseThenLayers(folder / "work", model);
  ASSERT_EQ(run.exitCode, 0) << run.output;

  const VoxelModel voxels = readVoxelModel(folder / "work/elements.h5", nullptr, VoxelTables::WithoutNodes);
  ASSERT_EQ(voxels.volumeByWinding, std::vector<std::uint8_t>{1});
  std::int64_t inside = 0;
  for (const std::int32_t row : voxels.elements.voxel) inside += voxels.voxels.insideSamples[std::size_t(row)];
  std::ifstream reportFile(folder / "work/layers.report.json");
  const auto report = nlohmann::json::parse(reportFile);
  EXPECT_GT(inside, 100000);
  EXPECT_EQ(report["counts"]["carrier_samples"].get<std::int64_t>(), inside);
}

// elements.h5 of the format before this one (made here by changing the attribute and recording the
// file again, as a work folder of an older hexflesh holds it) is refused with what to run.
TEST(LayersStage, AnElementsTableOfAnotherFormatIsRefusedWithWhatToRun) {
  const auto work = scratchFolder();
  ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
  const hid_t file = H5Fopen((work / "elements.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t attribute = H5Aopen(file, "format_version", H5P_DEFAULT);
  ASSERT_GE(attribute, 0);
  const std::int64_t older = kElementsFormat.version - 1;
  ASSERT_GE(H5Awrite(attribute, H5T_NATIVE_INT64, &older), 0);
  H5Aclose(attribute);
  ASSERT_GE(H5Fclose(file), 0);
  test::recordOutputsAgain(work, "voxelise");
  const auto run = runCommand(stageCommand("layers", work));
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find(fmt::format("elements.h5: format version {} is not {}", older, kElementsFormat.version)),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("run hexflesh-voxelise again"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(work / "materials.h5"));
}

}  // namespace
}  // namespace hexflesh
