// The corruption suite (docs/reliability.md, "Damaged tables"): every table a stage hands on is cut
// short, has bytes flipped at seeded offsets, or gets an index outside its table written through the
// HDF5 API (and then recorded as if its stage had written it, to reach the reader's own checks behind
// the checksum). Every stage that reads the table must then exit 1 with a message naming the file, and
// change nothing in the work folder.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdint>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "ReliabilityHarness.h"

namespace hexflesh {
namespace {

using test::CommandResult;
using test::runCommand;

/// One index to put outside its table: element (row, column) of an integer dataset.
struct IndexDamage {
  const char* dataset;
  std::uint64_t row;
  std::uint64_t column;  ///< 0 for a one-column dataset
  std::int64_t value;
  std::vector<const char*> readers = {};  ///< the stages that read this dataset; empty: every reader of the table
};

struct TableCase {
  const char* file;    ///< relative to the work folder
  const char* writer;  ///< the stage whose manifest lists it
  std::vector<const char*> readers;
  std::vector<IndexDamage> indices;
};

const std::vector<TableCase> kTables = {
    {"elements.h5",
     "voxelise",
     {"layers", "fibres", "boundary", "bind", "assemble"},
     {{"elements/voxel", 0, 0, 999999999, {"layers", "fibres", "boundary", "assemble"}},
      {"voxels/element", 5, 0, 999999999, {"layers", "fibres", "boundary", "assemble"}},
      {"elements/nodes", 0, 0, -7, {"boundary", "assemble"}},
      {"nodes/index", 3, 0, 99999, {"boundary", "assemble"}},
      {"voxels/index", 10, 1, -1, {"layers", "fibres", "boundary", "assemble"}},
      {"elements/index", 7, 2, 123456},
      {"volumes/by_winding", 0, 0, 7, {"layers", "fibres", "boundary", "assemble"}}}},
    {"materials.h5",
     "layers",
     {"assemble"},
     {{"elements/index", 0, 0, 77777}, {"layers/material", 0, 0, 99}, {"elements/epidermis_type", 0, 0, 9}}},
    {"fibres.h5", "fibres", {"assemble"}, {{"muscles/muscle/element", 0, 0, 99999999}}},
    {"boundary.h5",
     "boundary",
     {"assemble"},
     {{"nodes/restriction", 0, 0, 55},
      {"nodes/rigid_region", 0, 0, 55},
      {"nodes/kind", 0, 0, 200},
      {"nodes/anchor", 0, 0, 55}}},
    {"skull.sdf.vdb", "boundary", {"assemble"}, {}},
    {"binding.h5",
     "bind",
     {"assemble"},
     {{"surfaces/0/element", 0, 0, 99999999}, {"surfaces/0/triangles", 0, 0, 99999999}}},
    {"model.h5",
     "assemble",
     {"simulate"},
     {{"elements/nodes", 0, 0, 99999999},
      {"fibres/element", 0, 0, 99999999},
      {"surfaces/0/triangles", 0, 1, -3},
      {"nodes/kind", 0, 0, 77}}},
    // Only floats and attributes of sim.h5 are read (the report's pictures): its checksum is the defence.
    {"sim/sim.h5", "simulate", {"report"}, {}},
};

class CorruptTables : public test::CompleteSkinBlock {
 protected:
  /// A fresh copy of the complete work folder.
  static std::filesystem::path copyOfWork(const std::string& name) {
    const auto folder = std::filesystem::temp_directory_path() / "hexflesh-tests" / ("CorruptTables." + name);
    test::copyFolder(complete_, folder);
    return folder;
  }

  static CommandResult runReader(const std::string& stage, const std::filesystem::path& work) {
    if (stage == "simulate")
      return runCommand(test::executable("simulate", "hexflesh-simulate") + " --model " + (work / "model.h5").string() +
                        " --work " + (work / "sim-again").string() + " --scenario " + test::kSkinBlockScenario +
                        " --steps 2 --backend cpu");
    if (stage == "report")
      return runCommand(std::string(HEXFLESH_SOURCE_DIR) + "/pipelines/with-display.sh " +
                        test::executable("report", "hexflesh-report") + " --work " + work.string() + " --output " +
                        (work / "report-again").string());
    return runCommand(test::stageCommand(stage, work, "--force"));
  }

  /// Whether `stage` can run here: hexflesh-report is built only where VTK is, and needs Xvfb.
  static bool canRun(const std::string& stage) {
    if (stage != "report") return true;
    return std::filesystem::exists(test::executable("report", "hexflesh-report")) &&
           runCommand("command -v Xvfb").exitCode == 0;
  }

  /// Runs every reader of `table` on `work` and expects each to refuse it, naming the file, and to
  /// leave the folder as it was.
  static void expectEveryReaderRefuses(const TableCase& table, const std::filesystem::path& work,
                                       const std::string& damage, const std::vector<const char*>& readers = {}) {
    const auto before = test::folderRecord(work);
    for (const char* reader : readers.empty() ? table.readers : readers) {
      if (!canRun(reader)) {
        std::cout << "hexflesh-" << reader << " cannot run here (not built, or no Xvfb): " << table.file
                  << " is not checked through it\n";
        continue;
      }
      SCOPED_TRACE(std::string(table.file) + ", " + damage + ", read by " + reader);
      const CommandResult run = runReader(reader, work);
      EXPECT_EQ(run.exitCode, 1) << run.output;
      EXPECT_NE(run.output.find(table.file), std::string::npos) << run.output;
      EXPECT_NE(run.output.find("error:"), std::string::npos) << run.output;
      EXPECT_EQ(test::recordDifferences(before, test::folderRecord(work)), "") << "the failed run changed the folder";
    }
  }
};

void truncateToHalf(const std::filesystem::path& path) {
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
}

/// Flips every bit of one byte at an offset drawn from `seed`.
void flipByte(const std::filesystem::path& path, unsigned seed) {
  const auto size = std::filesystem::file_size(path);
  std::mt19937_64 random(seed);
  const auto offset = static_cast<std::streamoff>(random() % size);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekg(offset);
  char byte = 0;
  file.read(&byte, 1);
  byte = static_cast<char>(~byte);
  file.seekp(offset);
  file.write(&byte, 1);
}

/// Writes `damage.value` into one element of an integer dataset in place, converted to its type.
void writeIndex(const std::filesystem::path& path, const IndexDamage& damage) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0) << path;
  const hid_t dataset = H5Dopen2(file, damage.dataset, H5P_DEFAULT);
  ASSERT_GE(dataset, 0) << damage.dataset;
  const hid_t space = H5Dget_space(dataset);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t start[2] = {damage.row, damage.column}, count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hsize_t one = 1;
  const hid_t memory = H5Screate_simple(1, &one, nullptr);
  ASSERT_GE(rank, 1);
  ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_INT64, memory, space, H5P_DEFAULT, &damage.value), 0) << damage.dataset;
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(dataset);
  ASSERT_GE(H5Fclose(file), 0);
}

std::string safeName(std::string text) {
  for (char& c : text)
    if (c == '/' || c == '.') c = '_';
  return text;
}

TEST_F(CorruptTables, ACutTableIsRefusedByEveryReaderNamingIt) {
  for (const TableCase& table : kTables) {
    const auto work = copyOfWork(std::string("cut.") + safeName(table.file));
    truncateToHalf(work / table.file);
    expectEveryReaderRefuses(table, work, "cut to half");
  }
}

TEST_F(CorruptTables, FlippedBytesAreRefusedByEveryReaderNamingTheTable) {
  for (const TableCase& table : kTables)
    for (unsigned seed : {1u, 2u, 3u}) {
      const auto work = copyOfWork("flip." + safeName(table.file) + "." + std::to_string(seed));
      flipByte(work / table.file, seed);
      expectEveryReaderRefuses(table, work, "a byte flipped, seed " + std::to_string(seed));
    }
}

TEST_F(CorruptTables, AnIndexOutsideItsTableIsRefusedEvenWithAMatchingChecksum) {
  for (const TableCase& table : kTables)
    for (const IndexDamage& damage : table.indices) {
      const auto work = copyOfWork("index." + safeName(table.file) + "." + safeName(damage.dataset));
      writeIndex(work / table.file, damage);
      // First the checksum, then, recorded as if its stage wrote it, the reader's own checks.
      expectEveryReaderRefuses(table, work, std::string("an index outside its table in ") + damage.dataset);
      test::recordOutputsAgain(work, table.writer);
      expectEveryReaderRefuses(table, work,
                               std::string("an index outside its table in ") + damage.dataset + ", recorded again",
                               damage.readers);
    }
}

}  // namespace
}  // namespace hexflesh
