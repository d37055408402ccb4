// The boundary stage executable end to end: the skin block on its skull with rigid edges, the
// distance grid, threads and chunks, the stage cache, warnings for a surface that misses and one
// whose normals point inward, and bad inputs.
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::scratchFolder;
using test::stageCommand;

const std::string kData = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/";
const std::string kSkinBlock = kData + "model.yaml";

struct Nodes {
  std::vector<std::int32_t> index, restriction, region;
  std::vector<std::uint8_t> owned, kind;
  std::vector<double> distance;
};

Nodes readNodes(const std::filesystem::path& path) {
  const TableFile file(path, TableFile::Mode::Read);
  EXPECT_EQ(file.stringAttribute("/", "format"), "hexflesh-boundary");
  return {file.read<std::int32_t>("nodes/index"),        file.read<std::int32_t>("nodes/restriction"),
          file.read<std::int32_t>("nodes/rigid_region"), file.read<std::uint8_t>("nodes/owned"),
          file.read<std::uint8_t>("nodes/kind"),         file.read<double>("nodes/signed_distance")};
}

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(BoundaryStage, SkinBlockSlidesOnItsSkullWithRigidSideFaces) {
  const auto work = scratchFolder();
  ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
  const auto run = runCommand(stageCommand("boundary", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const Nodes nodes = readNodes(work / "boundary.h5");
  ASSERT_EQ(nodes.kind.size(), 146410u);
  std::int64_t sliding = 0, rigid = 0;
  for (std::size_t n = 0; n < nodes.kind.size(); ++n) {
    const std::int32_t i = nodes.index[3 * n], j = nodes.index[3 * n + 1], k = nodes.index[3 * n + 2];
    ASSERT_EQ(nodes.owned[n], 1);
    // outside_box {min: [0.1, 0.1, -1], max: [59.9, 59.9, 10]}: the nodes of the four side faces.
    const bool side = i == 0 || j == 0 || i == 120 || j == 120;
    const bool bottom = !side && k == 0;
    ASSERT_EQ(int(nodes.kind[n]), side ? 1 : bottom ? 2 : 0) << i << " " << j << " " << k;
    ASSERT_EQ(nodes.region[n], side ? 0 : -1);
    ASSERT_EQ(nodes.restriction[n], bottom ? 0 : -1);
    // assimp reads coordinates as floats: the skull's top face lies at float(−0.2).
    ASSERT_NEAR(nodes.distance[n], bottom ? 0.2 : 0.0, 1e-8);
    sliding += bottom;
    rigid += side;
  }
  EXPECT_EQ(sliding, 119 * 119);
  EXPECT_EQ(rigid, 146410 - 119 * 119 * 10);

  const nlohmann::json report = readJson(work / "boundary.report.json");
  EXPECT_EQ(report["counts"]["sliding"], sliding);
  EXPECT_EQ(report["counts"]["rigid"], rigid);
  EXPECT_EQ(report["counts"]["free"], 146410 - sliding - rigid);
  EXPECT_EQ(report["surfaces"][0]["surface"], "skull");
  EXPECT_EQ(report["surfaces"][0]["restricted"], sliding);
  EXPECT_EQ(report["surfaces"][0]["box_hits"], 121 * 121);
  EXPECT_EQ(report["surfaces"][0]["warnings"].size(), 0u);
  EXPECT_EQ(report["rigid_regions"][0]["held"], rigid);

  // The skull's distance grid: the slab spans −5.2 ≤ z ≤ −0.2, so a voxel centre (x, y, z) well
  // inside its footprint reads z + 0.2 above it and −(distance to the nearer face) inside it.
  initialiseOpenVdb();
  openvdb::io::File file((work / "skull.sdf.vdb").string());
  file.open();
  const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("distance"));
  file.close();
  ASSERT_TRUE(grid);
  const double band = grid->metaValue<double>("band_width_mm");
  EXPECT_NEAR(band, std::sqrt(0.75) + 2.0, 1e-12);
  auto accessor = grid->getConstAccessor();
  for (int k = -6; k < 5; ++k) {
    const double z = (k + 0.5) * 0.5, expected = z > -0.2 ? z + 0.2 : -std::min(-0.2 - z, z + 5.2);
    float value = 0;
    const bool on = accessor.probeValue(openvdb::Coord(40, 60, k), value);
    ASSERT_EQ(on, std::abs(expected) <= band) << k;
    if (on) {
      EXPECT_NEAR(value, expected, 1e-6);
    }
  }
  // Unchanged inputs: nothing to do.
  const auto again = runCommand(stageCommand("boundary", work));
  EXPECT_EQ(again.exitCode, 0);
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
}

TEST(BoundaryStage, ThreadsAndChunksWriteTheSameNodes) {
  const auto folder = scratchFolder();
  for (const char* threads : {"1", "2"}) {
    const auto work = folder / threads;
    ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
    const auto run = runCommand(stageCommand("boundary", work, std::string("--threads ") + threads));
    ASSERT_EQ(run.exitCode, 0) << run.output;
  }
  EXPECT_EQ(
      runCommand("h5diff " + (folder / "1/boundary.h5").string() + " " + (folder / "2/boundary.h5").string()).exitCode,
      0);
  const Nodes whole = readNodes(folder / "1/boundary.h5");
  std::map<std::array<std::int32_t, 3>, std::size_t> row;
  for (std::size_t n = 0; n < whole.kind.size(); ++n)
    row[{whole.index[3 * n], whole.index[3 * n + 1], whole.index[3 * n + 2]}] = n;
  std::vector<bool> seen(whole.kind.size(), false);
  for (int c = 0; c < 3; ++c) {
    const std::string spec = "--chunk " + std::to_string(c) + "/3";
    ASSERT_EQ(runCommand(stageCommand("voxelise", folder / "1", spec)).exitCode, 0);
    const auto run = runCommand(stageCommand("boundary", folder / "1", spec));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const Nodes chunk = readNodes(folder / "1" / ("chunk-" + std::to_string(c) + "-of-3") / "boundary.h5");
    for (std::size_t n = 0; n < chunk.kind.size(); ++n) {
      if (!chunk.owned[n]) continue;
      const std::size_t w = row.at({chunk.index[3 * n], chunk.index[3 * n + 1], chunk.index[3 * n + 2]});
      seen[w] = true;
      ASSERT_EQ(chunk.kind[n], whole.kind[w]);
      ASSERT_EQ(chunk.restriction[n], whole.restriction[w]);
      ASSERT_EQ(chunk.region[n], whole.region[w]);
      ASSERT_EQ(chunk.distance[n], whole.distance[w]);
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), std::int64_t(seen.size()));
}

/// The skin block's model.yaml with its own `boundary:` section and extra surfaces, mesh paths absolute.
std::filesystem::path writeModel(const std::filesystem::path& folder, const std::string& boundary,
                                 const std::string& surfaces = "") {
  const std::string text =
      "units: {length: mm, time: ms, mass: g}\n"
      "surfaces:\n  skin: " +
      kData + "skin.ply\n  skin_top: " + kData +
      "skin_top.ply\n"
      "  skull: " +
      kData + "skull.ply\n" + surfaces +
      "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: hypodermis}\n"
      "grid: {voxel_size: 0.5, samples_per_axis: 2}\n" +
      boundary;
  const auto path = folder / "model.yaml";
  test::writeText(path, text);
  return path;
}

TEST(BoundaryStage, ASurfaceThatMissesAndOneFacingInwardAreReported) {
  const auto folder = scratchFolder();
  SurfaceMesh flipped = test::makeBox({-10, -10, -5.2}, {70, 70, -0.2}, "inward");
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  test::writeObj(flipped, (folder / "inward.obj").string());
  test::writeObj(test::makeBox({100, 100, 100}, {110, 110, 110}, "far"), (folder / "far.obj").string());
  const auto model =
      writeModel(folder,
                 "boundary:\n  surfaces:\n"
                 "    - {surface: far, kind: rigid, placement: external}\n"
                 "    - {surface: inward, kind: sliding, placement: external}\n",
                 "  far: " + (folder / "far.obj").string() + "\n  inward: " + (folder / "inward.obj").string() + "\n");
  ASSERT_EQ(runCommand(stageCommand("voxelise", folder / "work", "", model.string())).exitCode, 0);
  const auto run = runCommand(stageCommand("boundary", folder / "work", "", model.string()));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("warning: surface 'far' restricts no node"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("warning: surface 'inward' restricts no node"), std::string::npos) << run.output;
  EXPECT_NE(
      run.output.find("surface 'inward' (" + (folder / "inward.obj").string() + ") is closed but encloses a negative"),
      std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("surface 'inward': 14641 of the 14641 nodes whose box it meets face along its normals"),
            std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("surface 'far' (" + (folder / "far.obj").string() + ") is closed but"), std::string::npos);
  const nlohmann::json report = readJson(folder / "work/boundary.report.json");
  EXPECT_EQ(report["surfaces"][0]["warnings"].size(), 1u);
  EXPECT_EQ(report["surfaces"][1]["warnings"].size(), 3u);
  EXPECT_EQ(report["surfaces"][1]["box_hits"], 121 * 121);
  EXPECT_EQ(report["surfaces"][1]["angle_rejections"], 121 * 121);
  EXPECT_EQ(report["counts"]["free"], 146410);
  // A sliding surface always gets its distance grid, even if it restricts nothing.
  EXPECT_TRUE(std::filesystem::exists(folder / "work/inward.sdf.vdb"));
}

void expectFailureNaming(const std::string& command, const std::filesystem::path& work,
                         const std::vector<std::string>& culprits) {
  const auto run = runCommand(command);
  EXPECT_EQ(run.exitCode, 1) << run.output;
  for (const auto& culprit : culprits) EXPECT_NE(run.output.find(culprit), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(work / "boundary.h5")) << command;
  EXPECT_FALSE(std::filesystem::exists(work / "boundary.report.json")) << command;
}

TEST(BoundaryStage, BadInputFailsNamingTheCulpritAndWritesNothing) {
  const auto folder = scratchFolder();
  const std::string head = "boundary:\n  surfaces:\n    - ";
  const struct {
    std::string boundary;
    std::vector<std::string> culprits;
  } cases[] = {
      {head + "{surface: bone, kind: sliding, placement: external}\n",
       {"model.yaml:11:", "boundary.surfaces[0].surface: no surface named 'bone'"}},
      {head + "{surface: skull, kind: glued, placement: external}\n",
       {"boundary.surfaces[0].kind: unknown kind 'glued' (known: rigid, sliding)"}},
      {head + "{surface: skull, kind: rigid, placement: beside}\n",
       {"boundary.surfaces[0].placement: unknown placement"}},
      {head + "{surface: skull, kind: sliding, placement: external, max_angle: 0}\n",
       {"boundary.surfaces[0].max_angle: must lie in (0, 180) degrees, got 0"}},
      {head + "{surface: skull, kind: sliding, placement: external, max_angle: 180}\n",
       {"boundary.surfaces[0].max_angle: must lie in (0, 180) degrees, got 180"}},
      {head + "{surface: skull, kind: sliding, placement: internal, max_angle: 45}\n",
       {"boundary.surfaces[0].max_angle: only external surfaces have an angle threshold"}},
      {"boundary:\n  rigid_regions:\n    - {name: top, surface: skin_top, inside: parity}\n",
       {"rigid region 'top'", "surface 'skin_top' is not closed", "skin_top.ply", "inside: winding"}},
      {"boundary:\n  rigid_regions:\n    - {name: top, surface: skin_top, inside: odd}\n",
       {"boundary.rigid_regions[0].inside", "'odd' is not one of auto, parity, winding"}},
      {"boundary:\n  rigid_regions:\n    - {name: top, box: {min: [0, 0, 0], max: [1, 1, 1]}, inside: winding}\n",
       {"boundary.rigid_regions[0].inside", "only a region given by a surface"}},
      {"", {"model.yaml: no boundary: section"}},
  };
  // Every case has the same volumes and grid, so one voxelise run serves them all.
  const auto work = folder / "work";
  const auto model = writeModel(folder, head + "{surface: skull, kind: sliding, placement: external}\n");
  ASSERT_EQ(runCommand(stageCommand("voxelise", work, "", model.string())).exitCode, 0);
  for (const auto& c : cases) {
    const auto bad = writeModel(folder, c.boundary);
    expectFailureNaming(stageCommand("boundary", work, "", bad.string()), work, c.culprits);
  }
  // Without the voxelise stage's output.
  writeModel(folder, head + "{surface: skull, kind: sliding, placement: external}\n");
  expectFailureNaming(stageCommand("boundary", folder / "empty", "", model.string()), folder / "empty",
                      {"elements.h5", "hexflesh-voxelise"});
  const auto help = runCommand(test::executable("boundary", "hexflesh-boundary") + " --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("boundary.h5"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--chunk"), std::string::npos) << help.output;
}

TEST(BoundaryStage, ARigidRegionOfAnOpenSurfaceHoldsTheNodesOfTheClosedOne) {
  // A tall box over part of the block, once closed and once without its lid (far above the block):
  // by winding numbers the open one holds the nodes the closed one holds by parity.
  const auto folder = scratchFolder();
  const SurfaceMesh box = test::makeBox({10.2, 20.2, -1}, {30.3, 40.3, 100});
  SurfaceMesh lidless = box;
  lidless.triangles.erase(lidless.triangles.begin() + 2, lidless.triangles.begin() + 4);  // the face at z = 100
  test::writeObj(box, (folder / "closed.obj").string());
  test::writeObj(lidless, (folder / "lidless.obj").string());
  ASSERT_GT(analyseTopology(lidless).boundaryEdges, 0);
  const std::string surfaces =
      "  closed: " + (folder / "closed.obj").string() + "\n  lidless: " + (folder / "lidless.obj").string() + "\n";
  std::vector<Nodes> held;
  for (const char* region : {"closed", "lidless"}) {
    const auto work = folder / region;
    std::filesystem::create_directories(work);
    const auto model = writeModel(
        work, std::string("boundary:\n  rigid_regions:\n    - {name: r, surface: ") + region + "}\n", surfaces);
    ASSERT_EQ(runCommand(stageCommand("voxelise", work, "", model.string())).exitCode, 0);
    const auto run = runCommand(stageCommand("boundary", work, "", model.string()));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    held.push_back(readNodes(work / "boundary.h5"));
  }
  EXPECT_EQ(held[0].kind, held[1].kind);
  EXPECT_EQ(held[0].region, held[1].region);
  // The region holds what lies in its footprint: 40 x 40 nodes of 0.5 mm, 10 layers through the block.
  EXPECT_EQ(std::count(held[0].kind.begin(), held[0].kind.end(), std::uint8_t{1}), 40 * 40 * 10);
}

}  // namespace
}  // namespace hexflesh
