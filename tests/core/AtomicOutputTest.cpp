#include "hexflesh/util/AtomicOutput.h"

#include <gtest/gtest.h>

#include <fstream>

namespace hexflesh {
namespace {

TEST(AtomicOutput, NothingAppearsUntilCommitAndFailuresLeaveNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "hexflesh-atomic-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    AtomicOutput output;
    std::ofstream(output.add(dir / "a.txt")) << "partial";
    // Leaves scope without commit(), as a throwing stage would.
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  {
    AtomicOutput output;
    std::ofstream(output.add(dir / "a.txt")) << "done";
    EXPECT_FALSE(std::filesystem::exists(dir / "a.txt"));
    output.commit();
  }
  std::ifstream in(dir / "a.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "done");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

}  // namespace
}  // namespace hexflesh
