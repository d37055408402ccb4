// The Snakemake workflow of pipelines/ through its driver, pipelines/hexflesh, on the skin block: the
// dry run lists the expected jobs, a second run does nothing, a layer-thickness change reruns layers
// and what reads materials.h5 but not voxelise, a 4-chunk run gives the unchunked model.h5, a
// missing profile is refused, a run killed in the middle of a stage resumes to the same results, a
// table damaged or cut after its run is made again with what follows, a rerun after the driver was
// killed waits for the stage it left running, and model, work and stages paths holding spaces,
// unicode and quotes work and keep every file in the work folder.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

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

void replaceInFile(const fs::path& path, const std::string& from, const std::string& to) {
  std::string text = readText(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  writeText(path, text);
}

/// The path as one word of a shell command: in single quotes, each ' as '\''.
std::string quoted(const fs::path& path) {
  std::string word = "'";
  for (const char c : path.string()) word += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return word + "'";
}

/// Every file and folder under `folder`, as paths relative to it; of the folder `skip`, only its name.
std::set<std::string> listing(const fs::path& folder, const fs::path& skip = {}) {
  std::set<std::string> paths;
  for (auto entry = fs::recursive_directory_iterator(folder); entry != fs::recursive_directory_iterator(); ++entry) {
    paths.insert(fs::relative(entry->path(), folder).string());
    if (entry->path() == skip) entry.disable_recursion_pending();
  }
  return paths;
}

/// Whether two files hold the same bytes (without printing megabytes of them when they do not).
bool sameBytes(const fs::path& a, const fs::path& b) { return readText(a) == readText(b); }

/// Inverts one byte in the middle of `path` and keeps its modification time: damage that Snakemake,
/// which looks at times only, cannot see (bit rot, a copy that keeps the times).
void flipByteKeepingTime(const fs::path& path) {
  const auto time = fs::last_write_time(path);
  const auto at = static_cast<std::streamoff>(fs::file_size(path) / 2);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  char byte = 0;
  file.seekg(at);
  file.read(&byte, 1);
  byte = static_cast<char>(~byte);
  file.seekp(at);
  file.write(&byte, 1);
  file.close();
  fs::last_write_time(path, time);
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
  const std::map<std::string, int> expected = {{"voxelise_chunk", 4}, {"layers_chunk", 4},
                                               {"fibres_chunk", 4},   {"boundary_chunk", 4},
                                               {"assemble_part", 4},  {"merge_voxelise", 1},
                                               {"merge_layers", 1},   {"merge_fibres", 1},
                                               {"merge_boundary", 1}, {"bind", 1},
                                               {"assemble", 1},       {"export_inp", 1},
                                               {"simulate", 1},       {"all", 1}};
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

TEST_F(Pipeline, PathsWithSpacesUnicodeAndQuotesWork) {
  // The model folder (and so the scenario beside model.yaml), the work folder and the stages folder
  // hold spaces, unicode, both quotes and what a shell or Snakemake's YAML --config values would read
  // otherwise: $, `, \, " #", ": " and a glob.
  const std::string odd = "é 脸 it's \"quoted\" $HOME `x` \\ #1 a: b [c]*";
  const fs::path modelFolder = folder_ / ("model " + odd);
  const fs::path work = folder_ / ("work " + odd);
  const fs::path stages = folder_ / ("stages " + odd);
  fs::create_directories(modelFolder);
  copyExample("skin_block", modelFolder);
  for (const std::string stage :
       {"voxelise", "layers", "fibres", "boundary", "merge", "bind", "assemble", "simulate", "report"}) {
    const fs::path built = executable(stage, "hexflesh-" + stage);
    if (!fs::exists(built)) continue;  // the report, where VTK is missing
    fs::create_directories(stages / stage);
    fs::create_symlink(built, stages / stage / ("hexflesh-" + stage));
  }
  const std::set<std::string> before = listing(folder_);

  const std::string command = kDriver + " run " + quoted(modelFolder / "model.yaml") + " --work " + quoted(work) +
                              " --stages " + quoted(stages) + " --cores 2 --steps 2 --gltf --obj-frames";
  const CommandResult result = runCommand(command);
  ASSERT_EQ(result.exitCode, 0) << result.output;
  EXPECT_TRUE(fs::exists(work / "sim" / "sim.h5")) << result.output;
  EXPECT_TRUE(fs::exists(work / "sim" / "surfaces" / "skin_top.glb")) << "--gltf wrote no glTF file";
  EXPECT_TRUE(fs::exists(work / "sim" / "surfaces" / "skin_top" / "skin_top_00000.obj"))
      << "--obj-frames wrote no OBJ frame";
  // Every stage's log is in the work folder, and holds what the stage printed.
  std::set<std::string> logs;
  for (const auto& entry : fs::directory_iterator(work / "logs")) {
    logs.insert(entry.path().filename().string());
    EXPECT_GT(fs::file_size(entry.path()), 0u) << entry.path() << " is empty";
  }
  std::set<std::string> expected = {"voxelise.log", "layers.log",   "fibres.log",  "boundary.log",
                                    "bind.log",     "assemble.log", "simulate.log"};
  if (fs::exists(executable("report", "hexflesh-report"))) expected.insert("report.log");
  EXPECT_EQ(logs, expected);
  // Nothing was written beside the work folder, nor into the model's folder or the stages folder.
  std::set<std::string> after = listing(folder_, work);
  EXPECT_EQ(after.erase(work.filename().string()), 1u);
  EXPECT_EQ(after, before);

  // A second run finds everything up to date.
  const CommandResult again = runCommand(command);
  ASSERT_EQ(again.exitCode, 0) << again.output;
  EXPECT_NE(again.output.find("Nothing to be done"), std::string::npos) << again.output;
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
  // A thicker dermis reruns the layers of both chunks; chunk 1's voxelise outputs, swapped for chunk
  // 0's with their manifest (a complete, recorded run, so not taken as damaged, but of the other
  // chunk) and with their times kept, so that nothing else reruns, make that job fail.
  const fs::path chunk0 = work / "chunk-0-of-2";
  const fs::path chunk1 = work / "chunk-1-of-2";
  const fs::path saved = folder_ / "chunk-1-voxelise";
  const std::vector<std::string> voxelise = {"elements.h5", "voxels.vdb", "voxelise.report.json",
                                             "voxelise.manifest.json"};
  fs::create_directories(saved);
  std::map<std::string, fs::file_time_type> times;
  for (const std::string& file : voxelise) {
    times[file] = fs::last_write_time(chunk1 / file);
    fs::rename(chunk1 / file, saved / file);
    fs::copy_file(chunk0 / file, chunk1 / file);
    fs::last_write_time(chunk1 / file, times[file]);
  }
  replaceInFile(model(), "thickness: 1.8", "thickness: 1.5");
  const CommandResult failed = runCommand(run(model(), work, "--chunks 2"));
  EXPECT_NE(failed.exitCode, 0);
  EXPECT_NE(failed.output.find("Error in rule layers_chunk"), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("k=1"), std::string::npos) << failed.output;
  EXPECT_FALSE(fs::exists(chunk1 / "materials.h5"));

  // With chunk 1's own outputs back, the next run redoes chunk 1's layers only, then what follows.
  for (const std::string& file : voxelise) {
    fs::remove(chunk1 / file);
    fs::rename(saved / file, chunk1 / file);
    fs::last_write_time(chunk1 / file, times[file]);
  }
  const CommandResult dry = runCommand(run(model(), work, "--chunks 2 --dry-run"));
  ASSERT_EQ(dry.exitCode, 0) << dry.output;
  // Chunk 0's layers ran in the failed run: only chunk 1's reruns. The parts follow their chunk's
  // tables: chunk 1's reruns, chunk 0's only if the failed run stopped before it.
  std::map<std::string, int> expected = {{"layers_chunk", 1}, {"merge_layers", 1}, {"assemble_part", 1},
                                         {"assemble", 1},     {"export_inp", 1},   {"simulate", 1},
                                         {"all", 1}};
  const std::map<std::string, int> planned = jobCounts(dry.output);
  if (planned.count("assemble_part") && planned.at("assemble_part") == 2) expected["assemble_part"] = 2;
  EXPECT_EQ(planned, withReport(expected)) << dry.output;
  EXPECT_EQ(dry.output.find("output: " + (chunk0 / "materials.h5").string()), std::string::npos) << dry.output;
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

TEST_F(Pipeline, ADamagedOrCutTableIsMadeAgainWithWhatFollows) {
  // Snakemake takes a file that exists as made; the stages' manifests hold each output's checksum and
  // a later stage refuses a table that differs. The rerun must make the damaged stage's outputs again
  // (and so all that reads them), not fail at the next stage on every run. A damaged manifest is no
  // record of the run either, and is treated alike.
  const fs::path work = folder_ / "work";
  const fs::path first = folder_ / "first";
  const CommandResult made = runCommand(run(model(), work));
  ASSERT_EQ(made.exitCode, 0) << made.output;
  fs::create_directories(first);
  for (const std::string file : {"elements.h5", "voxelise.manifest.json", "binding.h5", "model.h5"})
    fs::copy_file(work / file, first / file);

  struct Damage {
    std::string what;
    std::string table;                ///< the file damaged
    std::string stage;                ///< the stage that wrote it, which must run again
    std::string said;                 ///< what the rerun must say, after "hexflesh-<stage> in <work>: "
    std::vector<std::string> stayed;  ///< rules that must not run
  };
  const std::vector<Damage> damages = {
      {"a flipped byte, its time kept",
       "elements.h5",
       "voxelise",
       "elements.h5 was changed since the run; removed elements.h5, voxels.vdb",
       {}},
      {"cut to half its length",
       "elements.h5",
       "voxelise",
       "elements.h5 was changed since the run; removed elements.h5, voxels.vdb",
       {}},
      {"cut to half its length",
       "voxelise.manifest.json",
       "voxelise",
       "voxelise.manifest.json is not a complete record of a run (damaged, cut short or of another version); "
       "removed elements.h5, voxels.vdb, voxelise.manifest.json",
       {}},
      {"a flipped byte, its time kept",
       "binding.h5",
       "bind",
       "binding.h5 was changed since the run; removed binding.h5",
       {"voxelise", "layers", "fibres", "boundary"}},
      // Outputs without the record of their run (as a run killed between its renames and its record
      // leaves them): no later stage takes them.
      {"removed",
       "bind.manifest.json",
       "bind",
       "binding.h5 is there without bind.manifest.json, the record of its run; removed binding.h5",
       {"voxelise", "layers", "fibres", "boundary"}},
  };
  for (const Damage& damage : damages) {
    SCOPED_TRACE(damage.table + ", " + damage.what);
    const bool removed = damage.what == "removed";
    if (removed)
      ASSERT_TRUE(fs::remove(work / damage.table));
    else if (damage.what.rfind("cut", 0) == 0)
      fs::resize_file(work / damage.table, fs::file_size(work / damage.table) / 2);
    else
      flipByteKeepingTime(work / damage.table);
    const std::string damaged = removed ? "" : readText(work / damage.table);
    if (!removed) {
      ASSERT_FALSE(sameBytes(work / damage.table, first / damage.table));
    }
    if (&damage == &damages.front()) {
      // A dry run says what a run would do, and touches nothing.
      const CommandResult dry = runCommand(run(model(), work, "--dry-run"));
      ASSERT_EQ(dry.exitCode, 0) << dry.output;
      EXPECT_NE(dry.output.find("hexflesh-voxelise in " + work.string() +
                                ": elements.h5 was changed since the run; a run (without --dry-run) removes "
                                "elements.h5"),
                std::string::npos)
          << dry.output;
      EXPECT_TRUE(readText(work / damage.table) == damaged) << "the dry run changed " << damage.table;
      EXPECT_TRUE(fs::exists(work / "voxelise.manifest.json"));
    }
    fs::remove(work / "logs" / (damage.stage + ".log"));

    const CommandResult rerun = runCommand(run(model(), work));
    ASSERT_EQ(rerun.exitCode, 0) << rerun.output;
    EXPECT_NE(rerun.output.find("hexflesh-" + damage.stage + " in " + work.string() + ": " + damage.said),
              std::string::npos)
        << rerun.output;
    EXPECT_NE(rerun.output.find("rule " + damage.stage + ":"), std::string::npos) << rerun.output;
    for (const std::string& rule : damage.stayed)
      EXPECT_EQ(rerun.output.find("rule " + rule + ":"), std::string::npos) << rule << " ran:\n" << rerun.output;
    // The stage ran (its log is back) and made the first run's file again, byte for byte; the model too.
    const fs::path log = work / "logs" / (damage.stage + ".log");
    EXPECT_TRUE(fs::exists(log) && fs::file_size(log) > 0) << damage.stage << " did not run: no " << log;
    EXPECT_TRUE(sameBytes(work / "elements.h5", first / "elements.h5")) << "elements.h5 is not the first run's";
    if (damage.table == "voxelise.manifest.json") {
      // voxels.vdb (a fresh UUID) and the report (times) differ from run to run; the key and the table not.
      const auto recorded = nlohmann::json::parse(readText(work / damage.table));
      const auto before = nlohmann::json::parse(readText(first / damage.table));
      EXPECT_EQ(recorded["key"], before["key"]);
      EXPECT_EQ(recorded["outputs"][0], before["outputs"][0]);
      EXPECT_EQ(recorded["outputs"][0]["file"], "elements.h5");
    } else if (removed) {
      EXPECT_TRUE(fs::exists(work / damage.table)) << damage.table << " was not written again";
      EXPECT_TRUE(sameBytes(work / "binding.h5", first / "binding.h5")) << "binding.h5 is not the first run's";
    } else {
      EXPECT_TRUE(sameBytes(work / damage.table, first / damage.table)) << damage.table << " is not the first run's";
    }
    const CommandResult diff =
        runCommand("h5diff " + (first / "model.h5").string() + " " + (work / "model.h5").string());
    EXPECT_EQ(diff.exitCode, 0) << diff.output;
  }
  const CommandResult again = runCommand(run(model(), work));
  ASSERT_EQ(again.exitCode, 0) << again.output;
  EXPECT_NE(again.output.find("Nothing to be done"), std::string::npos) << again.output;
}

TEST_F(Pipeline, ADamagedChunkTableIsMadeAgainInThatChunkOnly) {
  const fs::path work = folder_ / "work";
  const CommandResult made = runCommand(run(model(), work, "--chunks 2"));
  ASSERT_EQ(made.exitCode, 0) << made.output;
  const fs::path chunk = work / "chunk-1-of-2";
  const fs::path first = folder_ / "first";
  fs::create_directories(first);
  fs::copy_file(chunk / "elements.h5", first / "elements.h5");
  fs::copy_file(work / "model.h5", first / "model.h5");
  flipByteKeepingTime(chunk / "elements.h5");

  const CommandResult rerun = runCommand(run(model(), work, "--chunks 2"));
  ASSERT_EQ(rerun.exitCode, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("hexflesh-voxelise in " + chunk.string() +
                              ": elements.h5 was changed since the run; removed elements.h5"),
            std::string::npos)
      << rerun.output;
  EXPECT_NE(rerun.output.find("rule voxelise_chunk:"), std::string::npos) << rerun.output;
  EXPECT_NE(rerun.output.find("rule merge_voxelise:"), std::string::npos) << rerun.output;
  // Chunk 1's stages run again; of chunk 0 only its model part, which numbers its rows by every
  // chunk's elements.h5.
  const std::map<std::string, int> jobs = jobCounts(rerun.output);
  for (const char* stage : {"voxelise_chunk", "layers_chunk", "fibres_chunk", "boundary_chunk"})
    EXPECT_EQ(jobs.count(stage) ? jobs.at(stage) : 0, 1) << stage << "\n" << rerun.output;
  EXPECT_EQ(jobs.count("assemble_part") ? jobs.at("assemble_part") : 0, 2) << rerun.output;
  EXPECT_TRUE(sameBytes(chunk / "elements.h5", first / "elements.h5"))
      << "chunk 1's elements.h5 is not the first run's";
  EXPECT_TRUE(sameBytes(work / "model.h5", first / "model.h5")) << "model.h5 is not the first run's";
}

TEST_F(Pipeline, ARerunAfterTheDriverIsKilledWaitsForTheStageItLeftRunning) {
  // SIGKILL only the driver (its snakemake runs in the driver's pid) while a stage runs: the stage
  // is left an orphan, still writing the work folder, and the driver's run lock dies with the driver,
  // so a rerun starts at once. It must not run a second copy of the stage beside the orphan: the
  // stage's lock (StageLock, which simulate takes in sim/ as the others in the work folder) makes the rerun's
  // job wait until the orphan has finished.
  //
  // Deterministic by SIGSTOP, not by timing (tests/pipeline/kill_driver.sh): the script polls every
  // 5 ms for the stage's pid in its lock file (written once it holds the lock) and stops that process,
  // which then holds the lock for as long as the script wants; the rerun is started, seen waiting (its
  // log names the orphan's pid) while the lock stays taken, and only then is the orphan continued. The
  // one assumption is that the stage, once locked, runs for longer than one poll (layers and a 2-step
  // simulation run about a second on the skin block); if it did not, the script says so and the test
  // fails, never passes.
  struct Orphan {
    std::string stage;
    std::string comm;                 ///< its process name, as /proc/<pid>/comm holds it (15 characters at most)
    fs::path lock;                    ///< relative to the work folder
    std::vector<std::string> tables;  ///< compared with a run that was never killed (h5diff arguments)
  };
  const std::vector<Orphan> orphans = {
      {"layers",
       "hexflesh-layers",
       ".layers.lock",
       {"elements.h5", "materials.h5", "fibres.h5", "boundary.h5", "binding.h5", "model.h5"}},
      // sim.h5's frames: its attributes name the model file, which is in another folder.
      {"simulate", "hexflesh-simula", "sim/.simulate.lock", {"model.h5", "sim/sim.h5 /frames"}},
  };
  const CommandResult reference = runCommand(run(model(), folder_ / "reference"));
  ASSERT_EQ(reference.exitCode, 0) << reference.output;
  for (const Orphan& orphan : orphans) {
    SCOPED_TRACE("driver killed during " + orphan.stage);
    const fs::path work = folder_ / ("work-" + orphan.stage);
    const CommandResult killed = runCommand(
        quoted(fs::path(HEXFLESH_SOURCE_DIR) / "tests/pipeline/kill_driver.sh") + " " + quoted(work / orphan.lock) +
        " " + orphan.comm + " " + orphan.stage + " " + quoted(work / "logs" / (orphan.stage + ".log")) + " " +
        quoted(folder_ / ("killed-" + orphan.stage + ".log")) + " " +
        quoted(folder_ / ("rerun-" + orphan.stage + ".log")) + " -- " + run(model(), work));
    const std::string rerun = readText(folder_ / ("rerun-" + orphan.stage + ".log"));
    ASSERT_EQ(killed.exitCode, 0) << killed.output << readText(folder_ / ("killed-" + orphan.stage + ".log")) << rerun;
    EXPECT_NE(killed.output.find("rerun waited"), std::string::npos) << killed.output;
    EXPECT_NE(killed.output.find("rerun exit 0"), std::string::npos) << killed.output << rerun;
    if (orphan.stage == "layers") {
      // The rerun also says, as it starts, which stage of the killed run still writes the folder.
      std::smatch pid;
      ASSERT_TRUE(std::regex_search(killed.output, pid, std::regex("orphan (\\d+)"))) << killed.output;
      EXPECT_NE(rerun.find("hexflesh-layers (pid " + pid[1].str() + "), started by an earlier run, is still writing " +
                           work.string()),
                std::string::npos)
          << rerun;
    }
    for (const std::string& table : orphan.tables) {
      const std::string file = table.substr(0, table.find(' '));
      const std::string object = table.size() > file.size() ? table.substr(file.size()) : "";
      const CommandResult diff =
          runCommand("h5diff " + (folder_ / "reference" / file).string() + " " + (work / file).string() + object);
      EXPECT_EQ(diff.exitCode, 0) << table << ":\n" << diff.output;
    }
  }
}

}  // namespace
}  // namespace hexflesh::test
