#pragma once
// What the reliability suites share (docs/reliability.md): one complete skin block work folder, made
// once per test program, copies of it to damage, and a record of a folder's files to show that a failed
// run added or changed none.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include <unistd.h>

#include "Scratch.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh::test {

/// The skin block's scenario beside its model.yaml.
inline const std::string kSkinBlockScenario =
    std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/contraction.json";

/// Every stage from voxelise to simulate (two steps) on the skin block into `work`; fails the test if
/// one fails.
inline void runSkinBlockPipeline(const std::filesystem::path& work) {
  for (const char* stage : {"voxelise", "layers", "fibres", "boundary", "bind", "assemble"}) {
    const auto run = runCommand(stageCommand(stage, work, "--threads 2"));
    ASSERT_EQ(run.exitCode, 0) << stage << ": " << run.output;
  }
  const auto simulate =
      runCommand(executable("simulate", "hexflesh-simulate") + " --model " + (work / "model.h5").string() + " --work " +
                 (work / "sim").string() + " --scenario " + kSkinBlockScenario + " --steps 2 --backend cpu");
  ASSERT_EQ(simulate.exitCode, 0) << simulate.output;
}

/// The files under `folder` (recursively, lock files left out) with the hashes of their bytes.
inline std::map<std::string, std::string> folderRecord(const std::filesystem::path& folder) {
  std::map<std::string, std::string> record;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = std::filesystem::relative(entry.path(), folder).string();
    if (entry.path().filename().string().rfind(".", 0) == 0 && entry.path().extension() == ".lock") continue;
    record[name] = hashFile(entry.path());
  }
  return record;
}

/// The files that differ between two records of a folder, one per line ("changed: x", "new: y",
/// "gone: z"); empty when they are the same.
inline std::string recordDifferences(const std::map<std::string, std::string>& before,
                                     const std::map<std::string, std::string>& after) {
  std::string lines;
  for (const auto& [name, hash] : after) {
    const auto was = before.find(name);
    if (was == before.end())
      lines += "new: " + name + "\n";
    else if (was->second != hash)
      lines += "changed: " + name + "\n";
  }
  for (const auto& [name, hash] : before)
    if (!after.count(name)) lines += "gone: " + name + "\n";
  return lines;
}

/// A fresh folder for a test suite's shared inputs, of this process only: ctest runs the tests of one
/// suite as processes side by side, each making its own.
inline std::filesystem::path suiteFolder(const std::string& suite) {
  const auto folder = std::filesystem::temp_directory_path() / "hexflesh-tests" /
                      (suite + "." + std::to_string(static_cast<long>(getpid())));
  std::filesystem::remove_all(folder);
  return folder;
}

/// A suite over one complete skin block work folder (runSkinBlockPipeline), made once per suite and
/// process in `complete_`, which its tests copy or read but do not change.
class CompleteSkinBlock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    complete_ = suiteFolder(::testing::UnitTest::GetInstance()->current_test_suite()->name());
    runSkinBlockPipeline(complete_);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(complete_); }
  inline static std::filesystem::path complete_;
};

/// Copies the whole of `from` into a fresh folder `to`.
inline void copyFolder(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::remove_all(to);
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
}

}  // namespace hexflesh::test
