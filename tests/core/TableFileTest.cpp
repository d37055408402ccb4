#include "hexflesh/hdf5/TableFile.h"

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iterator>
#include <thread>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "hexflesh-tests";
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::string fileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeSample(const std::filesystem::path& path) {
  TableFile file(path, TableFile::Mode::Create);
  file.write<double>("elements/weights", {0.25, 0.75, 1.0, 0.0, 0.5, 0.5}, {3, 2});
  file.write<std::int32_t>("elements/ijk", {1, 2, 3}, {1, 3}, true);
  file.writeStrings("volumes/names", {"skin", "muscle"});
  file.setAttribute("/", "version", std::string("1.2.3"));
  file.setAttribute("elements", "origin", std::vector<double>{0.5, -1.0, 2.0});
  file.createAppendable<float>("frames/u", {2, 3}, 4);
  const float row[6] = {1, 2, 3, 4, 5, 6};
  file.append<float>("frames/u", row, 1);
  file.append<float>("frames/u", row, 1);
  file.close();
}

TEST(TableFile, RoundTripsDatasetsStringsAndAttributes) {
  const auto path = scratch("roundtrip.h5");
  writeSample(path);
  TableFile file(path, TableFile::Mode::Read);
  std::vector<std::uint64_t> shape;
  EXPECT_EQ(file.read<double>("elements/weights", &shape), (std::vector<double>{0.25, 0.75, 1.0, 0.0, 0.5, 0.5}));
  EXPECT_EQ(shape, (std::vector<std::uint64_t>{3, 2}));
  EXPECT_EQ(file.read<std::int32_t>("elements/ijk"), (std::vector<std::int32_t>{1, 2, 3}));
  EXPECT_EQ(file.readStrings("volumes/names"), (std::vector<std::string>{"skin", "muscle"}));
  EXPECT_EQ(file.stringAttribute("/", "version"), "1.2.3");
  EXPECT_EQ(file.doubleAttribute("elements", "origin"), (std::vector<double>{0.5, -1.0, 2.0}));
  EXPECT_EQ(file.shape("frames/u"), (std::vector<std::uint64_t>{2, 2, 3}));
  EXPECT_FLOAT_EQ(file.read<float>("frames/u")[11], 6.0f);
  EXPECT_TRUE(file.exists("elements/ijk"));
  EXPECT_FALSE(file.exists("nodes/ijk"));
}

// HDF5 stamps an object it tracks the times of with time(nullptr), in whole seconds: the second file is
// written in a later second than the first ended in, so stored object times would make the bytes differ.
TEST(TableFile, SameDataWrittenInDifferentSecondsGivesSameBytes) {
  const auto first = scratch("same-a.h5"), second = scratch("same-b.h5");
  writeSample(first);
  const std::time_t firstWritten = std::time(nullptr);
  while (std::time(nullptr) <= firstWritten) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  writeSample(second);
  EXPECT_EQ(fileBytes(first), fileBytes(second));
}

TEST(TableFile, ErrorsNameTheFileAndDataset) {
  const auto path = scratch("errors.h5");
  writeSample(path);
  TableFile file(path, TableFile::Mode::Read);
  try {
    file.read<float>("elements/weights");
    FAIL() << "reading doubles as floats must throw";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("elements/weights"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("errors.h5"), std::string::npos);
  }
  EXPECT_THROW(file.read<double>("missing/table"), Error);
  EXPECT_THROW(TableFile(scratch("does-not-exist.h5"), TableFile::Mode::Read), Error);
}

}  // namespace
}  // namespace hexflesh
