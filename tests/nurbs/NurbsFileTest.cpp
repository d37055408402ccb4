#include "hexflesh/nurbs/NurbsFile.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "NurbsTestShapes.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

std::string toText(const NurbsSurface& surface) {
  std::ostringstream text;
  writeNurbsSurface(surface, text);
  return text.str();
}

// The message of reading `text` as file "muscle.nurbs", or "" if it reads.
std::string readError(const std::string& text) {
  std::istringstream input(text);
  try {
    readNurbsSurface(input, "muscle.nurbs");
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

// Replaces the `line`-th line (1-based) of text.
std::string withLine(const std::string& text, int line, const std::string& replacement) {
  std::istringstream input(text);
  std::string out, current;
  for (int number = 1; std::getline(input, current); ++number) out += (number == line ? replacement : current) + "\n";
  return out;
}

int lineOf(const std::string& text, const std::string& start) {
  std::istringstream input(text);
  std::string current;
  for (int number = 1; std::getline(input, current); ++number)
    if (current.rfind(start, 0) == 0) return number;
  return -1;
}

TEST(NurbsFile, WriteThenReadGivesTheIdenticalSurface) {
  for (NurbsSurface surface : {test::nurbsCylinder(4.5, 30.0), test::wavyPeriodicTube(5)}) {
    const auto path = std::filesystem::temp_directory_path() / ("hexflesh-nurbs-" + surface.name + ".nurbs");
    writeNurbsSurface(surface, path);
    const NurbsSurface back = readNurbsSurface(path);
    EXPECT_EQ(back.name, surface.name);
    EXPECT_EQ(back.degrees, surface.degrees);
    EXPECT_EQ(back.counts, surface.counts);
    EXPECT_EQ(back.knots, surface.knots);
    EXPECT_EQ(back.weights, surface.weights);
    EXPECT_EQ(back.controlPoints, surface.controlPoints);  // bitwise: 17 significant digits
    EXPECT_EQ(back.closedDirection, surface.closedDirection);
    EXPECT_EQ(back.alongDirection, surface.alongDirection);
    std::filesystem::remove(path);
  }
}

TEST(NurbsFile, ClosedAlongVIsRead) {
  // The same cylinder with u and v swapped: closed v, along u.
  const NurbsSurface cylinder = test::nurbsCylinder(2, 5);
  NurbsSurface swapped = cylinder;
  swapped.degrees = {cylinder.degrees[1], cylinder.degrees[0]};
  swapped.counts = {cylinder.counts[1], cylinder.counts[0]};
  swapped.knots = {cylinder.knots[1], cylinder.knots[0]};
  swapped.closedDirection = 1;
  swapped.alongDirection = 0;
  for (int j = 0; j < cylinder.counts[1]; ++j)
    for (int i = 0; i < cylinder.counts[0]; ++i) {
      swapped.controlPoints[swapped.index(j, i)] = cylinder.controlPoints[cylinder.index(i, j)];
      swapped.weights[swapped.index(j, i)] = cylinder.weights[cylinder.index(i, j)];
    }
  EXPECT_EQ(readError(toText(swapped)), "");
}

TEST(NurbsFile, BadInputsNameFileLineMuscleAndDefect) {
  const std::string good = toText(test::nurbsCylinder(4.5, 30.0));
  ASSERT_EQ(readError(good), "");
  const int knotsU = lineOf(good, "knots u"), knotsV = lineOf(good, "knots v"), points = lineOf(good, "points");
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {withLine(good, knotsV, "knots v 0 0 0 0 0.5 1 1 1"),
       fmt::format(
           "muscle.nurbs:{}: muscle 'cylinder': knot vector v has 8 values but control count 5 + degree 3 + 1 = 9",
           knotsV)},
      {withLine(good, knotsU, "knots u 0 0 0 0.25 0.25 0.5 0.4 0.75 0.75 1 1 1"),
       fmt::format("muscle.nurbs:{}: muscle 'cylinder': knot vector u decreases at position 6", knotsU)},
      {withLine(good, points + 1 + 9 * 2 + 3, "1 2 3 -0.5"),
       fmt::format("muscle.nurbs:{}: muscle 'cylinder': weight -0.5 of control point 21 is not positive",
                   points + 1 + 9 * 2 + 3)},
      {withLine(good, points + 1 + 9 * 1 + 8, "4.6 0 7.5 1"),
       fmt::format("muscle.nurbs:{}: muscle 'cylinder': net is not closed along u (clamped", points + 1 + 9 * 1 + 8)},
      {withLine(good, lineOf(good, "closed"), "closed w"), "direction 'w' must be u or v"},
      {withLine(good, lineOf(good, "along"), "along u"), "the along direction must differ from the closed direction"},
      {withLine(good, lineOf(good, "degrees"), "degrees 2 x"), "degree 'x' is not an integer"},
      {withLine(good, points + 3, "1 2 three 1"),
       fmt::format("muscle.nurbs:{}: muscle 'cylinder': z 'three' is not a number", points + 3)},
      {withLine(good, lineOf(good, "name"), "# no name"), "missing 'name' line"},
      {withLine(good, 1, "hexflesh-nurbs-surface 2"), "version 2 is not supported"},
      {"solid x\n", "not a hexflesh NURBS file"},
      {good + "1 2 3 1\n", "content after the 45 control points"},
      {withLine(good, points + 45, ""), "44 control points, but counts 9 x 5 need 45"},
      {withLine(good, lineOf(good, "counts"), "counts 9 5\nbogus 1"), "unknown keyword 'bogus'"},
  };
  for (const auto& c : cases) {
    const std::string message = readError(c.text);
    EXPECT_NE(message.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in '" << message << "'";
    EXPECT_EQ(message.rfind("muscle.nurbs:", 0), 0u) << message;
  }
}

TEST(NurbsFile, MissingFileIsNamed) {
  try {
    readNurbsSurface(std::filesystem::path("/nonexistent/frontalis.nurbs"));
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/frontalis.nurbs: cannot open"), std::string::npos);
  }
}

TEST(NurbsFile, WriterRefusesAnInvalidSurface) {
  NurbsSurface surface = test::nurbsCylinder(1, 1);
  surface.weights[0] = -1;
  const auto path = std::filesystem::temp_directory_path() / "hexflesh-nurbs-invalid.nurbs";
  EXPECT_THROW(writeNurbsSurface(surface, path), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace hexflesh
