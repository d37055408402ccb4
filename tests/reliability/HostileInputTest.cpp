// Hostile and careless inputs (docs/reliability.md, "Inputs and limits"): a grid far finer than meant,
// a vertex far off, a folder or a device given as a mesh, an empty model description, a read-only
// work folder, and the temporary files a killed run left. Each gets its own clear error, at once, and
// nothing is written.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <thread>

#include "ReliabilityHarness.h"
#include "hexflesh/util/StageLock.h"

namespace hexflesh {
namespace {

using test::runCommand;

/// The skin block copied into `folder` with `from` replaced by `to` in its model.yaml; returns the model's path.
std::string skinBlockWith(const std::filesystem::path& folder, const std::string& from, const std::string& to) {
  test::copyExample("skin_block", folder);
  std::ifstream in(folder / "model.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = yaml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) yaml.replace(at, from.size(), to);
  test::writeText(folder / "model.yaml", yaml);
  return (folder / "model.yaml").string();
}

void expectNothingWritten(const std::filesystem::path& work) {
  if (!std::filesystem::exists(work)) return;
  for (const auto& entry : std::filesystem::directory_iterator(work))
    EXPECT_EQ(entry.path().extension(), ".lock") << "written: " << entry.path();
}

TEST(HostileInput, AGridBeyondTheVoxelLimitIsRefusedAtOnceNamingTheGridAndWhatToDo) {
  const auto folder = test::scratchFolder();
  const std::string model = skinBlockWith(folder / "model", "voxel_size: 0.5", "voxel_size: 0.001");
  for (const char* stage : {"voxelise", "layers", "fibres"}) {
    SCOPED_TRACE(stage);
    const auto run = runCommand(test::stageCommand(stage, folder / "work", "", model));
    EXPECT_EQ(run.exitCode, 1) << run.output;
    if (std::string(stage) == "voxelise") {
      EXPECT_NE(run.output.find("60000 x 60000 x 4500 voxels of 0.001"), std::string::npos) << run.output;
      EXPECT_NE(run.output.find("--max-voxels"), std::string::npos) << run.output;
      EXPECT_NE(run.output.find("--chunks"), std::string::npos) << run.output;
    }
    expectNothingWritten(folder / "work");
  }
  // The limit is the run's: the block at 0.5 mm (120 x 120 x 9 = 129,600 voxels in its tiles, clipped to the grid)
  // passes 200,000 and not 100,000.
  EXPECT_EQ(runCommand(test::stageCommand("voxelise", folder / "small", "--max-voxels 200000")).exitCode, 0);
  const auto refused = runCommand(test::stageCommand("voxelise", folder / "smaller", "--max-voxels 100000"));
  EXPECT_EQ(refused.exitCode, 1) << refused.output;
  EXPECT_NE(refused.output.find("more than the limit of 1e+05 voxels"), std::string::npos) << refused.output;
  const auto samples = runCommand(test::stageCommand("voxelise", folder / "samples", "--max-samples 1000000"));
  EXPECT_EQ(samples.exitCode, 1) << samples.output;
  EXPECT_NE(samples.output.find("--max-samples"), std::string::npos) << samples.output;
}

/// The skin block whose muscle mesh (level 1) has its first vertex moved to `x`.
std::string skinBlockWithFarVertex(const std::filesystem::path& folder, const std::string& x) {
  test::copyExample("skin_block", folder);
  std::ifstream in(folder / "muscle.ply");
  std::string ply((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto header = ply.find("end_header\n") + std::string("end_header\n").size();
  const auto line = ply.find(' ', header);
  ply.replace(header, line - header, x);
  test::writeText(folder / "muscle.ply", ply);
  return (folder / "model.yaml").string();
}

TEST(HostileInput, AVertexFarOffIsRefusedNamingTheMeshNotAnEmbreeAbort) {
  const auto folder = test::scratchFolder();
  const auto absurd =
      runCommand(test::stageCommand("voxelise", folder / "w1", "", skinBlockWithFarVertex(folder / "m1", "1e30")));
  EXPECT_EQ(absurd.exitCode, 1) << absurd.output;
  EXPECT_NE(absurd.output.find("muscle.ply: surface 'muscle' has vertex 0 at (1e+30, 30, 1.5)"), std::string::npos)
      << absurd.output;
  EXPECT_EQ(absurd.output.find("reverse"), std::string::npos) << "no advice about orientation: " << absurd.output;
  // Within float range but so far that the rays' float distances could not resolve the samples.
  const auto far =
      runCommand(test::stageCommand("voxelise", folder / "w2", "", skinBlockWithFarVertex(folder / "m2", "1e6")));
  EXPECT_EQ(far.exitCode, 1) << far.output;
  EXPECT_NE(far.output.find("('muscle'): reaches 999940 mm beyond the grid along axis 0"), std::string::npos)
      << far.output;
  expectNothingWritten(folder / "w1");
  expectNothingWritten(folder / "w2");
}

TEST(HostileInput, AFolderOrADeviceAsAMeshIsNamedForWhatItIs) {
  const auto folder = test::scratchFolder();
  std::filesystem::create_directories(folder / "skull_folder");
  const auto asFolder = runCommand(test::stageCommand(
      "voxelise", folder / "w1", "",
      skinBlockWith(folder / "m1", "skull: skull.ply", "skull: " + (folder / "skull_folder").string())));
  EXPECT_EQ(asFolder.exitCode, 1);
  EXPECT_NE(asFolder.output.find("surfaces.skull: " + (folder / "skull_folder").string() + " is a folder, not a file"),
            std::string::npos)
      << asFolder.output;
  const auto asDevice = runCommand(test::stageCommand(
      "voxelise", folder / "w2", "", skinBlockWith(folder / "m2", "skull: skull.ply", "skull: /dev/zero")));
  EXPECT_EQ(asDevice.exitCode, 1);
  EXPECT_NE(asDevice.output.find("surfaces.skull: /dev/zero is not a regular file"), std::string::npos)
      << asDevice.output;
}

TEST(HostileInput, AnEmptyModelDescriptionSaysSo) {
  const auto folder = test::scratchFolder();
  for (const char* text : {"", "\n", "# only a comment\n", "---\n"}) {
    test::writeText(folder / "model.yaml", text);
    const auto run = runCommand(test::stageCommand("voxelise", folder / "work", "", (folder / "model.yaml").string()));
    EXPECT_EQ(run.exitCode, 1);
    EXPECT_NE(run.output.find((folder / "model.yaml").string() + ": the model description is empty"), std::string::npos)
        << run.output;
    EXPECT_EQ(run.output.find(": : "), std::string::npos) << run.output;
  }
  test::writeText(folder / "model.yaml", "- a list\n");
  const auto list = runCommand(test::stageCommand("voxelise", folder / "work", "", (folder / "model.yaml").string()));
  EXPECT_EQ(list.exitCode, 1);
  EXPECT_TRUE(std::regex_search(list.output, std::regex("model\\.yaml:1:1: the document: expected a mapping")))
      << list.output;
}

TEST(HostileInput, AReadOnlyWorkFolderIsFoundBeforeAnyWork) {
  const auto work = test::scratchFolder() / "readonly";
  std::filesystem::create_directories(work);
  if (mount("hexflesh-test", work.c_str(), "tmpfs", MS_RDONLY, "size=1m") != 0)
    GTEST_SKIP() << "cannot mount a read-only tmpfs at " << work << " (" << std::strerror(errno)
                 << "); the test needs root and mount rights";
  const auto run = runCommand(test::stageCommand("voxelise", work));
  umount2(work.c_str(), MNT_DETACH);
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find(work.string() + " is on a read-only file system"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("grid "), std::string::npos) << "it voxelised before finding out: " << run.output;
}

TEST(HostileInput, TemporaryFilesOfDeadRunsAreRemovedAndThoseOfLiveOnesKept) {
  const auto work = test::scratchFolder();
  // A pid that ran and is gone: a child that has exited and been reaped.
  const auto dead = runCommand("sh -c 'echo $$'");
  const std::string deadPid = std::to_string(std::stol(dead.output));
  test::writeText(work / ("elements.h5.tmp-" + deadPid), "left by a killed run");
  test::writeText(work / ("other.json.tmp-" + std::to_string(getpid())), "a live run's");
  test::writeText(work / "notes.tmp-abc", "not a temporary output");
  const auto run = runCommand(test::stageCommand("voxelise", work));
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("removed 1 temporary file(s) that killed runs left"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(work / ("elements.h5.tmp-" + deadPid)));
  EXPECT_TRUE(std::filesystem::exists(work / ("other.json.tmp-" + std::to_string(getpid()))));
  EXPECT_TRUE(std::filesystem::exists(work / "notes.tmp-abc"));
}

TEST(HostileInput, SimulateTakesItsFoldersLockAndRemovesWhatKilledRunsLeftInItsSubfolders) {
  const auto work = test::scratchFolder();
  test::runSkinBlockPipeline(work);
  const auto dead = runCommand("sh -c 'echo $$'");
  const auto stale = work / "sim" / "surfaces" / ("skin_top.pc2.tmp-" + std::to_string(std::stol(dead.output)));
  test::writeText(stale, "left by a killed run");
  auto held = std::make_unique<StageLock>(work / "sim", "simulate");
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c",
          ("exec " + test::executable("simulate", "hexflesh-simulate") + " --model " + (work / "model.h5").string() +
           " --work " + (work / "sim").string() + " --scenario " + test::kSkinBlockScenario +
           " --steps 2 --backend cpu > " + (work / "simulate.log").string() + " 2>&1")
              .c_str(),
          nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, WNOHANG), 0) << "simulate did not wait for the folder's lock";
  EXPECT_TRUE(std::filesystem::exists(stale)) << "removed before the lock was taken";
  held.reset();
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream log(work / "simulate.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("waiting for the run of hexflesh-simulate"), std::string::npos) << text;
  EXPECT_NE(text.find("removed 1 temporary file(s)"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(stale));
}

TEST(HostileInput, AStageRerunsWhenItsOutputsWereDamagedOrReplaced) {
  const auto work = test::scratchFolder();
  ASSERT_EQ(runCommand(test::stageCommand("voxelise", work)).exitCode, 0);
  const std::string good = hashFile(work / "elements.h5");
  EXPECT_NE(runCommand(test::stageCommand("voxelise", work)).output.find("up to date"), std::string::npos);
  std::filesystem::resize_file(work / "elements.h5", 1000);
  const auto cut = runCommand(test::stageCommand("voxelise", work));
  EXPECT_EQ(cut.exitCode, 0) << cut.output;
  EXPECT_NE(cut.output.find("elements.h5 was changed since the run"), std::string::npos) << cut.output;
  EXPECT_EQ(hashFile(work / "elements.h5"), good);
  std::filesystem::remove(work / "voxels.vdb");
  const auto missing = runCommand(test::stageCommand("voxelise", work));
  EXPECT_NE(missing.output.find("voxels.vdb is missing"), std::string::npos) << missing.output;
  EXPECT_TRUE(std::filesystem::exists(work / "voxels.vdb"));
}

}  // namespace
}  // namespace hexflesh
