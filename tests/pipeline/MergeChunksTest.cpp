// hexflesh-merge against the unchunked run: for 2 and 4 chunks of the skin block, every merged table
// equals the unchunked one (h5diff, and byte for byte, since the same writer wrote both), every grid
// value by value; later stages take the merged outputs as current; bad requests fail naming the
// chunk and the stage and leave no output.
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>

#include "Scratch.h"

namespace hexflesh::test {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kChunkedStages = {"voxelise", "layers", "fibres", "boundary"};
const std::vector<std::string> kTables = {"elements.h5", "materials.h5", "fibres.h5", "boundary.h5"};
const std::vector<std::string> kGrids = {"voxels.vdb", "skin.sdf.vdb", "skull.sdf.vdb"};

std::string stageCommand(const std::string& stage, const fs::path& model, const fs::path& work,
                         const std::string& extra = "") {
  return executable(stage, "hexflesh-" + stage) + " --model " + model.string() + " --work " + work.string() +
         " --threads 2 " + extra;
}

std::string mergeCommand(const fs::path& model, const fs::path& work, int chunks, const std::string& extra = "") {
  return executable("merge", "hexflesh-merge") + " --model " + model.string() + " --work " + work.string() +
         " --chunks " + std::to_string(chunks) + " " + extra;
}

void runOrFail(const std::string& command) {
  const CommandResult result = runCommand(command);
  ASSERT_EQ(result.exitCode, 0) << command << "\n" << result.output;
}

void runChunks(const fs::path& model, const fs::path& work, int chunks) {
  for (const auto& stage : kChunkedStages)
    for (int k = 0; k < chunks; ++k)
      runOrFail(stageCommand(stage, model, work, "--chunk " + std::to_string(k) + "/" + std::to_string(chunks)));
}

std::string fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

/// Every voxel of every leaf either grid holds reads the same in both (active state and value), and
/// the backgrounds agree: the grids hold the same field, whatever their trees' shape.
template <typename GridT>
void expectSameValues(const GridT& expected, const GridT& actual, const std::string& what) {
  EXPECT_EQ(expected.background(), actual.background()) << what;
  EXPECT_EQ(expected.activeVoxelCount(), actual.activeVoxelCount()) << what;
  std::int64_t differences = 0;
  std::ostringstream first;
  const auto compare = [&](const GridT& a, const GridT& b, const char* side) {
    auto other = b.getConstAccessor();
    for (auto leaf = a.tree().cbeginLeaf(); leaf; ++leaf)
      for (auto voxel = leaf->cbeginValueAll(); voxel; ++voxel) {
        const openvdb::Coord xyz = voxel.getCoord();
        if (other.getValue(xyz) == *voxel && other.isValueOn(xyz) == voxel.isValueOn()) continue;
        if (differences++ == 0)
          first << " first at " << xyz << " in a leaf of the " << side << " grid: " << *voxel
                << (voxel.isValueOn() ? " (active)" : " (inactive)") << " against " << other.getValue(xyz)
                << (other.isValueOn(xyz) ? " (active)" : " (inactive)");
      }
  };
  compare(expected, actual, "unchunked");
  compare(actual, expected, "merged");
  EXPECT_EQ(differences, 0) << what << ": voxels that differ;" << first.str();
}

openvdb::GridPtrVecPtr readGrids(const fs::path& path) {
  openvdb::io::File file(path.string());
  file.open(/*delayLoad=*/false);
  openvdb::GridPtrVecPtr grids = file.getGrids();
  file.close();
  return grids;
}

void expectSameGrids(const fs::path& expectedFile, const fs::path& actualFile) {
  const auto expected = readGrids(expectedFile), actual = readGrids(actualFile);
  ASSERT_EQ(expected->size(), actual->size()) << actualFile;
  for (std::size_t g = 0; g < expected->size(); ++g) {
    const auto& e = (*expected)[g];
    const auto& a = (*actual)[g];
    const std::string what = actualFile.string() + ":" + e->getName();
    ASSERT_EQ(e->getName(), a->getName()) << what;
    ASSERT_EQ(e->type(), a->type()) << what;
    EXPECT_EQ(e->metaValue<std::string>("input_hash"), a->metaValue<std::string>("input_hash")) << what;
    EXPECT_EQ(e->transform(), a->transform()) << what;
    if (auto ef = openvdb::gridPtrCast<openvdb::FloatGrid>(e))
      expectSameValues(*ef, *openvdb::gridPtrCast<openvdb::FloatGrid>(a), what);
    else if (auto ei = openvdb::gridPtrCast<openvdb::Int32Grid>(e))
      expectSameValues(*ei, *openvdb::gridPtrCast<openvdb::Int32Grid>(a), what);
    else
      ADD_FAILURE() << what << ": unexpected grid type " << e->type();
  }
}

/// One unchunked run of the skin block, shared by the tests (each stage runs once).
class MergeChunks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    openvdb::initialize();
    // ctest runs each test in its own process, maybe side by side: one unchunked run per process.
    root_ = fs::temp_directory_path() / "hexflesh-tests" / ("MergeChunks-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "model");
    copyExample("skin_block", root_ / "model");
    for (const auto& stage : kChunkedStages) {
      const CommandResult result = runCommand(stageCommand(stage, modelFile(), wholeWork()));
      ASSERT_EQ(result.exitCode, 0) << result.output;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path modelFile() { return root_ / "model" / "model.yaml"; }
  static fs::path wholeWork() { return root_ / "whole"; }

  void expectMergedEqualsWhole(int chunks) {
    const fs::path work = scratchFolder() / "work";
    runChunks(modelFile(), work, chunks);
    const CommandResult merge = runCommand(mergeCommand(modelFile(), work, chunks));
    ASSERT_EQ(merge.exitCode, 0) << merge.output;
    for (const auto& table : kTables) {
      const CommandResult diff = runCommand("h5diff " + (wholeWork() / table).string() + " " + (work / table).string());
      EXPECT_EQ(diff.exitCode, 0) << table << " differs from the unchunked run:\n" << diff.output;
      EXPECT_TRUE(fileBytes(wholeWork() / table) == fileBytes(work / table)) << table << ": bytes differ";
    }
    for (const auto& grid : kGrids) expectSameGrids(wholeWork() / grid, work / grid);

    // The merged outputs are what the unchunked stages would have made: they skip themselves, and
    // the whole-model bind stage accepts elements.h5.
    for (const auto& stage : kChunkedStages) {
      const CommandResult rerun = runCommand(stageCommand(stage, modelFile(), work));
      EXPECT_EQ(rerun.exitCode, 0) << rerun.output;
      EXPECT_NE(rerun.output.find("up to date"), std::string::npos) << stage << " ran again:\n" << rerun.output;
    }
    const CommandResult bind = runCommand(stageCommand("bind", modelFile(), work));
    EXPECT_EQ(bind.exitCode, 0) << bind.output;
    const CommandResult again = runCommand(mergeCommand(modelFile(), work, chunks));
    EXPECT_EQ(again.exitCode, 0) << again.output;
    EXPECT_NE(again.output.find("nothing to do"), std::string::npos) << again.output;
  }

  static fs::path root_;
};
fs::path MergeChunks::root_;

TEST_F(MergeChunks, TwoChunksEqualTheUnchunkedRun) { expectMergedEqualsWhole(2); }
TEST_F(MergeChunks, FourChunksEqualTheUnchunkedRun) { expectMergedEqualsWhole(4); }

TEST_F(MergeChunks, MissingChunkFolderIsNamedAndNothingIsWritten) {
  const fs::path work = scratchFolder() / "work";
  runChunks(modelFile(), work, 2);
  fs::remove_all(work / "chunk-1-of-2");
  const CommandResult merge = runCommand(mergeCommand(modelFile(), work, 2));
  EXPECT_NE(merge.exitCode, 0);
  EXPECT_NE(merge.output.find("chunk 1/2 of stage voxelise"), std::string::npos) << merge.output;
  EXPECT_NE(merge.output.find("folder is missing"), std::string::npos) << merge.output;
  for (const auto& entry : fs::directory_iterator(work)) EXPECT_TRUE(entry.is_directory()) << entry.path();
}

TEST_F(MergeChunks, ChunkOfOtherInputsIsNamedAndNothingIsWritten) {
  const fs::path work = scratchFolder() / "work";
  runChunks(modelFile(), work, 2);
  // Chunk 1's layers from a model whose dermis is thicker: its key is not this model's.
  const fs::path other = work.parent_path() / "other";
  fs::create_directories(other);
  copyExample("skin_block", other);
  std::string text = fileBytes(other / "model.yaml");
  const std::string from = "thickness: 1.8", to = "thickness: 1.2";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  writeText(other / "model.yaml", text);
  runOrFail(stageCommand("layers", other / "model.yaml", work, "--chunk 1/2"));

  const CommandResult merge = runCommand(mergeCommand(modelFile(), work, 2, "--stage voxelise"));
  ASSERT_EQ(merge.exitCode, 0) << merge.output;
  const CommandResult layers = runCommand(mergeCommand(modelFile(), work, 2, "--stage layers"));
  EXPECT_NE(layers.exitCode, 0);
  EXPECT_NE(layers.output.find("chunk 1/2 of stage layers"), std::string::npos) << layers.output;
  EXPECT_NE(layers.output.find("other model description"), std::string::npos) << layers.output;
  EXPECT_FALSE(fs::exists(work / "materials.h5"));
  EXPECT_FALSE(fs::exists(work / "layers.manifest.json"));
}

/// The regular files directly in `folder`, with their bytes.
std::map<std::string, std::string> filesIn(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file()) files[entry.path().filename().string()] = fileBytes(entry.path());
  return files;
}

// Every output of a chunk, cut short or with a byte flipped (the grids too, which OpenVDB would read
// without a complaint): the merge names the chunk and the file and writes nothing.
TEST_F(MergeChunks, ADamagedChunkOutputIsNamedAndNothingIsWritten) {
  const fs::path scratch = scratchFolder();
  const fs::path chunked = scratch / "chunked";
  runChunks(modelFile(), chunked, 2);
  const fs::path voxelised = scratch / "voxelised";  // voxelise merged: the other stages' merges can run
  fs::copy(chunked, voxelised, fs::copy_options::recursive);
  runOrFail(mergeCommand(modelFile(), voxelised, 2, "--stage voxelise"));
  const std::vector<std::pair<std::string, std::string>> outputs = {
      {"voxelise", "elements.h5"}, {"voxelise", "voxels.vdb"},  {"layers", "materials.h5"},
      {"layers", "skin.sdf.vdb"},  {"fibres", "fibres.h5"},     {"boundary", "boundary.h5"},
      {"boundary", "skull.sdf.vdb"}};
  for (const auto& [stage, file] : outputs)
    for (const std::string damage : {"cut", "flipped"}) {
      SCOPED_TRACE(stage + ": " + file + " " + damage);
      const fs::path work = scratch / (stage + "-" + damage + "-" + file);
      fs::copy(stage == "voxelise" ? chunked : voxelised, work, fs::copy_options::recursive);
      const fs::path path = work / "chunk-1-of-2" / file;
      std::string bytes = fileBytes(path);
      if (damage == "cut")
        bytes.resize(bytes.size() / 2);
      else
        bytes[bytes.size() * 2 / 3] = static_cast<char>(~bytes[bytes.size() * 2 / 3]);
      writeText(path, bytes);
      const auto before = filesIn(work);
      const CommandResult merge = runCommand(mergeCommand(modelFile(), work, 2, "--stage " + stage));
      EXPECT_EQ(merge.exitCode, 1) << merge.output;
      EXPECT_NE(merge.output.find("chunk 1/2 of stage " + stage), std::string::npos) << merge.output;
      EXPECT_NE(merge.output.find(file + " was changed since the run"), std::string::npos) << merge.output;
      EXPECT_TRUE(filesIn(work) == before) << "the failed merge changed " << work;
    }
}

TEST_F(MergeChunks, MoreChunksThanTilesIsRefused) {
  const fs::path work = scratchFolder() / "work";
  // The skin block has 15 x 15 x 2 = 450 tiles.
  const CommandResult chunk = runCommand(stageCommand("voxelise", modelFile(), work, "--chunk 0/451"));
  EXPECT_NE(chunk.exitCode, 0);
  EXPECT_NE(chunk.output.find("451 chunks"), std::string::npos) << chunk.output;
  // A merge asked for more chunks than the grid has tiles says so, rather than naming a missing chunk.
  fs::create_directories(work / "chunk-3-of-451");
  fs::copy_file(wholeWork() / "elements.h5", work / "chunk-3-of-451" / "elements.h5");
  const CommandResult merge = runCommand(mergeCommand(modelFile(), work, 451));
  EXPECT_NE(merge.exitCode, 0);
  EXPECT_NE(merge.output.find("stage voxelise, --chunks 451: cannot split the grid"), std::string::npos)
      << merge.output;
  EXPECT_FALSE(fs::exists(work / "elements.h5"));
}

}  // namespace
}  // namespace hexflesh::test
