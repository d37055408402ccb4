// The bind stage executable end to end on the skin block: its top face bound to the top row of
// elements, a surface around the block bound by extrapolation, both followed through the nodes of
// elements.h5 at rest and under an affine map; threads; the stage cache; bad inputs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <fstream>
#include <nlohmann/json.hpp>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/inputs/BindInputs.h"
#include "hexflesh/tables/BindingTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::scratchFolder;

const std::string kData = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/";

std::string stage(const std::string& name, const std::filesystem::path& model, const std::filesystem::path& work,
                  const std::string& extra = "") {
  return test::executable(name, "hexflesh-" + name) + " --model " + model.string() + " --work " + work.string() + " " +
         extra;
}

/// The skin block's volumes with absolute mesh paths, a box around the block as a second surface
/// ("halo", 8 vertices all outside the model) and the given `visual_surfaces` line.
std::filesystem::path writeModel(const std::filesystem::path& folder, const std::string& visual,
                                 const std::string& voxelSize = "0.5") {
  test::writeObj(test::makeBox({-5, -4, -3}, {66, 63, 9.5}, "halo"), (folder / "halo.obj").string());
  const auto path = folder / "model.yaml";
  test::writeText(path,
                  "units: {length: mm, time: ms, mass: g}\n"
                  "surfaces:\n  skin: " +
                      kData + "skin.ply\n  muscle: " + kData +
                      "muscle.ply\n"
                      "  skin_top: " +
                      kData +
                      "skin_top.ply\n  halo: halo.obj\n"
                      "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}\n"
                      "  - {name: muscle, level: 1, surfaces: [muscle], material: muscle}\n"
                      "grid: {voxel_size: " +
                      voxelSize + ", samples_per_axis: 2}\n" + visual);
  return path;
}

/// Node positions of elements.h5, and per element its eight node ids.
struct Nodes {
  std::vector<Eigen::Vector3d> position;
  std::vector<std::array<std::int32_t, 8>> ofElement;
  std::vector<std::array<std::int32_t, 3>> elementIndex;
};

Nodes readNodes(const std::filesystem::path& elements) {
  const VoxelModel model = readVoxelModel(elements);
  Nodes nodes;
  for (const auto& n : model.nodeIndex) {
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a) x[a] = model.frame.planeCoordinate(a, n[a]);
    nodes.position.push_back(x);
  }
  nodes.ofElement = model.elements.nodes;
  for (const std::int32_t row : model.elements.voxel)
    nodes.elementIndex.push_back(model.voxels.index[std::size_t(row)]);
  return nodes;
}

/// docs/solver.md: x(p) = Σ_c N_c(t) x_c over the element's nodes in corner order, t_i = 1 − w_i.
Eigen::Vector3d follow(const std::vector<Eigen::Vector3d>& nodePosition, const std::array<std::int32_t, 8>& corners,
                       const std::array<double, 3>& w) {
  static constexpr int kFar[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int c = 0; c < 8; ++c) {
    double n = 1;
    for (int a = 0; a < 3; ++a) n *= kFar[c][a] ? 1 - w[a] : w[a];
    x += n * nodePosition[std::size_t(corners[c])];
  }
  return x;
}

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(BindStage, SkinBlockTopAndAHaloFollowTheNodesAtRestAndUnderAnAffineMap) {
  const auto folder = scratchFolder();
  const auto model = writeModel(folder, "visual_surfaces: [skin_top, halo]\n");
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stage("voxelise", model, work)).exitCode, 0);
  const auto run = runCommand(stage("bind", model, work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("surface 'halo': 8 vertices bound, 8 outside the model"), std::string::npos) << run.output;

  Provenance provenance;
  const Binding binding = readBinding(work / "binding.h5", &provenance);
  EXPECT_EQ(provenance.stage, "bind");
  EXPECT_EQ(provenance.inputHash, hashBindInputs(loadModelDescription(model)));
  ASSERT_EQ(binding.surfaces.size(), 2u);
  EXPECT_EQ(binding.surfaces[0].mesh.name, "skin_top");
  EXPECT_EQ(binding.surfaces[1].mesh.name, "halo");
  const SurfaceMesh top = loadSurfaceMesh(kData + "skin_top.ply", "skin_top");
  ASSERT_EQ(binding.surfaces[0].mesh.vertices, top.vertices);
  ASSERT_EQ(binding.surfaces[0].mesh.triangles, top.triangles);
  ASSERT_EQ(top.vertices.size(), 121u * 121u);

  const Nodes nodes = readNodes(work / "elements.h5");
  EXPECT_EQ(binding.frame.voxelSize, (std::array<double, 3>{0.5, 0.5, 0.5}));
  // The top face z = 4.5 is the top of element row 8, so every top vertex is bound to that row with
  // w_z = 1 − (4.5 − 4) / 0.5 = 0, and the other weights in [0, 1].
  const BoundSurface& bound = binding.surfaces[0];
  for (std::size_t v = 0; v < top.vertices.size(); ++v) {
    const auto& voxel = nodes.elementIndex.at(std::size_t(bound.element[v]));
    ASSERT_EQ(voxel[2], 8) << "vertex " << v;
    ASSERT_EQ(bound.weights[v][2], 0.0);
    for (int a = 0; a < 2; ++a) ASSERT_TRUE(bound.weights[v][a] >= 0 && bound.weights[v][a] <= 1);
  }
  // The halo's corners are bound to the block's corner elements, far outside them.
  const BoundSurface& halo = binding.surfaces[1];
  ASSERT_EQ(halo.mesh.vertices.size(), 8u);
  for (std::size_t v = 0; v < 8; ++v) {
    const auto& voxel = nodes.elementIndex.at(std::size_t(halo.element[v]));
    const Eigen::Vector3d& p = halo.mesh.vertices[v];
    EXPECT_EQ(voxel[0], p.x() > 30 ? 119 : 0);
    EXPECT_EQ(voxel[1], p.y() > 30 ? 119 : 0);
    EXPECT_EQ(voxel[2], p.z() > 2 ? 8 : 0);
    if (p.x() < 0) {
      EXPECT_EQ(halo.weights[v][0], 1 + 5 / 0.5);  // 5 mm beyond the -x face: 1 − (−5 − 0) / 0.5
    }
  }

  Eigen::Matrix3d a;
  a << 0.9, -0.3, 0.15,  //
      0.4, 1.2, -0.05,   //
      -0.2, 0.1, 0.7;
  const Eigen::Vector3d b(3.0, -12.5, 40.0);
  std::vector<Eigen::Vector3d> moved;
  for (const auto& x : nodes.position) moved.push_back(a * x + b);
  for (const BoundSurface& surface : binding.surfaces)
    for (std::size_t v = 0; v < surface.mesh.vertices.size(); ++v) {
      const auto& corners = nodes.ofElement.at(std::size_t(surface.element[v]));
      const Eigen::Vector3d& p = surface.mesh.vertices[v];
      ASSERT_LT((follow(nodes.position, corners, surface.weights[v]) - p).norm(), 1e-6)
          << surface.mesh.name << " " << v;
      ASSERT_LT((follow(moved, corners, surface.weights[v]) - (a * p + b)).norm(), 1e-6)
          << surface.mesh.name << " " << v;
    }

  const nlohmann::json report = readJson(work / "bind.report.json");
  EXPECT_EQ(report["elements"], 129600);
  EXPECT_EQ(report["surfaces"][0]["vertices"], 14641);
  EXPECT_EQ(report["surfaces"][0]["extrapolated_vertices"], 0);
  EXPECT_EQ(report["surfaces"][0]["largest_weight_excursion"], 0.0);
  EXPECT_EQ(report["surfaces"][1]["extrapolated_vertices"], 8);
  // The farthest excursion: x = 66 is 6.5 mm beyond column 119's corner 0, w_x = 1 − 6.5 / 0.5 = −12.
  EXPECT_DOUBLE_EQ(report["surfaces"][1]["largest_weight_excursion"].get<double>(), 12.0);
}

TEST(BindStage, BlendedBindingAddsTheBlendAndElementBindingIsTheDefault) {
  const auto folder = scratchFolder();
  const auto plain = writeModel(folder, "visual_surfaces: [skin_top, halo]\n");
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stage("voxelise", plain, work)).exitCode, 0);
  ASSERT_EQ(runCommand(stage("bind", plain, work)).exitCode, 0);
  std::filesystem::copy_file(work / "binding.h5", folder / "default.h5");
  const std::string defaultKey = hashBindInputs(loadModelDescription(plain));

  // Naming the default changes neither the key nor a byte of the table's data.
  test::writeText(folder / "element.yaml", test::readText(plain) + "binding: element\n");
  EXPECT_EQ(hashBindInputs(loadModelDescription(folder / "element.yaml")), defaultKey);
  ASSERT_EQ(runCommand(stage("bind", folder / "element.yaml", work, "--force")).exitCode, 0);
  const auto same = runCommand("h5diff " + (folder / "default.h5").string() + " " + (work / "binding.h5").string());
  EXPECT_EQ(same.exitCode, 0) << same.output;
  const auto blendedModel = folder / "blended.yaml";
  test::writeText(blendedModel, test::readText(plain) + "binding: blended\n");
  ASSERT_NE(hashBindInputs(loadModelDescription(blendedModel)), defaultKey);
  const auto run = runCommand(stage("bind", blendedModel, work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  // The top face z = 4.5 lies 0.25 mm above the top row's centres, inside the lattice of centres: every
  // vertex blends; the halo's corners are 5 mm and more outside it.
  EXPECT_NE(run.output.find("surface 'skin_top': 14641 vertices blended"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("surface 'halo': 0 vertices blended over the elements round them, 8 follow"),
            std::string::npos)
      << run.output;

  const Binding plainBinding = readBinding(folder / "default.h5"), blended = readBinding(work / "binding.h5");
  EXPECT_TRUE(plainBinding.surfaces[0].blend.empty());
  const BoundSurface& top = blended.surfaces[0];
  EXPECT_EQ(top.element, plainBinding.surfaces[0].element);
  EXPECT_EQ(top.weights, plainBinding.surfaces[0].weights);
  ASSERT_EQ(top.blend.elements.size(), 14641u);
  const Nodes nodes = readNodes(work / "elements.h5");
  for (std::size_t v = 0; v < top.blend.elements.size(); ++v) {
    double sum = 0;
    for (int s = 0; s < 8; ++s) {
      if (top.blend.elements[v][s] < 0) continue;
      // Top-row elements only (z = 4.5 has the weight 0 for row 9 and there is no row 9).
      ASSERT_EQ(nodes.elementIndex.at(std::size_t(top.blend.elements[v][s]))[2], 8) << "vertex " << v;
      sum += top.blend.weights[v][s];
    }
    ASSERT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
  for (const auto& row : blended.surfaces[1].blend.elements) EXPECT_EQ(row[0], -1);
  EXPECT_EQ(readJson(work / "bind.report.json")["binding"], "blended");
  EXPECT_EQ(readJson(work / "bind.report.json")["surfaces"][0]["blended_vertices"], 14641);
}

TEST(BindStage, TheDefaultVisualSurfaceIsTheLayersOuterSurface) {
  const auto work = scratchFolder();
  const std::string model = kData + "model.yaml";
  ASSERT_EQ(runCommand(stage("voxelise", model, work)).exitCode, 0);
  const auto run = runCommand(stage("bind", model, work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const Binding binding = readCurrentBinding(work, hashBindInputs(loadModelDescription(model)));
  ASSERT_EQ(binding.surfaces.size(), 1u);
  EXPECT_EQ(binding.surfaces[0].mesh.name, "skin_top");
  EXPECT_EQ(binding.surfaces[0].element.size(), 14641u);
}

TEST(BindStage, OneAndTwoThreadsWriteTheSameTable) {
  const auto folder = scratchFolder();
  const auto model = writeModel(folder, "visual_surfaces: [skin_top, halo]\n");
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stage("voxelise", model, work)).exitCode, 0);
  ASSERT_EQ(runCommand(stage("bind", model, work, "--threads 1")).exitCode, 0);
  std::filesystem::copy_file(work / "binding.h5", folder / "one.h5");
  const auto two = runCommand(stage("bind", model, work, "--threads 2 --force"));
  ASSERT_EQ(two.exitCode, 0) << two.output;
  const auto diff = runCommand("h5diff " + (folder / "one.h5").string() + " " + (work / "binding.h5").string());
  EXPECT_EQ(diff.exitCode, 0) << diff.output;
  const Binding a = readBinding(folder / "one.h5"), b = readBinding(work / "binding.h5");
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(a.surfaces[s].element, b.surfaces[s].element);
    EXPECT_EQ(a.surfaces[s].weights, b.surfaces[s].weights);
  }
}

TEST(BindStage, UnchangedInputsAreSkippedAndAChangedSurfaceIsBoundAgain) {
  const auto folder = scratchFolder();
  const auto model = writeModel(folder, "visual_surfaces: [halo]\n");
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stage("voxelise", model, work)).exitCode, 0);
  ASSERT_EQ(runCommand(stage("bind", model, work)).exitCode, 0);
  const auto again = runCommand(stage("bind", model, work));
  EXPECT_EQ(again.exitCode, 0);
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
  const auto forced = runCommand(stage("bind", model, work, "--force"));
  EXPECT_EQ(forced.exitCode, 0);
  EXPECT_EQ(forced.output.find("up to date"), std::string::npos) << forced.output;
  const std::string oldKey = hashBindInputs(loadModelDescription(model));

  // A bigger halo: the key changes, binding.h5 of the old one is refused, a run binds it again.
  test::writeObj(test::makeBox({-6, -4, -3}, {66, 63, 9.5}, "halo"), (folder / "halo.obj").string());
  const std::string newKey = hashBindInputs(loadModelDescription(model));
  EXPECT_NE(newKey, oldKey);
  try {
    readCurrentBinding(work, newKey);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("binding.h5: made from other inputs"), std::string::npos) << error.what();
  }
  const auto changed = runCommand(stage("bind", model, work));
  EXPECT_EQ(changed.exitCode, 0);
  EXPECT_EQ(changed.output.find("up to date"), std::string::npos) << changed.output;
  const BoundSurface bigger = readCurrentBinding(work, newKey).surfaces[0];
  for (std::size_t v = 0; v < bigger.mesh.vertices.size(); ++v)
    if (bigger.mesh.vertices[v].x() < 0) {
      EXPECT_EQ(bigger.weights[v][0], 1 + 6 / 0.5);
    }
}

TEST(BindStage, BadInputsAreClearErrorsAndWriteNothing) {
  const auto folder = scratchFolder();
  const auto work = folder / "work";
  const auto expectError = [&](const std::filesystem::path& model, const std::string& extra,
                               const std::string& expected) {
    const auto run = runCommand(stage("bind", model, work, extra));
    EXPECT_EQ(run.exitCode, 1) << run.output;
    EXPECT_NE(run.output.find(expected), std::string::npos) << run.output;
    EXPECT_FALSE(std::filesystem::exists(work / "binding.h5"));
    EXPECT_FALSE(std::filesystem::exists(work / "bind.manifest.json"));
  };
  // A visual surface that model.yaml does not name.
  expectError(writeModel(folder, "visual_surfaces: [skin_top, face]\n"), "",
              "model.yaml:11:29: visual_surfaces[1]: no surface named 'face'");
  const auto model = writeModel(folder, "visual_surfaces: [skin_top, halo]\n");
  // elements.h5 missing.
  expectError(model, "", "elements.h5: missing; run hexflesh-voxelise");
  // Chunks: bind needs the whole model.
  expectError(model, "--chunk 0/2", "--chunk 0/2: hexflesh-bind binds to the whole model");
  expectError(model, "--chunks 1", "--chunks must be at least 2");
  expectError(model, "--chunks 3", "chunk 0/3: ");
  expectError(model, "--chunks 3", "(run hexflesh-voxelise --chunk 0/3 first)");
  // elements.h5 made from other inputs (a grid of 1 mm voxels).
  const auto coarse = folder / "coarse";
  std::filesystem::create_directories(coarse);
  ASSERT_EQ(runCommand(stage("voxelise", writeModel(coarse, "", "1.0"), work)).exitCode, 0);
  expectError(model, "", "elements.h5: made from other inputs than this model description");
  // A visual surface file that is no mesh.
  ASSERT_EQ(runCommand(stage("voxelise", model, work)).exitCode, 0);
  test::writeText(folder / "halo.obj", "this is not a mesh\n");
  expectError(model, "", "halo.obj");
}

TEST(BindStage, HelpNamesTheOptions) {
  const auto run = runCommand(test::executable("bind", "hexflesh-bind") + " --help");
  EXPECT_EQ(run.exitCode, 0);
  for (const char* option : {"--model", "--work", "--threads", "--force", "section 4.5"})
    EXPECT_NE(run.output.find(option), std::string::npos) << option;
}

}  // namespace
}  // namespace hexflesh
