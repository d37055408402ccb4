// The Snakemake workflow of pipelines/ through its driver, pipelines/hexflesh, on the skin block: the
// dry run lists the expected jobs, a second run does nothing, a layer-thickness change reruns layers
// and what reads materials.h5 but not voxelise, a 4-chunk run gives the unchunked model.h5, a
// missing profile is refused, and a run killed in the middle of a stage resumes to the same results.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "Scratch.h"

namespace hexflesh::test {
namespace {

namespace fs = std::filesystem;

const std::string kDriver = std::string(HEXFLESH_SOURCE_DIR) + "/pipelines/hexflesh";
const std::string kStages = std::string(HEXFLESH_BINARY_DIR) + "/stages";

bool haveSnakemake() { return runCommand("command -v snakemake").exitCode == 0; }

std::string run(const fs::path& model, const fs::path& work, const std::string& extra = "") {
  return kDriver + " run " + model.string() + " --work " + work.string() + " --stages " + kStages +
         " --cores 2 --steps 2 " + extra;
}

/// The "Job stats" table of Snakemake's summary: jobs per rule (without the total).
std::map<std::string, int> jobCounts(const std::string& output) {
  std::map<std::string, int> jobs;
  const auto start = output.find("Job stats:");
  if (start == std::string::npos) return jobs;
  std::istringstream lines(output.substr(start));
  std::string line;
  const std::regex row(R"(^\s*([A-Za-z_][A-Za-z0-9_]*)\s+(\d+)(\s+\d+)*\s*$)");  // rule, count, threads
  std::smatch match;
  while (std::getline(lines, line)) {
    if (std::regex_match(line, match, row) && match[1] != "total") jobs[match[1]] = std::stoi(match[2]);
    if (line.find("total") != std::string::npos) break;
  }
  return jobs;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void replaceInFile(const fs::path& path, const std::string& from, const std::string& to) {
  std::string text = readText(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  writeText(path, text);
}

/// The jobs of a run that ends at the simulation, plus the report where hexflesh-report is built
/// (the workflow leaves it out elsewhere).
std::map<std::string, int> withReport(std::map<std::string, int> jobs) {
  if (fs::exists(executable("report", "hexflesh-report"))) jobs["report"] = 1;
  return jobs;
}

class Pipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveSnakemake())
      GTEST_SKIP() << "snakemake is not installed (scripts/install-deps.sh): pipeline tests skipped";
    for (const std::string stage : {"bind", "assemble", "simulate"})
      if (!fs::exists(executable(stage, "hexflesh-" + stage)))
        GTEST_SKIP() << "hexflesh-" << stage << " is not built: pipeline tests skipped";
    folder_ = scratchFolder();
    fs::create_directories(folder_ / "model");
    copyExample("skin_block", folder_ / "model");
  }
  fs::path model() const { return folder_ / "model" / "model.yaml"; }
  fs::path folder_;
};

TEST_F(Pipeline, DryRunListsEveryStageAndChunk) {
  const CommandResult result = runCommand(run(model(), folder_ / "work", "--chunks 4 --dry-run"));
  ASSERT_EQ(result.exitCode, 0) << result.output;
  const std::map<std::string, int> expected = {{"voxelise_chunk", 4}, {"layers_chunk", 4},   {"fibres_chunk", 4},
                                               {"boundary_chunk", 4}, {"merge_voxelise", 1}, {"merge_layers", 1},
                                               {"merge_fibres", 1},   {"merge_boundary", 1}, {"bind", 1},
                                               {"assemble", 1},       {"simulate", 1},       {"all", 1}};
  EXPECT_EQ(jobCounts(result.output), withReport(expected)) << result.output;
  EXPECT_FALSE(fs::exists(folder_ / "work" / "elements.h5"));
}

TEST_F(Pipeline, MissingProfileIsRefused) {
  const CommandResult result = runCommand(run(model(), folder_ / "work", "--profile nosuchcluster --dry-run"));
  EXPECT_NE(result.exitCode, 0);
  EXPECT_NE(result.output.find("profile 'nosuchcluster' does not exist"), std::string::npos) << result.output;
}

TEST_F(Pipeline, ResumesOnlyWhatChanged) {
  const fs::path work = folder_ / "work";
  const CommandResult first = runCommand(run(model(), work));
  ASSERT_EQ(first.exitCode, 0) << first.output;
  ASSERT_TRUE(fs::exists(work / "sim" / "sim.h5")) << first.output;

  const CommandResult second = runCommand(run(model(), work));
  ASSERT_EQ(second.exitCode, 0) << second.output;
  EXPECT_NE(second.output.find("Nothing to be done"), std::string::npos) << second.output;

  // A thicker dermis changes the layers stage's key only: layers and what reads materials.h5 rerun.
  const auto elementsTime = fs::last_write_time(work / "elements.h5");
  const std::string materialsBefore = readText(work / "materials.h5");
  replaceInFile(model(), "thickness: 1.8", "thickness: 1.5");
  const CommandResult dry = runCommand(run(model(), work, "--dry-run"));
  ASSERT_EQ(dry.exitCode, 0) << dry.output;
  const std::map<std::string, int> expected = {{"layers", 1}, {"assemble", 1}, {"simulate", 1}, {"all", 1}};
  EXPECT_EQ(jobCounts(dry.output), withReport(expected)) << dry.output;
  const CommandResult third = runCommand(run(model(), work));
  ASSERT_EQ(third.exitCode, 0) << third.output;
  EXPECT_EQ(fs::last_write_time(work / "elements.h5"), elementsTime);
  EXPECT_NE(readText(work / "materials.h5"), materialsBefore);

  // The scenario is the simulation's alone.
  replaceInFile(folder_ / "model" / "contraction.json", "\"damping\": 0.5", "\"damping\": 0.4");
  const CommandResult loading = runCommand(run(model(), work, "--dry-run"));
  ASSERT_EQ(loading.exitCode, 0) << loading.output;
  EXPECT_EQ(jobCounts(loading.output), withReport({{"simulate", 1}, {"all", 1}})) << loading.output;
}

TEST_F(Pipeline, FourChunksGiveTheUnchunkedModel) {
  const CommandResult whole = runCommand(run(model(), folder_ / "whole"));
  ASSERT_EQ(whole.exitCode, 0) << whole.output;
  const CommandResult chunked = runCommand(run(model(), folder_ / "chunked", "--chunks 4"));
  ASSERT_EQ(chunked.exitCode, 0) << chunked.output;
  for (const std::string table :
       {"elements.h5", "materials.h5", "fibres.h5", "boundary.h5", "binding.h5", "model.h5"}) {
    const CommandResult diff =
        runCommand("h5diff " + (folder_ / "whole" / table).string() + " " + (folder_ / "chunked" / table).string());
    EXPECT_EQ(diff.exitCode, 0) << table << ":\n" << diff.output;
  }
}

TEST_F(Pipeline, FailedChunkStopsTheRunIsNamedAndResumesFromThere) {
  const fs::path work = folder_ / "work";
  ASSERT_EQ(runCommand(run(model(), work, "--chunks 2")).exitCode, 0);
  // A thicker dermis reruns the layers of both chunks; chunk 1's elements.h5, swapped for something
  // that is no table (with its time kept, so that nothing else reruns), makes that job fail.
  const fs::path elements = work / "chunk-1-of-2" / "elements.h5";
  const auto elementsTime = fs::last_write_time(elements);
  fs::copy_file(elements, folder_ / "elements.h5");
  writeText(elements, "not an HDF5 file");
  fs::last_write_time(elements, elementsTime);
  replaceInFile(model(), "thickness: 1.8", "thickness: 1.5");
  const CommandResult failed = runCommand(run(model(), work, "--chunks 2"));
  EXPECT_NE(failed.exitCode, 0);
  EXPECT_NE(failed.output.find("Error in rule layers_chunk"), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("k=1"), std::string::npos) << failed.output;
  EXPECT_FALSE(fs::exists(work / "chunk-1-of-2" / "materials.h5"));

  // With the table back, the next run redoes chunk 1's layers only, then what follows.
  fs::remove(elements);
  fs::copy_file(folder_ / "elements.h5", elements);
  fs::last_write_time(elements, elementsTime);
  const CommandResult dry = runCommand(run(model(), work, "--chunks 2 --dry-run"));
  ASSERT_EQ(dry.exitCode, 0) << dry.output;
  const std::map<std::string, int> expected = {
      {"layers_chunk", 1}, {"merge_layers", 1}, {"assemble", 1}, {"simulate", 1}, {"all", 1}};
  EXPECT_EQ(jobCounts(dry.output), withReport(expected)) << dry.output;
  EXPECT_EQ(dry.output.find("k=0"), std::string::npos) << dry.output;
  const CommandResult resumed = runCommand(run(model(), work, "--chunks 2"));
  ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
}

TEST_F(Pipeline, KilledStageResumesToTheSameResults) {
  const fs::path work = folder_ / "work";
  // SIGKILL the run (snakemake, then the stage it is running) while the layers stage computes, then
  // run again. The stage is found by its command line, which names this test's own model file.
  const fs::path script = folder_ / "kill.sh";
  writeText(script, "#!/bin/bash\n" + run(model(), work) + " > " + (folder_ / "killed.log").string() +
                        " 2>&1 &\nrun=$!\n"
                        "stage=\nwhile [ -z \"$stage\" ]; do\n"
                        "  kill -0 $run 2> /dev/null || exit 3\n"
                        "  stage=$(pgrep -f 'hexflesh-layers --model " +
                        model().string() +
                        "')\n"
                        "  sleep 0.01\n"
                        "done\n"
                        "kill -KILL $run $stage\nwait $run\nexit 0\n");
  const CommandResult killed = runCommand("bash " + script.string());
  ASSERT_EQ(killed.exitCode, 0) << killed.output << readText(folder_ / "killed.log");
  EXPECT_FALSE(fs::exists(work / "sim" / "sim.h5"));
  const CommandResult resumed = runCommand(run(model(), work));
  ASSERT_EQ(resumed.exitCode, 0) << resumed.output;

  const CommandResult reference = runCommand(run(model(), folder_ / "reference"));
  ASSERT_EQ(reference.exitCode, 0) << reference.output;
  for (const std::string table : {"elements.h5", "materials.h5", "fibres.h5", "boundary.h5", "model.h5"}) {
    const CommandResult diff =
        runCommand("h5diff " + (folder_ / "reference" / table).string() + " " + (work / table).string());
    EXPECT_EQ(diff.exitCode, 0) << table << ":\n" << diff.output;
  }
}

}  // namespace
}  // namespace hexflesh::test
