// The fibres stage executable end to end on the skin block: its muscle is a straight capsule along x.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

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

const std::string& kSkinBlock = test::kSkinBlockModel;

struct Fibres {
  std::vector<std::int32_t> index;  ///< K × 3 element grid indices
  std::vector<double> weight, direction;
  std::vector<std::uint8_t> source;
};

Fibres readFibres(const std::filesystem::path& path) {
  const TableFile file(path, TableFile::Mode::Read);
  return {file.read<std::int32_t>("muscles/muscle/element_index"), file.read<double>("muscles/muscle/weight"),
          file.read<double>("muscles/muscle/direction"), file.read<std::uint8_t>("muscles/muscle/source")};
}

TEST(FibresStage, StraightTubeFibresLieWithinATenthOfADegreeOfItsAxis) {
  const auto work = scratchFolder();
  ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
  const auto run = runCommand(stageCommand("fibres", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const Fibres fibres = readFibres(work / "fibres.h5");
  const VoxelModel model = readVoxelModel(work / "elements.h5");
  ASSERT_GT(fibres.weight.size(), 1000u);
  double muscleWeight = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row)
    muscleWeight += model.voxels.volumeWeights[2 * row + 1];
  double listed = 0;
  for (std::size_t k = 0; k < fibres.weight.size(); ++k) {
    listed += fibres.weight[k];
    EXPECT_GT(fibres.weight[k], 0.0);
    ASSERT_NE(fibres.source[k], 2) << "element without a direction";
    const double angle = std::acos(std::min(1.0, std::abs(fibres.direction[3 * k]))) * 180.0 / M_PI;
    EXPECT_LT(angle, 0.1) << "element (" << fibres.index[3 * k] << ", " << fibres.index[3 * k + 1] << ", "
                          << fibres.index[3 * k + 2] << ")";
  }
  EXPECT_NEAR(listed, muscleWeight, 1e-9);  // every element the muscle owns part of is listed
}

TEST(FibresStage, ThreadsAndChunksGiveTheSameFibres) {
  const auto folder = scratchFolder();
  for (const char* threads : {"1", "2"}) {
    const auto work = folder / threads;
    ASSERT_EQ(runCommand(stageCommand("voxelise", work)).exitCode, 0);
    ASSERT_EQ(runCommand(stageCommand("fibres", work, std::string("--threads ") + threads)).exitCode, 0);
  }
  const Fibres one = readFibres(folder / "1/fibres.h5"), two = readFibres(folder / "2/fibres.h5");
  EXPECT_EQ(one.direction, two.direction);
  EXPECT_EQ(one.weight, two.weight);
  // Chunks: each owned element's direction is bitwise the whole run's.
  std::map<std::array<std::int32_t, 3>, std::array<double, 3>> whole;
  for (std::size_t k = 0; k < one.weight.size(); ++k)
    whole[{one.index[3 * k], one.index[3 * k + 1], one.index[3 * k + 2]}] = {
        one.direction[3 * k], one.direction[3 * k + 1], one.direction[3 * k + 2]};
  std::size_t compared = 0;
  for (int c = 0; c < 3; ++c) {
    const std::string spec = "--chunk " + std::to_string(c) + "/3";
    ASSERT_EQ(runCommand(stageCommand("voxelise", folder / "1", spec)).exitCode, 0);
    const auto run = runCommand(stageCommand("fibres", folder / "1", spec));
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const Fibres chunk = readFibres(folder / "1" / ("chunk-" + std::to_string(c) + "-of-3") / "fibres.h5");
    for (std::size_t k = 0; k < chunk.weight.size(); ++k) {
      const auto it = whole.find({chunk.index[3 * k], chunk.index[3 * k + 1], chunk.index[3 * k + 2]});
      ASSERT_NE(it, whole.end());
      EXPECT_EQ(it->second, (std::array<double, 3>{chunk.direction[3 * k], chunk.direction[3 * k + 1],
                                                   chunk.direction[3 * k + 2]}));
      ++compared;
    }
  }
  EXPECT_GE(compared, whole.size());  // halos overlap, so at least every element once
}

TEST(FibresStage, MissingVoxelisationOrNurbsFailsClearly) {
  const auto folder = scratchFolder();
  const auto missing = runCommand(stageCommand("fibres", folder / "empty"));
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.output.find("elements.h5: missing; run hexflesh-voxelise"), std::string::npos) << missing.output;
  std::ifstream in(kSkinBlock);
  std::string yaml((std::istreambuf_iterator<char>(in)), {});
  yaml.replace(yaml.find(", nurbs: muscle.nurbs"), 21, "");
  test::copyExample("skin_block", folder);
  test::writeText(folder / "model.yaml", yaml);
  const auto noNurbs = runCommand(stageCommand("fibres", folder / "work", "", (folder / "model.yaml").string()));
  EXPECT_NE(noNurbs.exitCode, 0);
  EXPECT_NE(noNurbs.output.find("muscle 'muscle' has no NURBS file"), std::string::npos) << noNurbs.output;
  EXPECT_FALSE(std::filesystem::exists(folder / "work" / "fibres.h5"));
}

/// A copy of the skin block whose muscle takes its fibres from a harmonic field between `origin` and
/// `insertion` (model.yaml spellings); returns its model.yaml.
std::filesystem::path harmonicSkinBlock(const std::filesystem::path& folder, const std::string& origin,
                                        const std::string& insertion) {
  std::ifstream in(kSkinBlock);
  std::string yaml((std::istreambuf_iterator<char>(in)), {});
  const std::string nurbs = ", nurbs: muscle.nurbs";
  yaml.replace(yaml.find(nurbs), nurbs.size(),
               ", fibres: harmonic, origin: '" + origin + "', insertion: '" + insertion + "'");
  test::copyExample("skin_block", folder);
  test::writeText(folder / "model.yaml", yaml);
  return folder / "model.yaml";
}

TEST(FibresStage, HarmonicFieldFibresRunAlongTheCapsuleAndIgnoreChunks) {
  // The capsule runs along x from 10 to 50 mm: origin at one cap, insertion at the other.
  const auto folder = scratchFolder();
  const auto model = harmonicSkinBlock(folder, "box:0,0,0,11,60,60", "box:49,0,0,60,60,60").string();
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stageCommand("voxelise", work, "", model)).exitCode, 0);
  const auto run = runCommand(stageCommand("fibres", work, "", model));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("harmonic field on"), std::string::npos) << run.output;
  const Fibres fibres = readFibres(work / "fibres.h5");
  ASSERT_GT(fibres.weight.size(), 1000u);
  double sum = 0, largest = 0;
  for (std::size_t k = 0; k < fibres.weight.size(); ++k) {
    ASSERT_EQ(fibres.source[k], 0) << "element without a direction from the field";
    const double angle = std::acos(std::min(1.0, std::abs(fibres.direction[3 * k]))) * 180.0 / M_PI;
    sum += angle;
    // Away from the rounded caps the field is linear along the axis.
    const double x = 0.5 * (fibres.index[3 * k] + 0.5);
    if (x > 14 && x < 46) largest = std::max(largest, angle);
  }
  // At the rounded caps, within a cell or two of the surface, the cells' staircase bends the gradient
  // (HarmonicFibreField.h): 2° on average over all elements of this 1 mm thin capsule, measured.
  EXPECT_LT(sum / double(fibres.weight.size()), 2.5);
  EXPECT_LT(largest, 0.5);
  // The field depends on the muscle and the grid's voxel size alone: a chunk's elements get the bits
  // of the whole run.
  std::map<std::array<std::int32_t, 3>, std::array<double, 3>> whole;
  for (std::size_t k = 0; k < fibres.weight.size(); ++k)
    whole[{fibres.index[3 * k], fibres.index[3 * k + 1], fibres.index[3 * k + 2]}] = {
        fibres.direction[3 * k], fibres.direction[3 * k + 1], fibres.direction[3 * k + 2]};
  ASSERT_EQ(runCommand(stageCommand("voxelise", work, "--chunk 1/2", model)).exitCode, 0);
  ASSERT_EQ(runCommand(stageCommand("fibres", work, "--chunk 1/2 --threads 1", model)).exitCode, 0);
  const Fibres chunk = readFibres(work / "chunk-1-of-2" / "fibres.h5");
  ASSERT_GT(chunk.weight.size(), 100u);
  for (std::size_t k = 0; k < chunk.weight.size(); ++k)
    EXPECT_EQ(whole.at({chunk.index[3 * k], chunk.index[3 * k + 1], chunk.index[3 * k + 2]}),
              (std::array<double, 3>{chunk.direction[3 * k], chunk.direction[3 * k + 1], chunk.direction[3 * k + 2]}));
}

TEST(FibresStage, HarmonicRegionsThatMissTheMuscleFailNamingIt) {
  const auto folder = scratchFolder();
  const auto model = harmonicSkinBlock(folder, "box:100,100,100,110,110,110", "box:49,0,0,60,60,60").string();
  ASSERT_EQ(runCommand(stageCommand("voxelise", folder / "work", "", model)).exitCode, 0);
  const auto run = runCommand(stageCommand("fibres", folder / "work", "", model));
  EXPECT_NE(run.exitCode, 0);
  EXPECT_NE(run.output.find("muscle 'muscle'"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("does not touch the muscle"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(folder / "work" / "fibres.h5"));
}

/// A skin box (20 × 6 × 4 mm, 0.5 mm voxels) holding one harmonic muscle made of two separate boxes on
/// voxel faces: piece A (x 2…10) holds the origin (its face x = 2) and the insertion (x = 10); piece B
/// (x 13…18, 320 voxels) touches neither, so its field cells get no value (HarmonicFibreField.h) and
/// its samples no direction. Returns the model.yaml.
std::filesystem::path muscleWithAPieceWithoutFibres(const std::filesystem::path& folder) {
  test::writeObj(test::makeBox({0, 0, 0}, {20, 6, 4}, "skin"), (folder / "skin.obj").string());
  SurfaceMesh muscle = test::makeBox({2, 1, 1}, {10, 5, 3}, "muscle");
  const SurfaceMesh loose = test::makeBox({13, 1, 1}, {18, 5, 3});
  const auto offset = std::int32_t(muscle.vertices.size());
  muscle.vertices.insert(muscle.vertices.end(), loose.vertices.begin(), loose.vertices.end());
  for (const auto& t : loose.triangles) muscle.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  test::writeObj(muscle, (folder / "muscle.obj").string());
  test::writeText(folder / "model.yaml",
                  "units: {length: mm, time: ms, mass: g}\nsurfaces: {skin: skin.obj, muscle: muscle.obj}\n"
                  "volumes:\n  - {name: skin, level: 0, surfaces: [skin], material: dermis}\n"
                  "  - {name: muscle, level: 1, surfaces: [muscle], material: muscle, muscle: {max_active_stress: "
                  "0.1, fibres: harmonic, origin: 'box:1.9,0.9,0.9,2.1,5.1,3.1', insertion: "
                  "'box:9.9,0.9,0.9,10.1,5.1,3.1'}}\n"
                  "grid: {voxel_size: 0.5}\n");
  return folder / "model.yaml";
}

TEST(FibresStage, ElementsWithoutADirectionAreCountedInAWarningStoredAsSource2AndLeftPassiveByAssemble) {
  const auto folder = scratchFolder();
  const std::string model = muscleWithAPieceWithoutFibres(folder).string();
  const auto work = folder / "work";
  ASSERT_EQ(runCommand(stageCommand("voxelise", work, "", model)).exitCode, 0);
  const auto run = runCommand(stageCommand("fibres", work, "", model));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  // Both pieces lie on voxel faces: A has 16 × 8 × 4 = 512 voxels, B 10 × 8 × 4 = 320, 64 samples each.
  EXPECT_NE(run.output.find("muscle 'muscle': 0 of 53248 sample inversions did not converge; 320 element(s) got "
                            "no direction"),
            std::string::npos)
      << run.output;
  const Fibres fibres = readFibres(work / "fibres.h5");
  const TableFile file(work / "fibres.h5", TableFile::Mode::Read);
  const auto samples = file.read<std::int32_t>("muscles/muscle/samples");
  const auto converged = file.read<std::int32_t>("muscles/muscle/converged_samples");
  ASSERT_EQ(fibres.source.size(), 832u);
  const auto elementIds = file.read<std::int32_t>("muscles/muscle/element");
  std::set<std::int32_t> withoutDirection;
  for (std::size_t k = 0; k < fibres.source.size(); ++k) {
    const bool inB = fibres.index[3 * k] >= 26;  // B starts at x = 13 mm, voxel 26
    EXPECT_EQ(fibres.weight[k], 1.0);
    EXPECT_EQ(samples[k], 64);
    if (inB) {
      EXPECT_EQ(fibres.source[k], 2) << "element " << elementIds[k];
      EXPECT_EQ(converged[k], 0);
      for (int a = 0; a < 3; ++a) EXPECT_EQ(fibres.direction[3 * k + a], 0.0);
      withoutDirection.insert(elementIds[k]);
    } else {
      EXPECT_EQ(fibres.source[k], 0) << "element " << elementIds[k];
      EXPECT_EQ(converged[k], 64);
      EXPECT_GT(fibres.direction[3 * k], 0.0);  // from the origin towards the insertion
    }
  }
  EXPECT_EQ(withoutDirection.size(), 320u);
  std::ifstream reportFile(work / "fibres.report.json");
  EXPECT_EQ(nlohmann::json::parse(reportFile)["muscles"][0]["elements_without_direction"], 320);

  // Downstream: assemble (docs/stages/assemble.md) hands the solver only pairs with a direction; the
  // solver's active stress acts on model.h5's fibres/ pairs alone (docs/solver.md), so B stays passive.
  ASSERT_EQ(runCommand(stageCommand("bind", work, "", model)).exitCode, 0);
  const auto assemble = runCommand(stageCommand("assemble", work, "", model));
  ASSERT_EQ(assemble.exitCode, 0) << assemble.output;
  EXPECT_NE(assemble.output.find("320 (element, muscle) pairs of fibres.h5 have no fibre direction (source 2); "
                                 "they stay passive"),
            std::string::npos)
      << assemble.output;
  const TableFile solverModel(work / "model.h5", TableFile::Mode::Read);
  const auto pairs = solverModel.read<std::int32_t>("fibres/element");
  const auto directions = solverModel.read<float>("fibres/direction");
  EXPECT_EQ(pairs.size(), 512u);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    EXPECT_FALSE(withoutDirection.count(pairs[p])) << "element " << pairs[p] << " of piece B is active";
    // A unit vector of doubles rounded to float32: its length is 1 within a few float ulps (6e-8 each).
    EXPECT_NEAR(std::hypot(double(directions[3 * p]), double(directions[3 * p + 1]), double(directions[3 * p + 2])),
                1.0, 3e-7);
  }
}

}  // namespace
}  // namespace hexflesh
