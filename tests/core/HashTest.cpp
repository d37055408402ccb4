#include "hexflesh/util/Hash.h"

#include <gtest/gtest.h>

#include <fstream>

namespace hexflesh {
namespace {

TEST(Hasher, StringsAreLengthPrefixed) {
  Hasher a, b;
  a.text("ab").text("c");
  b.text("a").text("bc");
  EXPECT_NE(a.hex(), b.hex());
  EXPECT_EQ(a.hex().size(), 32u);
}

TEST(Hasher, FileHashEqualsHashOfItsBytes) {
  const auto path = std::filesystem::temp_directory_path() / "hexflesh-hash-test.bin";
  const std::string content(3'000'000, 'x');  // spans several read buffers
  std::ofstream(path, std::ios::binary) << content;
  Hasher direct;
  direct.bytes(content.data(), content.size());
  EXPECT_EQ(hashFile(path), direct.hex());
}

}  // namespace
}  // namespace hexflesh
