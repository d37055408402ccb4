#pragma once
// Scratch folders and command runs for tests.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"

/// Skips the running test, naming what is missing, where the third-party meshes
/// (../shared/data/real beside the checkout) are not there; `relative` is a path inside that folder.
#define HEXFLESH_SKIP_WITHOUT_REAL_DATA(relative)                                                  \
  if (const std::filesystem::path needed = std::filesystem::path(HEXFLESH_REAL_DATA) / (relative); \
      !std::filesystem::exists(needed))                                                            \
  GTEST_SKIP() << needed.string()                                                                  \
               << " is missing (the real meshes, ../shared/data/real beside the "                  \
                  "checkout): test skipped"

namespace hexflesh::test {

/// A fresh, empty folder for the running test, named after it.
inline std::filesystem::path scratchFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto folder = std::filesystem::temp_directory_path() / "hexflesh-tests" /
                      (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

struct CommandResult {
  int exitCode;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command and returns its exit code and its output.
inline CommandResult runCommand(const std::string& command) {
  CommandResult result{-1, {}};
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe)) result.output += buffer.data();
  const int status = pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// The path of a built executable, e.g. executable("voxelise", "hexflesh-voxelise").
inline std::string executable(const std::string& stage, const std::string& name) {
  return std::string(HEXFLESH_BINARY_DIR) + "/stages/" + stage + "/" + name;
}

/// The shipped skin block's model description.
inline const std::string kSkinBlockModel = std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/model.yaml";

/// The command line of stage `name` on `model` (default the skin block) with outputs in `work`.
inline std::string stageCommand(const std::string& name, const std::filesystem::path& work,
                                const std::string& extra = "", const std::string& model = kSkinBlockModel) {
  return executable(name, "hexflesh-" + name) + " --model " + model + " --work " + work.string() + " " + extra;
}

/// Copies every file of the shipped example `data/small/<example>` into `folder`, so that a test
/// can change one of them.
inline void copyExample(const std::string& example, const std::filesystem::path& folder) {
  std::filesystem::copy(std::filesystem::path(HEXFLESH_SOURCE_DIR) / "data/small" / example, folder,
                        std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
}

inline void writeText(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

/// The whole of a file, byte for byte ("" if it cannot be read).
inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The message of the Error that `action` throws; a test failure if it throws none.
inline std::string errorMessageOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& error) {
    return error.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

/// Records `stage`'s outputs in `folder` again, with their present checksums, as if the stage had
/// written them: for tests that replace a table by a well-formed one of other content, to check what
/// the reader finds beyond the checksum.
inline void recordOutputsAgain(const std::filesystem::path& folder, const std::string& stage) {
  const std::optional<StageManifest> manifest = readStageManifest(folder, stage);
  ASSERT_TRUE(manifest) << stage << " has no manifest in " << folder;
  std::vector<std::string> files;
  for (const auto& output : manifest->outputs) files.push_back(output.file);
  writeStageManifest(folder, stage, manifest->key, files);
}

}  // namespace hexflesh::test
