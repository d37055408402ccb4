// Killed runs (docs/reliability.md, "Kills"): SIGKILL a stage while it writes its outputs (as soon as
// its first temporary file appears, seen through inotify), then run it again: the rerun removes what
// the killed run left, and its outputs equal an uninterrupted run's byte for byte. And two runs of one
// stage on one folder never overlap: the second waits for the first's lock.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "ReliabilityHarness.h"
#include "hexflesh/util/StageLock.h"

namespace hexflesh {
namespace {

using test::runCommand;

/// Starts `command` (through the shell, its output to `log`) and returns its pid.
pid_t start(const std::string& command, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + command + " > '" + log.string() + "' 2>&1").c_str(), nullptr);
    _exit(127);
  }
  return pid;
}

/// Waits until a file whose name holds ".tmp-" is created in `folder` (or `seconds` pass); true if one was.
bool waitForTemporary(int watch, const std::filesystem::path& folder, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  alignas(inotify_event) char buffer[4096];
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& entry : std::filesystem::directory_iterator(folder))
      if (entry.path().filename().string().find(".tmp-") != std::string::npos) return true;
    const ssize_t size = read(watch, buffer, sizeof buffer);
    for (ssize_t at = 0; at < size;) {
      const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
      if (event->len && std::string(event->name).find(".tmp-") != std::string::npos) return true;
      at += ssize_t(sizeof(inotify_event) + event->len);
    }
    if (size <= 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

bool anyTemporary(const std::filesystem::path& folder) {
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

using KilledStage = test::CompleteSkinBlock;

TEST_F(KilledStage, EveryStageKilledWhileWritingResumesToTheSameBytesAndLeavesNoTemporaryFile) {
  const struct {
    const char* stage;
    std::vector<const char*> before;  ///< the inputs it reads, from the reference run
    std::vector<const char*> tables;  ///< its outputs compared byte for byte (HDF5 tables; grids carry UUIDs)
  } cases[] = {
      {"voxelise", {}, {"elements.h5"}},
      {"layers", {"elements.h5", "voxels.vdb", "voxelise.report.json", "voxelise.manifest.json"}, {"materials.h5"}},
      {"boundary", {"elements.h5", "voxels.vdb", "voxelise.report.json", "voxelise.manifest.json"}, {"boundary.h5"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.stage);
    const auto work = test::scratchFolder() / c.stage;
    std::filesystem::create_directories(work);
    for (const char* input : c.before) std::filesystem::copy(complete_ / input, work / input);
    bool killedWhileWriting = false;
    for (int attempt = 0; attempt < 10 && !killedWhileWriting; ++attempt) {
      const int watch = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
      ASSERT_GE(watch, 0);
      ASSERT_GE(inotify_add_watch(watch, work.c_str(), IN_CREATE), 0);
      const pid_t pid = start(test::stageCommand(c.stage, work, "--force --threads 2"), work.parent_path() / "log");
      const bool writing = waitForTemporary(watch, work, 60);
      kill(pid, SIGKILL);
      int status = 0;
      waitpid(pid, &status, 0);
      close(watch);
      killedWhileWriting = writing && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL && anyTemporary(work);
    }
    ASSERT_TRUE(killedWhileWriting) << "no attempt killed " << c.stage
                                    << " between its first temporary file and its commit";
    EXPECT_FALSE(std::filesystem::exists(work / (std::string(c.stage) + ".manifest.json")))
        << "a killed run must not look complete";

    const auto rerun = runCommand(test::stageCommand(c.stage, work, "--threads 2"));
    ASSERT_EQ(rerun.exitCode, 0) << rerun.output;
    EXPECT_NE(rerun.output.find("removed"), std::string::npos) << "the rerun says it cleaned up: " << rerun.output;
    EXPECT_FALSE(anyTemporary(work));
    for (const char* table : c.tables)
      EXPECT_EQ(hashFile(work / table), hashFile(complete_ / table))
          << table << " differs from the uninterrupted run's";
  }
}

TEST_F(KilledStage, ASecondRunOfAStageWaitsForTheFirstsLockAndThenFindsItsWorkDone) {
  const auto work = test::scratchFolder();
  for (const char* input : {"elements.h5", "voxels.vdb", "voxelise.report.json", "voxelise.manifest.json"})
    std::filesystem::copy(complete_ / input, work / input);
  // The test holds layers' lock as a first run would: the stage started now must wait for it.
  auto held = std::make_unique<StageLock>(work, "layers");
  const pid_t second = start(test::stageCommand("layers", work, "--threads 2"), work / "second.log");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  int status = 0;
  EXPECT_EQ(waitpid(second, &status, WNOHANG), 0) << "the second run did not wait for the lock";
  EXPECT_FALSE(std::filesystem::exists(work / "materials.h5"));
  held.reset();
  ASSERT_EQ(waitpid(second, &status, 0), second);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream log(work / "second.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("waiting for the run of hexflesh-layers (pid " + std::to_string(getpid()) + ")"),
            std::string::npos)
      << text;
  EXPECT_EQ(hashFile(work / "materials.h5"), hashFile(complete_ / "materials.h5"));
}

}  // namespace
}  // namespace hexflesh
