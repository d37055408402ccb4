// A full disk (docs/reliability.md, "Full disks"): each stage's work folder on a small tmpfs (the tests
// run as root; without mount rights they skip, saying so) that holds its inputs but not its outputs.
// The stage must end with exit 1 and "no space left on <folder>", no crash, and leave no output, no
// temporary file and no manifest behind.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "ReliabilityHarness.h"

namespace hexflesh {
namespace {

using test::runCommand;

/// A tmpfs of `megabytes` at `folder` for the life of the object.
class SmallDisk {
 public:
  SmallDisk(const std::filesystem::path& folder, int megabytes) : folder_(folder) {
    std::filesystem::create_directories(folder);
    const std::string options = "size=" + std::to_string(megabytes) + "m";
    mounted_ = mount("hexflesh-test", folder.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) umount2(folder_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  std::filesystem::path folder_;
  bool mounted_ = false;
  std::string error_;
};

/// Fills the disk of `folder` until at most `leaveBytes` are free.
void fillDisk(const std::filesystem::path& folder, std::uintmax_t leaveBytes) {
  const std::uintmax_t available = std::filesystem::space(folder).available;
  if (available <= leaveBytes) return;
  std::ofstream filler(folder / "filler", std::ios::binary);
  const std::vector<char> block(1 << 16, 'x');
  for (std::uintmax_t left = available - leaveBytes; left > 0;) {
    const std::uintmax_t size = std::min<std::uintmax_t>(left, block.size());
    filler.write(block.data(), static_cast<std::streamsize>(size));
    left -= size;
  }
}

using DiskFull = test::CompleteSkinBlock;

/// What each stage writes, so that the inputs it needs can be copied in without them.
const std::vector<std::pair<const char*, std::vector<const char*>>> kOutputs = {
    {"voxelise", {"elements.h5", "voxels.vdb", "voxelise.report.json", "voxelise.manifest.json"}},
    {"layers", {"materials.h5", "skin.sdf.vdb", "layers.report.json", "layers.manifest.json"}},
    {"boundary", {"boundary.h5", "skull.sdf.vdb", "boundary.report.json", "boundary.manifest.json"}},
    {"assemble",
     {"model.h5", "model.xdmf", "model.inp", "summary.json", "summary.md", "assemble.report.json",
      "assemble.manifest.json"}},
};

TEST_F(DiskFull, EveryWritingStageSaysNoSpaceAndLeavesNothing) {
  for (const auto& [stage, outputs] : kOutputs) {
    // What is left: far less than the stage writes (its first table is 6-15 MB), and room for its
    // first table but not the rest (a grid, model.inp, the report), so that each writer meets the
    // full disk: HDF5's, OpenVDB's and the text files'.
    const std::uintmax_t first = std::filesystem::file_size(complete_ / outputs.front());
    for (const std::uintmax_t leave : {std::uintmax_t(64) << 10, std::uintmax_t(2) << 20, first + (64 << 10)}) {
      SCOPED_TRACE(std::string(stage) + " with " + std::to_string(leave >> 10) + " KiB left");
      const auto disk = test::scratchFolder() / stage;
      SmallDisk small(disk, 64);
      if (!small.mounted())
        GTEST_SKIP() << "cannot mount a tmpfs at " << disk << " (" << small.error()
                     << "); the full-disk test needs root and mount rights";
      const auto work = disk / "work";
      std::filesystem::create_directories(work);
      for (const auto& entry : std::filesystem::directory_iterator(complete_)) {
        const std::string name = entry.path().filename().string();
        bool output = name == "sim";
        for (const char* o : outputs) output = output || name == o;
        if (!output) std::filesystem::copy(entry.path(), work / name, std::filesystem::copy_options::recursive);
      }
      fillDisk(disk, leave);
      const auto before = test::folderRecord(work);
      const auto run = runCommand(test::stageCommand(stage, work, "--force"));
      EXPECT_EQ(run.exitCode, 1) << run.output;
      EXPECT_NE(run.output.find("no space left on " + work.string()), std::string::npos) << run.output;
      EXPECT_EQ(test::recordDifferences(before, test::folderRecord(work)), "")
          << "the failed run left files behind:\n"
          << run.output;
    }
  }
}

}  // namespace
}  // namespace hexflesh
