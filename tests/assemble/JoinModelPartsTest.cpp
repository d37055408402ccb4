// model.h5 joined from chunks' model parts (hexflesh-assemble --chunk K/N, then --join N) against the
// model one assemble of the whole grid writes: the same data in every dataset (h5diff), the same
// exports byte for byte, the row datasets mapped (HDF5 virtual datasets) rather than copied, the pair
// movable as a folder, and the refusals.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "Scratch.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

namespace fs = std::filesystem;
using test::runCommand;
using test::stageCommand;

void runOrFail(const std::string& command) {
  const auto run = runCommand(command);
  ASSERT_EQ(run.exitCode, 0) << command << "\n" << run.output;
}

/// The skin block's stages run whole in `whole_` and in four chunks in `chunked_` (each chunk's four
/// generation stages, bind from the chunks' elements, each chunk's part, the join, model.inp). No table
/// is merged.
class JoinSkinBlock : public ::testing::Test {
 protected:
  static constexpr int kChunks = 4;
  static void SetUpTestSuite() {
    // ctest runs each test in a process of its own, in parallel: a folder per process.
    root_ = fs::temp_directory_path() / "hexflesh-tests" / ("JoinSkinBlock-" + std::to_string(getpid()));
    fs::remove_all(root_);
    whole_ = root_ / "whole";
    chunked_ = root_ / "chunked";
    for (const char* stage : {"voxelise", "layers", "fibres", "boundary", "bind", "assemble"})
      runOrFail(stageCommand(stage, whole_));
    runChunkedStages(chunked_);
  }
  static void runChunkedStages(const fs::path& work) {
    for (int k = 0; k < kChunks; ++k)
      for (const char* stage : {"voxelise", "layers", "fibres", "boundary"})
        runOrFail(stageCommand(stage, work, chunkOption(k)));
    runOrFail(stageCommand("bind", work, "--chunks 4"));
    for (int k = 0; k < kChunks; ++k) runOrFail(stageCommand("assemble", work, chunkOption(k)));
    runOrFail(stageCommand("assemble", work, "--join 4"));
    runOrFail(stageCommand("assemble", work, "--export-inp"));
  }
  static std::string chunkOption(int k) { return "--chunk " + std::to_string(k) + "/" + std::to_string(kChunks); }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static inline fs::path root_, whole_, chunked_;
};

TEST_F(JoinSkinBlock, JoinedModelHoldsTheWholeGridsDataAndExportsByteForByte) {
  const auto diff = runCommand("h5diff " + (whole_ / "model.h5").string() + " " + (chunked_ / "model.h5").string());
  EXPECT_EQ(diff.exitCode, 0) << diff.output;
  // h5diff compares what both hold; a dataset the join left out would not show.
  const auto listing = [](const fs::path& file) { return runCommand("h5ls -r " + file.string()).output; };
  EXPECT_EQ(listing(whole_ / "model.h5"), listing(chunked_ / "model.h5"));
  EXPECT_EQ(test::readText(whole_ / "model.inp"), test::readText(chunked_ / "model.inp"));
  // Bound to the chunks' elements, the surfaces are bound as to the whole grid's.
  const auto bindingDiff =
      runCommand("h5diff " + (whole_ / "binding.h5").string() + " " + (chunked_ / "binding.h5").string());
  EXPECT_EQ(bindingDiff.exitCode, 0) << bindingDiff.output;
  EXPECT_FALSE(fs::exists(chunked_ / "elements.h5")) << "nothing was to be merged";
  EXPECT_EQ(test::readText(whole_ / "model.xdmf"), test::readText(chunked_ / "model.xdmf"));
  const solver::SolverModel whole = solver::readModel(whole_ / "model.h5");
  const solver::SolverModel joined = solver::readModel(chunked_ / "model.h5");
  EXPECT_EQ(joined.inputHash, whole.inputHash);
  EXPECT_EQ(joined.elementNodes, whole.elementNodes);
  EXPECT_EQ(joined.slidingDistance, whole.slidingDistance);
  ASSERT_EQ(joined.slidingSurfaces.size(), 1u);
  EXPECT_EQ(joined.slidingSurfaces[0].brickOrigin, whole.slidingSurfaces[0].brickOrigin);
  EXPECT_EQ(joined.slidingSurfaces[0].values, whole.slidingSurfaces[0].values);
  // The join's figures come from the parts' own; they are the whole assemble's.
  const auto report = [](const fs::path& folder) {
    return nlohmann::json::parse(test::readText(folder / "assemble.report.json"));
  };
  const nlohmann::json wholeReport = report(whole_), joinedReport = report(chunked_);
  for (const char* count : {"nodes", "elements", "materials", "muscles", "fibres", "fibres_without_direction",
                            "rigid_nodes", "sliding_nodes", "sliding_surfaces", "bound_surfaces", "bound_vertices"})
    EXPECT_EQ(joinedReport["counts"][count], wholeReport["counts"][count]) << count;
  EXPECT_EQ(joinedReport["critical_time_step_ms"], wholeReport["critical_time_step_ms"]);
}

TEST_F(JoinSkinBlock, RowDatasetsAreMappedFromThePartsNotCopied) {
  const hid_t file = H5Fopen((chunked_ / "model.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const char* name : {"elements/nodes", "elements/mu", "nodes/ijk", "nodes/kind", "fibres/element",
                           "display/elements/material_weights", "display/muscles/weight"}) {
    const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
    ASSERT_GE(dataset, 0) << name;
    const hid_t list = H5Dget_create_plist(dataset);
    EXPECT_EQ(H5Pget_layout(list), H5D_VIRTUAL) << name;
    std::size_t mappings = 0;
    H5Pget_virtual_count(list, &mappings);
    EXPECT_GE(mappings, std::size_t(kChunks)) << name;
    H5Pclose(list);
    H5Dclose(dataset);
  }
  H5Fclose(file);
  // The row data lie in the parts: the joined file holds little more than the sliding field.
  EXPECT_LT(fs::file_size(chunked_ / "model.h5"), fs::file_size(whole_ / "model.h5") / 2);
}

TEST_F(JoinSkinBlock, JoinedModelMovesWithItsPartsAndIsReadFromAnyFolder) {
  const fs::path moved = test::scratchFolder() / "moved work";
  fs::copy(chunked_, moved, fs::copy_options::recursive);
  const fs::path previous = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const solver::SolverModel read = solver::readModel(moved / "model.h5");
  fs::current_path(previous);
  EXPECT_EQ(read.elementNodes, solver::readModel(whole_ / "model.h5").elementNodes);
  // Without a part the model cannot be read whole, and says which, rather than reading zeros.
  fs::remove(moved / "chunk-2-of-4" / "model.part.h5");
  const std::string message = test::errorMessageOf([&] { solver::readModel(moved / "model.h5"); });
  EXPECT_NE(message.find("chunk-2-of-4/model.part.h5, which is missing"), std::string::npos) << message;
}

TEST_F(JoinSkinBlock, APartIsNoModelForTheSolver) {
  const std::string message =
      test::errorMessageOf([&] { solver::readModel(chunked_ / "chunk-1-of-4" / "model.part.h5"); });
  EXPECT_NE(message.find("not a hexflesh model"), std::string::npos) << message;
}

TEST_F(JoinSkinBlock, JoinRefusesAMissingOrOutdatedPartNamingTheChunkToRun) {
  const fs::path work = test::scratchFolder() / "work";
  fs::copy(chunked_, work, fs::copy_options::recursive);
  for (const char* output : {"model.h5", "model.xdmf", "model.inp", "assemble.manifest.json"})
    fs::remove(work / output);
  fs::remove(work / "chunk-3-of-4" / "model.part.h5");
  const auto missing = runCommand(stageCommand("assemble", work, "--join 4"));
  EXPECT_EQ(missing.exitCode, 1) << missing.output;
  EXPECT_NE(missing.output.find("run hexflesh-assemble --chunk 3/4 first"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(work / "model.h5"));

  // A part of another chunk count is not this one's.
  const auto wrongCount = runCommand(stageCommand("assemble", work, "--join 3"));
  EXPECT_EQ(wrongCount.exitCode, 1) << wrongCount.output;
  EXPECT_NE(wrongCount.output.find("chunk 0/3"), std::string::npos) << wrongCount.output;

  const auto one = runCommand(stageCommand("assemble", work, "--join 1"));
  EXPECT_EQ(one.exitCode, 1);
  EXPECT_NE(one.output.find("--join must be at least 2"), std::string::npos) << one.output;
  const auto both = runCommand(stageCommand("assemble", work, "--join 4 --chunk 0/4"));
  EXPECT_EQ(both.exitCode, 1);
  EXPECT_NE(both.output.find("exclude each other"), std::string::npos) << both.output;
  EXPECT_FALSE(fs::exists(work / "model.h5"));
}

TEST_F(JoinSkinBlock, APartNeedsEveryChunksVoxelisationNamingTheOneMissing) {
  const fs::path work = test::scratchFolder() / "work";
  fs::copy(chunked_, work, fs::copy_options::recursive);
  fs::remove(work / "chunk-0-of-4" / "model.part.h5");
  fs::remove(work / "chunk-0-of-4" / "assemble.manifest.json");
  fs::remove(work / "chunk-2-of-4" / "elements.h5");
  const auto run = runCommand(stageCommand("assemble", work, "--chunk 0/4"));
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find("run hexflesh-voxelise --chunk 2/4 first"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(work / "chunk-0-of-4" / "model.part.h5"));
}

/// Overwrites value `column` of row `row` of the int64 table `name` in `file`.
void overwriteRunValue(const fs::path& file, const char* name, hsize_t row, hsize_t column, std::int64_t value) {
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0) << file;
  const hid_t dataset = H5Dopen2(h5, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(dataset);
  const hsize_t start[2] = {row, column}, count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t memory = H5Screate_simple(2, count, nullptr);
  EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_INT64, memory, space, H5P_DEFAULT, &value), 0);
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(h5);
}

TEST_F(JoinSkinBlock, JoinRefusesPartsWhoseRunsOverlapOrLeaveAGap) {
  // Well-formed parts (recorded again after the change, so past the checksum) whose runs do not tile
  // the model: the join names the part and writes nothing.
  for (const std::int64_t shift : {-1, +1}) {
    const fs::path work = test::scratchFolder() / ("shift" + std::to_string(shift));
    fs::copy(chunked_, work, fs::copy_options::recursive);
    for (const char* output : {"model.h5", "model.xdmf", "model.inp", "assemble.manifest.json"})
      fs::remove(work / output);
    const fs::path chunk = work / "chunk-1-of-4";
    const std::int64_t first =
        TableFile(chunk / "model.part.h5", TableFile::Mode::Read).read<std::int64_t>("part/element_runs").at(0);
    ASSERT_GT(first, 0);
    overwriteRunValue(chunk / "model.part.h5", "part/element_runs", 0, 0, first + shift);
    test::recordOutputsAgain(chunk, "assemble");
    const auto run = runCommand(stageCommand("assemble", work, "--join 4"));
    EXPECT_EQ(run.exitCode, 1) << run.output;
    EXPECT_NE(run.output.find(shift < 0 ? "overlaps another part's" : "leaves a gap"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(work / "model.h5"));
  }
}

}  // namespace
}  // namespace hexflesh
