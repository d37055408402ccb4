// The centre-line file of hexflesh-fit-muscle --centre-line (docs/stages/fit-muscle.md): its points,
// comments and blank lines, and errors that name the file and the line.
#include <gtest/gtest.h>

#include <fstream>

#include "Scratch.h"
#include "hexflesh/fit-muscle/CentreLineFile.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

TEST(CentreLineFile, ReadsPointsSkippingCommentsAndBlankLines) {
  const auto points = parseCentreLine(
      "# zygomaticus, origin to insertion (mm)\n\n  -7.5 0 0   # the origin\r\n1e1 -2.5e-1 +3\n\t\n# end\n0.5 2 -4",
      "zyg.txt");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0], Eigen::Vector3d(-7.5, 0, 0));
  EXPECT_EQ(points[1], Eigen::Vector3d(10, -0.25, 3));
  EXPECT_EQ(points[2], Eigen::Vector3d(0.5, 2, -4));  // the last line needs no newline
}

TEST(CentreLineFile, ErrorsNameTheFileAndTheLine) {
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("0 0 0\n1 2\n", "c.txt"); }),
            "c.txt:2: expected three numbers 'x y z' (mm)");
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("0 0 0\n1 2 3 4\n", "c.txt"); }),
            "c.txt:2: expected three numbers 'x y z' (mm)");
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("0 0 0\n\n1,2,3\n", "c.txt"); }),
            "c.txt:3: expected three numbers 'x y z' (mm)");
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("0 0 0\n1 2 1e400\n", "c.txt"); }),
            "c.txt:2: expected three numbers 'x y z' (mm)");
  // A line that does not start with a number is refused, not skipped as if blank (it was, silently).
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("x y z\n0 0 0\n1 0 0\n", "c.txt"); }),
            "c.txt:1: expected three numbers 'x y z' (mm)");
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("# one point\n0 0 0\n", "c.txt"); }),
            "c.txt: a centre line needs at least 2 points, found 1");
  EXPECT_EQ(test::errorMessageOf([] { parseCentreLine("", "c.txt"); }),
            "c.txt: a centre line needs at least 2 points, found 0");
}

TEST(CentreLineFile, ReadsAFileAndRefusesWhatIsNotOne) {
  const auto folder = test::scratchFolder();
  std::ofstream(folder / "line.txt") << "0 0 0\n0 0 5\n";
  EXPECT_EQ(readCentreLine(folder / "line.txt"),
            (std::vector<Eigen::Vector3d>{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 5)}));
  std::ofstream(folder / "bad.txt") << "0 0 0\n0 0 five\n";
  EXPECT_EQ(test::errorMessageOf([&] { readCentreLine(folder / "bad.txt"); }),
            (folder / "bad.txt").string() + ":2: expected three numbers 'x y z' (mm)");
  EXPECT_EQ(test::errorMessageOf([&] { readCentreLine(folder / "missing.txt"); }),
            (folder / "missing.txt").string() + ": cannot open the centre line file");
  EXPECT_EQ(test::errorMessageOf([&] { readCentreLine(folder); }),
            folder.string() + ": is a directory, not a centre line file");
  {
    std::ofstream big(folder / "big.txt");
    big << std::string(maxCentreLineFileBytes + 1, '\n');
  }
  EXPECT_EQ(
      test::errorMessageOf([&] { readCentreLine(folder / "big.txt"); }),
      (folder / "big.txt").string() + ": more than 16 MiB, too large for a centre line file (one 'x y z' per line)");
}

}  // namespace
}  // namespace hexflesh
