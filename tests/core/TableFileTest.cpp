#include "hexflesh/hdf5/TableFile.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <thread>

#include <tbb/global_control.h>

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

// A compressed dataset and appended frames are stored as chunks that TableFile shuffles and deflates
// itself, several at once, as HDF5's own filters would: any HDF5 reader decodes them, the data reads back
// exactly, also across a last chunk that the data fills only in part, and the file's bytes do not depend
// on the thread count.
TEST(TableFile, DeflatedChunksReadBackAndKeepTheirBytesForAnyThreadCount) {
  std::vector<float> table(200003 * 3), frame(70001 * 3);
  for (std::size_t i = 0; i < table.size(); ++i) table[i] = float(std::sin(0.001 * double(i)) * 10.0);
  for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = float(i % 1000) * 0.125f;
  const auto write = [&](const std::filesystem::path& path, int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    TableFile file(path, TableFile::Mode::Create);
    file.write("table", table, {200003, 3}, true);
    file.createAppendable<float>("frames", {70001, 3}, 1);
    for (int f = 0; f < 3; ++f) {
      for (float& value : frame) value += 1.0f;
      file.append<float>("frames", frame.data(), 1);
    }
    file.close();
    for (float& value : frame) value -= 3.0f;
  };
  const auto one = scratch("chunks-1.h5"), two = scratch("chunks-2.h5");
  write(one, 1);
  write(two, 2);
  EXPECT_TRUE(fileBytes(one) == fileBytes(two)) << "the bytes depend on the thread count";
  EXPECT_LT(std::filesystem::file_size(one), (table.size() + 3 * frame.size()) * sizeof(float) / 2);

  TableFile file(one, TableFile::Mode::Read);
  EXPECT_EQ(file.read<float>("table"), table);
  const std::vector<float> frames = file.read<float>("frames");
  ASSERT_EQ(frames.size(), 3 * frame.size());
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t i = 0; i < frame.size(); i += 997)
      ASSERT_EQ(frames[f * frame.size() + i], frame[i] + float(f + 1)) << f << " " << i;
  EXPECT_EQ(frames.back(), frame.back() + 3.0f);

  // HDF5's own tool sees chunks of about 256 KiB (a table) and 64 KiB (a frame, which is written while
  // the solver steps on) under its shuffle and deflate filters.
  const auto listing = scratch("chunks.txt");
  ASSERT_EQ(
      std::system(("h5ls -v " + one.string() + "/table " + one.string() + "/frames > " + listing.string()).c_str()), 0);
  const std::string text = fileBytes(listing);
  EXPECT_NE(text.find("Chunks:    {21845, 3}"), std::string::npos) << text;
  EXPECT_NE(text.find("Chunks:    {1, 5461, 3}"), std::string::npos) << text;
  EXPECT_NE(text.find("shuffle"), std::string::npos) << text;
  EXPECT_NE(text.find("deflate"), std::string::npos) << text;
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

TEST(TableFile, VirtualRowsReadTheSourcesRowsAndCopiesCarryGroups) {
  const auto folder = scratch("virtual");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder / "parts");
  // Two parts of a 5 x 2 table: rows 0, 3, 4 in the first, rows 1, 2 in the second.
  {
    TableFile a(folder / "parts" / "a.h5", TableFile::Mode::Create);
    a.write("rows", std::vector<std::int32_t>{0, 1, 30, 31, 40, 41}, {3, 2}, true);
    a.writeStrings("names/list", {"x", "y"});
    a.setAttribute("names/list", "note", std::string("kept"));
    a.close();
    TableFile b(folder / "parts" / "b.h5", TableFile::Mode::Create);
    b.write("rows", std::vector<std::int32_t>{10, 11, 20, 21}, {2, 2});
    b.close();
  }
  {
    const TableFile a(folder / "parts" / "a.h5", TableFile::Mode::Read);
    const TableFile b(folder / "parts" / "b.h5", TableFile::Mode::Read);
    TableFile joined(folder / "joined.h5", TableFile::Mode::Create);
    joined.writeVirtualRows(
        "rows", 5, a,
        {{"parts/a.h5", "rows", 3, 0, 0, 1}, {"parts/b.h5", "rows", 2, 0, 1, 2}, {"parts/a.h5", "rows", 3, 1, 3, 2}});
    joined.copyFrom(a, "names");
    EXPECT_EQ(joined.datasetNames(), (std::vector<std::string>{"names/list", "rows"}));
    joined.close();
  }
  // Read from another folder: the sources are found relative to the joined file.
  const auto previous = std::filesystem::current_path();
  std::filesystem::current_path(folder / "parts");
  const TableFile joined(folder / "joined.h5", TableFile::Mode::Read);
  std::vector<std::uint64_t> shape;
  EXPECT_EQ(joined.read<std::int32_t>("rows", &shape),
            (std::vector<std::int32_t>{0, 1, 10, 11, 20, 21, 30, 31, 40, 41}));
  std::filesystem::current_path(previous);
  EXPECT_EQ(shape, (std::vector<std::uint64_t>{5, 2}));
  EXPECT_EQ(joined.readStrings("names/list"), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(joined.stringAttribute("names/list", "note"), "kept");
  // A mapping past the end of its source is refused before anything is created.
  TableFile bad(folder / "bad.h5", TableFile::Mode::Create);
  const TableFile a(folder / "parts" / "a.h5", TableFile::Mode::Read);
  EXPECT_THROW(bad.writeVirtualRows("rows", 5, a, {{"parts/a.h5", "rows", 3, 2, 0, 2}}), Error);
}

}  // namespace
}  // namespace hexflesh
