// The voxelise stage executable end to end: outputs, cache, determinism, bad input.
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::scratchFolder;

const std::string kVoxelise = test::executable("voxelise", "hexflesh-voxelise");
const std::string kSkinBlock = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/model.yaml";

std::string voxeliseCommand(const std::string& model, const std::filesystem::path& work,
                            const std::string& extra = "") {
  return kVoxelise + " --model " + model + " --work " + work.string() + " " + extra;
}

std::string fileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Every active value of every grid in a .vdb file, keyed by grid name and voxel.
std::map<std::string, std::map<std::array<int, 3>, double>> gridValues(const std::filesystem::path& path) {
  initialiseOpenVdb();
  openvdb::io::File file(path.string());
  file.open();
  std::map<std::string, std::map<std::array<int, 3>, double>> values;
  const openvdb::GridPtrVecPtr grids = file.getGrids();
  for (const auto& base : *grids) {
    auto& grid = values[base->getName()];
    if (auto floats = openvdb::gridPtrCast<openvdb::FloatGrid>(base))
      for (auto it = floats->cbeginValueOn(); it; ++it)
        grid[{it.getCoord().x(), it.getCoord().y(), it.getCoord().z()}] = *it;
    if (auto ints = openvdb::gridPtrCast<openvdb::Int32Grid>(base))
      for (auto it = ints->cbeginValueOn(); it; ++it)
        grid[{it.getCoord().x(), it.getCoord().y(), it.getCoord().z()}] = *it;
  }
  return values;
}

TEST(VoxeliseStage, SkinBlockGivesThePapersCountsAndACompleteReport) {
  const auto work = scratchFolder();
  const auto run = runCommand(voxeliseCommand(kSkinBlock, work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  Provenance provenance;
  const VoxelModel model = readVoxelModel(work / "elements.h5", &provenance);
  EXPECT_EQ(model.elements.voxel.size(), 129600u);
  EXPECT_EQ(model.nodeIndex.size(), 146410u);
  EXPECT_EQ(provenance.stage, "voxelise");
  EXPECT_EQ(provenance.inputHash.size(), 32u);
  // Every element's weights sum to 1; the muscle's weights add up to the samples inside the capsule
  // the mesh approximates (axis from x = 11 to 49 at y = 30, z = 1.5, radius 1), counted by brute force.
  double muscle = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) {
    EXPECT_NEAR(model.voxels.volumeWeights[2 * row] + model.voxels.volumeWeights[2 * row + 1], 1.0, 1e-12);
    muscle += model.voxels.volumeWeights[2 * row + 1] * model.voxels.insideSamples[row];
  }
  std::int64_t insideCapsule = 0;
  for (int i = 18 * 4; i < 102 * 4; ++i)
    for (int j = 56 * 4; j < 64 * 4; ++j)
      for (int k = 0; k < 9 * 4; ++k) {
        const Eigen::Vector3d p((i + 0.5) * 0.125, (j + 0.5) * 0.125, (k + 0.5) * 0.125);
        const double along = std::clamp(p.x(), 11.0, 49.0);
        insideCapsule += (p - Eigen::Vector3d(along, 30.0, 1.5)).norm() < 1.0;
      }
  EXPECT_NEAR(muscle, insideCapsule, 0.015 * insideCapsule);  // the mesh is a 32-gon tube
  std::ifstream reportFile(work / "voxelise.report.json");
  const auto report = nlohmann::json::parse(reportFile);
  EXPECT_EQ(report["counts"]["elements"], 129600);
  EXPECT_EQ(report["input_hash"], provenance.inputHash);
  EXPECT_GT(report["peak_rss_bytes"].get<double>(), 0);
  for (const char* phase : {"load_meshes", "plan", "trace", "number", "write", "total"})
    EXPECT_TRUE(report["seconds"].contains(phase)) << phase;
  const auto grids = gridValues(work / "voxels.vdb");
  EXPECT_EQ(grids.at("fraction").size(), 129600u);
  EXPECT_EQ(grids.at("element_index").size(), 129600u);
  EXPECT_EQ(grids.at("element_index").at({0, 0, 0}), 0);
  EXPECT_TRUE(grids.count("weight.muscle"));
}

TEST(VoxeliseStage, SecondRunIsSkippedUntilForcedOrAnInputChanges) {
  const auto folder = scratchFolder();
  test::copyExample("skin_block", folder);
  const std::string model = (folder / "model.yaml").string();
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(voxeliseCommand(model, work)).exitCode, 0);
  const auto again = runCommand(voxeliseCommand(model, work));
  EXPECT_EQ(again.exitCode, 0);
  EXPECT_NE(again.output.find("up to date"), std::string::npos) << again.output;
  const auto forced = runCommand(voxeliseCommand(model, work, "--force"));
  EXPECT_EQ(forced.output.find("up to date"), std::string::npos) << forced.output;
  // A material change is not an input of voxelisation; a mesh change is.
  std::string yaml = fileBytes(folder / "model.yaml");
  yaml.replace(yaml.find("material: hypodermis"), 20, "material: dermis    ");
  test::writeText(folder / "model.yaml", yaml);
  EXPECT_NE(runCommand(voxeliseCommand(model, work)).output.find("up to date"), std::string::npos);
  std::string muscle = fileBytes(folder / "muscle.ply");
  muscle.replace(muscle.find("\n10 30 1.5\n"), 12, "\n10.1 30 1.5\n");  // move the muscle's tip
  test::writeText(folder / "muscle.ply", muscle);
  const auto changed = runCommand(voxeliseCommand(model, work));
  EXPECT_EQ(changed.exitCode, 0) << changed.output;
  EXPECT_EQ(changed.output.find("up to date"), std::string::npos) << changed.output;
}

TEST(VoxeliseStage, OneAndTwoThreadsWriteIdenticalTablesAndGrids) {
  const auto folder = scratchFolder();
  ASSERT_EQ(runCommand(voxeliseCommand(kSkinBlock, folder / "one", "--threads 1")).exitCode, 0);
  ASSERT_EQ(runCommand(voxeliseCommand(kSkinBlock, folder / "two", "--threads 2")).exitCode, 0);
  // The HDF5 files carry no times, so equal tables are equal files.
  EXPECT_EQ(fileBytes(folder / "one/elements.h5"), fileBytes(folder / "two/elements.h5"));
  EXPECT_EQ(gridValues(folder / "one/voxels.vdb"), gridValues(folder / "two/voxels.vdb"));
}

TEST(VoxeliseStage, ChunksMergeIntoTheWholeModel) {
  const auto folder = scratchFolder();
  ASSERT_EQ(runCommand(voxeliseCommand(kSkinBlock, folder)).exitCode, 0);
  const VoxelModel whole = readVoxelModel(folder / "elements.h5");
  std::vector<VoxelModel> chunks;
  for (int c = 0; c < 4; ++c) {
    const auto run = runCommand(voxeliseCommand(kSkinBlock, folder, "--chunk " + std::to_string(c) + "/4"));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    chunks.push_back(readVoxelModel(folder / ("chunk-" + std::to_string(c) + "-of-4") / "elements.h5"));
  }
  const VoxelModel merged = mergeVoxelModels(chunks);
  EXPECT_EQ(merged.voxels.index, whole.voxels.index);
  EXPECT_EQ(merged.voxels.volumeWeights, whole.voxels.volumeWeights);
  EXPECT_EQ(merged.elements.nodes, whole.elements.nodes);
  EXPECT_EQ(merged.nodeIndex, whole.nodeIndex);
}

/// A box whose faces lie a quarter, a half or three quarters into the voxels of a cuboid grid with an
/// origin away from zero (docs/formats.md, "Grid frame"): with 4 samples per axis every voxel's sampled
/// fraction is then its exact volume fraction, the product of the box's overlap with it along each axis.
/// The grid has 19 × 12 × 21 voxels: several tiles along every axis, the last ones partial.
struct QuarterBox {
  static constexpr double kOrigin[3] = {-1.0, 2.0, 0.5}, kSize[3] = {0.5, 0.75, 0.25};
  static constexpr double kLow[3] = {1.25, 2.5, 0.75}, kHigh[3] = {18.75, 11.5, 20.25};  ///< in voxels
  static constexpr std::int32_t kVoxels[3] = {19, 12, 21};

  /// The box's share of voxel (i, j, k)'s volume.
  static double fraction(const std::array<std::int32_t, 3>& v) {
    double share = 1;
    for (int a = 0; a < 3; ++a)
      share *= std::max(0.0, std::min(v[a] + 1.0, kHigh[a]) - std::max(double(v[a]), kLow[a]));
    return share;
  }
  /// Voxelises the box into `work`; the model.yaml goes into `folder`.
  static void voxelise(const std::filesystem::path& folder, const std::filesystem::path& work) {
    Eigen::Vector3d low, high;
    for (int a = 0; a < 3; ++a) {
      low[a] = kOrigin[a] + kLow[a] * kSize[a];
      high[a] = kOrigin[a] + kHigh[a] * kSize[a];
    }
    test::writeObj(test::makeBox(low, high), (folder / "box.obj").string());
    test::writeText(folder / "model.yaml",
                    "units: {length: mm, time: ms, mass: g}\nsurfaces:\n  skin: box.obj\nvolumes:\n"
                    "  - {name: skin, level: 0, surfaces: [skin], material: dermis}\n"
                    "grid: {voxel_size: [0.5, 0.75, 0.25], samples_per_axis: 4, min_inside_fraction: 0.5, "
                    "origin: [-1, 2, 0.5]}\n");
    const auto run = runCommand(voxeliseCommand((folder / "model.yaml").string(), work));
    ASSERT_EQ(run.exitCode, 0) << run.output;
  }
};

/// docs/formats.md's storage order written out from the text: tiles of 8³ in x-major order (z
/// fastest) over the lattice's tiles per axis, then 64·(i mod 8) + 8·(j mod 8) + (k mod 8) in the tile.
std::uint64_t documentedTileOrder(const std::array<std::int64_t, 3>& tiles, const std::array<std::int32_t, 3>& p) {
  const std::uint64_t tile = (std::uint64_t(p[0] / 8) * tiles[1] + std::uint64_t(p[1] / 8)) * tiles[2] + p[2] / 8;
  return tile * 512 + 64 * (p[0] % 8) + 8 * (p[1] % 8) + (p[2] % 8);
}

/// Rows of an N × 3 int32 dataset of elements.h5, read as stored (not through readVoxelModel, whose
/// checks share the library's idea of tile order).
std::vector<std::array<std::int32_t, 3>> indexRows(const TableFile& file, const std::string& name) {
  const std::vector<std::int32_t> flat = file.read<std::int32_t>(name);
  std::vector<std::array<std::int32_t, 3>> rows(flat.size() / 3);
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = {flat[3 * r], flat[3 * r + 1], flat[3 * r + 2]};
  return rows;
}

TEST(VoxeliseStage, ElementsVoxelsAndNodesAreNumberedInTheDocumentedTileOrder) {
  const auto folder = scratchFolder();
  QuarterBox::voxelise(folder, folder / "work");
  const TableFile file(folder / "work" / "elements.h5", TableFile::Mode::Read);
  const std::array<std::int64_t, 3> voxelTiles{3, 2, 3}, nodeTiles{3, 2, 3};  // 19 × 12 × 21 voxels, one node more
  // The elements are exactly the voxels with more than half their volume inside, element e the e-th of
  // them in the documented order.
  std::vector<std::array<std::int32_t, 3>> expected;
  for (std::int32_t i = 0; i < QuarterBox::kVoxels[0]; ++i)
    for (std::int32_t j = 0; j < QuarterBox::kVoxels[1]; ++j)
      for (std::int32_t k = 0; k < QuarterBox::kVoxels[2]; ++k)
        if (QuarterBox::fraction({i, j, k}) > 0.5) expected.push_back({i, j, k});
  std::sort(expected.begin(), expected.end(), [&](const auto& a, const auto& b) {
    return documentedTileOrder(voxelTiles, a) < documentedTileOrder(voxelTiles, b);
  });
  ASSERT_EQ(indexRows(file, "elements/index"), expected);
  const auto voxels = indexRows(file, "voxels/index"), nodes = indexRows(file, "nodes/index");
  for (std::size_t row = 1; row < voxels.size(); ++row)
    ASSERT_LT(documentedTileOrder(voxelTiles, voxels[row - 1]), documentedTileOrder(voxelTiles, voxels[row]))
        << "voxel row " << row;
  for (std::size_t node = 1; node < nodes.size(); ++node)
    ASSERT_LT(documentedTileOrder(nodeTiles, nodes[node - 1]), documentedTileOrder(nodeTiles, nodes[node]))
        << "node " << node;
  // Corners in VTK order: node ids point at the voxel index plus the documented offsets.
  const std::vector<std::int32_t> corners = file.read<std::int32_t>("elements/nodes");
  const int offsets[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  ASSERT_EQ(corners.size(), 8 * expected.size());
  for (std::size_t e = 0; e < expected.size(); ++e)
    for (int c = 0; c < 8; ++c)
      ASSERT_EQ(nodes.at(std::size_t(corners[8 * e + c])),
                (std::array<std::int32_t, 3>{expected[e][0] + offsets[c][0], expected[e][1] + offsets[c][1],
                                             expected[e][2] + offsets[c][2]}))
          << "element " << e << " corner " << c;
}

TEST(VoxeliseStage, VoxelGridsCentreVoxelsOnTheFrameAndHoldExactVolumeFractions) {
  const auto folder = scratchFolder();
  QuarterBox::voxelise(folder, folder / "work");
  initialiseOpenVdb();
  openvdb::io::File file((folder / "work" / "voxels.vdb").string());
  file.open();
  const auto fraction = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("fraction"));
  const auto elementIndex = openvdb::gridPtrCast<openvdb::Int32Grid>(file.readGrid("element_index"));
  ASSERT_TRUE(fraction && elementIndex);
  for (const openvdb::GridBase* grid : {static_cast<const openvdb::GridBase*>(fraction.get()),
                                        static_cast<const openvdb::GridBase*>(elementIndex.get())}) {
    EXPECT_EQ(grid->voxelSize(), openvdb::Vec3d(0.5, 0.75, 0.25)) << grid->getName();
    // Voxel (i, j, k)'s centre at origin + (i + ½, j + ½, k + ½)∘size.
    for (const openvdb::Coord ijk : {openvdb::Coord(0, 0, 0), openvdb::Coord(18, 11, 20), openvdb::Coord(3, 7, 12)})
      EXPECT_EQ(grid->indexToWorld(ijk), openvdb::Vec3d(-1.0 + (ijk.x() + 0.5) * 0.5, 2.0 + (ijk.y() + 0.5) * 0.75,
                                                        0.5 + (ijk.z() + 0.5) * 0.25))
          << grid->getName() << " " << ijk;
  }
  // Known voxels: inside, on one face (¾, ½ or ¼ of it inside), on an edge, at a corner.
  const auto at = [&](int i, int j, int k) { return fraction->tree().getValue(openvdb::Coord(i, j, k)); };
  EXPECT_EQ(at(9, 6, 10), 1.0f);
  EXPECT_EQ(at(1, 6, 10), 0.75f);
  EXPECT_EQ(at(9, 11, 10), 0.5f);
  EXPECT_EQ(at(9, 6, 0), 0.25f);
  EXPECT_EQ(at(18, 2, 10), 0.375f);
  EXPECT_EQ(at(1, 2, 20), 0.09375f);
  // Every voxel with some of the box is active with its volume fraction, and an element exactly when
  // more than half of it is inside; no other voxel is active.
  const auto elementVoxels =
      indexRows(TableFile(folder / "work" / "elements.h5", TableFile::Mode::Read), "elements/index");
  std::size_t occupied = 0, elements = 0;
  for (std::int32_t i = 0; i < QuarterBox::kVoxels[0]; ++i)
    for (std::int32_t j = 0; j < QuarterBox::kVoxels[1]; ++j)
      for (std::int32_t k = 0; k < QuarterBox::kVoxels[2]; ++k) {
        const double share = QuarterBox::fraction({i, j, k});
        const openvdb::Coord ijk(i, j, k);
        EXPECT_EQ(fraction->tree().isValueOn(ijk), share > 0) << ijk;
        EXPECT_EQ(fraction->tree().getValue(ijk), float(share)) << ijk;
        EXPECT_EQ(elementIndex->tree().isValueOn(ijk), share > 0.5) << ijk;
        occupied += share > 0;
        if (share <= 0.5) continue;
        const std::int32_t e = elementIndex->tree().getValue(ijk);
        ASSERT_GE(e, 0) << ijk;
        EXPECT_EQ(elementVoxels.at(std::size_t(e)), (std::array<std::int32_t, 3>{i, j, k}));
        ++elements;
      }
  EXPECT_EQ(fraction->activeVoxelCount(), openvdb::Index64(occupied));
  EXPECT_EQ(elementIndex->activeVoxelCount(), openvdb::Index64(elements));
  EXPECT_EQ(elementIndex->background(), -1);
}

/// A work folder holds no file after a failed run.
void expectFailureNaming(const std::string& command, const std::filesystem::path& work,
                         const std::vector<std::string>& culprits) {
  const auto run = runCommand(command);
  EXPECT_NE(run.exitCode, 0) << run.output;
  for (const auto& culprit : culprits) EXPECT_NE(run.output.find(culprit), std::string::npos) << run.output;
  EXPECT_TRUE(!std::filesystem::exists(work) || std::filesystem::is_empty(work)) << "files left in " << work;
}

TEST(VoxeliseStage, BadInputFailsNamingTheCulpritAndLeavesNoOutput) {
  const auto folder = scratchFolder();
  const auto write = [&](const std::string& name, const std::string& surfaces, const std::string& inside = "") {
    test::writeText(folder / name, "units: {length: mm, time: ms, mass: g}\nsurfaces:\n" + surfaces +
                                       "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: dermis" +
                                       inside + "}\ngrid: {voxel_size: 0.5}\n");
    return (folder / name).string();
  };
  const SurfaceMesh box = test::makeBox({0, 0, 0}, {2, 2, 2});
  test::writeObj(box, folder / "box.obj");
  SurfaceMesh lidless = box;
  lidless.triangles.resize(lidless.triangles.size() - 2);  // one face missing: 4 boundary edges, 1 hole
  test::writeObj(lidless, folder / "lidless.obj");
  const std::string open = write("open.yaml", "  skin: lidless.obj\n", ", inside: parity");
  expectFailureNaming(
      voxeliseCommand(open, folder / "w1"), folder / "w1",
      {"volume 'skin'", "surface 'skin'", "lidless.obj", "4 boundary edges in 1 holes", "inside: parity"});
  const std::string unknown = write("unknown.yaml", "  skin: box.obj\n", ", inside: sometimes");
  expectFailureNaming(voxeliseCommand(unknown, folder / "w6"), folder / "w6",
                      {"unknown.yaml", "volumes[0].inside", "'sometimes'", "auto, parity, winding"});
  test::writeText(folder / "empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string empty = write("empty.yaml", "  skin: empty.obj\n", ", inside: winding");
  expectFailureNaming(voxeliseCommand(empty, folder / "w7"), folder / "w7",
                      {"volume 'skin'", "surface 'skin'", "empty.obj"});
  const std::string missing = write("missing.yaml", "  skin: nowhere.obj\n");
  expectFailureNaming(voxeliseCommand(missing, folder / "w2"), folder / "w2",
                      {"missing.yaml:3", "surfaces.skin", "nowhere.obj"});
  test::writeText(folder / "nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  const std::string nan = write("nan.yaml", "  skin: nan.obj\n");
  expectFailureNaming(voxeliseCommand(nan, folder / "w3"), folder / "w3", {"nan.obj", "non-finite"});
  const std::string good = write("good.yaml", "  skin: box.obj\n");
  expectFailureNaming(voxeliseCommand(good, folder / "w4", "--chunk 9/4"), folder / "w4", {"--chunk '9/4'"});
  expectFailureNaming(voxeliseCommand(good, folder / "w5", "--chunk 5/8"), folder / "w5", {"more chunks than tiles"});
}

TEST(VoxeliseStage, AnOpenSurfaceGoesByWindingNumbersAndTheMeshReportSaysWhy) {
  const auto folder = scratchFolder();
  SurfaceMesh sphere = test::makeSphere({0, 0, 0}, 5.0, 4);
  const SurfaceMesh closed = sphere;
  sphere.triangles.erase(sphere.triangles.begin() + 17);
  test::writeObj(sphere, folder / "holed.obj");
  test::writeObj(closed, folder / "closed.obj");
  const auto model = [&](const std::string& name, const std::string& file) {
    test::writeText(folder / name, "units: {length: mm, time: ms, mass: g}\nsurfaces:\n  skin: " + file +
                                       "\nvolumes:\n  - {name: skin, level: 0, surfaces: [skin], material: dermis}\n"
                                       "grid: {voxel_size: 0.5}\n");
    return (folder / name).string();
  };
  const auto check = runCommand(voxeliseCommand(model("holed.yaml", "holed.obj"), folder / "w", "--check-meshes"));
  ASSERT_EQ(check.exitCode, 0) << check.output;
  EXPECT_NE(check.output.find("3 boundary edges in 1 holes"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("inside by winding (auto: surface 'skin' is not clean)"), std::string::npos)
      << check.output;
  EXPECT_FALSE(std::filesystem::exists(folder / "w")) << "--check-meshes wrote into the work folder";

  ASSERT_EQ(runCommand(voxeliseCommand(model("holed.yaml", "holed.obj"), folder / "holed")).exitCode, 0);
  ASSERT_EQ(runCommand(voxeliseCommand(model("closed.yaml", "closed.obj"), folder / "closed")).exitCode, 0);
  std::ifstream reportFile(folder / "holed" / "voxelise.report.json");
  const auto report = nlohmann::json::parse(reportFile);
  const auto& surface = report["meshes"]["surfaces"][0];
  EXPECT_EQ(surface["boundary_edges"], 3);
  EXPECT_EQ(surface["holes"], 1);
  EXPECT_EQ(surface["inside"], "winding");
  EXPECT_EQ(report["meshes"]["volumes"][0]["inside"], "winding");
  // A hole of one triangle (about 0.03 mm²) changes the elements of the closed sphere's by a
  // voxel (0.125 mm³) at most where w dips near it.
  const VoxelModel holed = readVoxelModel(folder / "holed" / "elements.h5");
  const VoxelModel whole = readVoxelModel(folder / "closed" / "elements.h5");
  EXPECT_EQ(holed.volumeByWinding, std::vector<std::uint8_t>{1});  // recorded for the later stages
  EXPECT_EQ(whole.volumeByWinding, std::vector<std::uint8_t>{0});
  EXPECT_LE(std::abs(double(holed.elements.voxel.size()) - double(whole.elements.voxel.size())), 1.0);
  EXPECT_GT(whole.elements.voxel.size(), 3000u);
}

}  // namespace
}  // namespace hexflesh
