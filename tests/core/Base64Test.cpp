#include "hexflesh/util/Base64.h"

#include <gtest/gtest.h>

#include <string>

namespace hexflesh {
namespace {

std::string encode(const std::string& text) { return base64Encode(text.data(), text.size()); }

// The test vectors of RFC 4648, section 10: every length of the last group.
TEST(Base64, EncodesTheVectorsOfRfc4648) {
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
}

// Bytes with the high bit set reach the last two letters of the alphabet.
TEST(Base64, EncodesHighBytesWithPlusAndSlash) {
  const unsigned char bytes[] = {0xfb, 0xff, 0xbf, 0x00};
  EXPECT_EQ(base64Encode(bytes, 3), "+/+/");
  EXPECT_EQ(base64Encode(bytes, 4), "+/+/AA==");
}

}  // namespace
}  // namespace hexflesh
