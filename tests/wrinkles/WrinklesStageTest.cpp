// hexflesh-wrinkles end to end: OBJ files written here in, the JSON, the table and the vertical-motion line
// out, and the bad inputs it must refuse without leaving an output behind.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "Scratch.h"
#include "TestMeshes.h"
#include "WrinkleSheets.h"

namespace hexflesh {
namespace {

using test::runCommand;
using test::scratchFolder;

const std::string kWrinkles = test::executable("wrinkles", "hexflesh-wrinkles");

struct Files {
  std::filesystem::path rest, deformed, small, output;
  SurfaceMesh restMesh, deformedMesh;  ///< what rest and deformed hold
};

Files writeSheets(const std::filesystem::path& folder) {
  Files files{
      folder / "rest.obj", folder / "deformed.obj", folder / "small.obj", folder / "out" / "wrinkles.json", {}, {}};
  files.restMesh = test::makeSheet(60, 0.5, test::flatSheet);
  // Horizontal furrows, and the skin moved up below z = 31.1 and down above it.
  files.deformedMesh = test::movedUp(
      test::makeSheet(60, 0.5, test::flatSheet, [](double, double t) { return 0.1 * std::cos(2 * M_PI * t / 5); }),
      [](double, double z) { return 0.05 * (31.1 - z); });
  test::writeObj(files.restMesh, files.rest.string());
  test::writeObj(files.deformedMesh, files.deformed.string());
  test::writeObj(test::makeSheet(30, 0.5, test::flatSheet), files.small.string());
  return files;
}

TEST(WrinklesStage, CountsTheFurrowsOfOneFrameAndWritesThemAsJson) {
  const Files files = writeSheets(scratchFolder());
  const auto result =
      runCommand(kWrinkles + " --rest " + files.rest.string() + " --deformed " + files.deformed.string() +
                 " --outward 0,-1,0 --up 0,0,1 --profiles 5 --output " + files.output.string());
  ASSERT_EQ(result.exitCode, 0) << result.output;
  EXPECT_NE(result.output.find("verdict: horizontal furrows"), std::string::npos) << result.output;
  std::ifstream in(files.output);
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["verdict"], "horizontal_furrows");
  EXPECT_EQ(report["rest"], files.rest.string());
  EXPECT_EQ(report["options"]["profiles"], 5);
  EXPECT_DOUBLE_EQ(report["options"]["window"].get<double>(), 10.0);
  ASSERT_EQ(report["vertical"]["profiles"].size(), 5u);
  const double kept =
      1 - std::exp(-2 * M_PI * M_PI * std::pow(report["options"]["low_pass_sigma"].get<double>(), 2) / 25);
  for (const auto& profile : report["vertical"]["profiles"]) {
    ASSERT_EQ(profile["furrow_count"], 10);
    EXPECT_NEAR(profile["furrows"][0]["up"].get<double>(), 7.5, 0.26);
    EXPECT_NEAR(profile["furrows"][3]["depth"].get<double>(), 0.2 * kept, 0.004);
  }
  EXPECT_EQ(report["vertical"]["furrows"], 50);
  EXPECT_EQ(report["horizontal"]["furrows"], 0);
  EXPECT_DOUBLE_EQ(report["horizontal"]["share_with_furrow"].get<double>(), 0.0);
  EXPECT_TRUE(report["horizontal"]["mean_spacing"].is_null());
  // The vertical motion: per vertical profile, and summed up in one line and one object.
  for (const auto& profile : report["vertical"]["profiles"]) {
    const auto& motion = profile["vertical_motion"];
    EXPECT_NEAR(motion["convergence"].get<double>(), 31.1, 1e-9);
    EXPECT_EQ(motion["crossings"], 1);
    EXPECT_NEAR(motion["bottom"].get<double>(), 0.05 * (31.1 - 5), 1e-9);
    EXPECT_NEAR(motion["top"].get<double>(), 0.05 * (31.1 - 55), 1e-9);
    EXPECT_DOUBLE_EQ(motion["max"].get<double>(), motion["bottom"].get<double>());
    EXPECT_DOUBLE_EQ(motion["min"].get<double>(), motion["top"].get<double>());
  }
  for (const auto& profile : report["horizontal"]["profiles"]) EXPECT_FALSE(profile.contains("vertical_motion"));
  const auto& motion = report["vertical_motion"];
  EXPECT_EQ(motion["sampled_profiles"], 5);
  EXPECT_EQ(motion["profiles_with_convergence"], 5);
  EXPECT_NEAR(motion["median_convergence"].get<double>(), 31.1, 1e-9);
  EXPECT_NEAR(motion["median_convergence_fraction"].get<double>(), (31.1 - 5) / 50, 1e-10);
  EXPECT_NE(result.output.find("vertical motion: changes sign from up (below) to down (above) on 5 of 5 vertical "
                               "profiles, median at 31.1 mm along up (52% of the region's height, 5.0 to 55.0 mm)"),
            std::string::npos)
      << result.output;

  // The same inputs give the same file.
  const auto again = files.output.parent_path() / "again.json";
  ASSERT_EQ(runCommand(kWrinkles + " --rest " + files.rest.string() + " --deformed " + files.deformed.string() +
                       " --profiles 5 --output " + again.string())
                .exitCode,
            0);
  std::ifstream first(files.output), second(again);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(first), {}),
            std::string(std::istreambuf_iterator<char>(second), {}));
}

// hexflesh-simulate's outputs (docs/solver.md, "Outputs"): the rest OBJ and a frame of the point cache
// give the measurement of the rest OBJ and that frame as an OBJ, the cache's positions rounded to float.
TEST(WrinklesStage, MeasuresAFrameOfAPointCacheAsTheSameFrameAsAMesh) {
  const auto folder = scratchFolder();
  const Files files = writeSheets(folder);
  test::writeText(folder / "frames.pc2", test::pointCacheBytes({files.restMesh, files.deformedMesh, files.restMesh}));
  test::writeObj(test::roundedToFloat(files.deformedMesh), (folder / "deformed-float.obj").string());
  const std::string common = " --outward 0,-1,0 --up 0,0,1 --profiles 5 --rest " + files.rest.string();
  const auto fromMesh = runCommand(kWrinkles + common + " --deformed " + (folder / "deformed-float.obj").string() +
                                   " --output " + (folder / "mesh.json").string());
  ASSERT_EQ(fromMesh.exitCode, 0) << fromMesh.output;
  const auto fromCache = runCommand(kWrinkles + common + " --deformed " + (folder / "frames.pc2").string() +
                                    " --frame 1 --output " + (folder / "cache.json").string());
  ASSERT_EQ(fromCache.exitCode, 0) << fromCache.output;
  std::ifstream meshFile(folder / "mesh.json"), cacheFile(folder / "cache.json");
  nlohmann::json mesh = nlohmann::json::parse(meshFile), cache = nlohmann::json::parse(cacheFile);
  EXPECT_EQ(cache["deformed_frame"], 1);
  EXPECT_EQ(cache["verdict"], "horizontal_furrows");
  for (nlohmann::json* report : {&mesh, &cache}) {
    report->erase("deformed");
    report->erase("deformed_frame");
  }
  EXPECT_EQ(cache, mesh);
  // The last frame (the default) is the rest: no furrows; a frame the cache lacks is refused.
  const auto last = runCommand(kWrinkles + common + " --deformed " + (folder / "frames.pc2").string() + " --output " +
                               (folder / "last.json").string());
  EXPECT_NE(last.output.find("verdict: no furrows"), std::string::npos) << last.output;
  const auto beyond = runCommand(kWrinkles + common + " --deformed " + (folder / "frames.pc2").string() +
                                 " --frame 3 --output " + (folder / "beyond.json").string());
  EXPECT_NE(beyond.exitCode, 0);
  EXPECT_NE(beyond.output.find("frame 3 asked for, the cache holds 3 frames (0 to 2)"), std::string::npos)
      << beyond.output;
  EXPECT_FALSE(std::filesystem::exists(folder / "beyond.json"));
}

TEST(WrinklesStage, SaysWhenTheVerticalMotionDoesNotChangeSign) {
  const Files files = writeSheets(scratchFolder());
  const auto result = runCommand(kWrinkles + " --rest " + files.rest.string() + " --deformed " + files.rest.string() +
                                 " --profiles 3 --output " + files.output.string());
  ASSERT_EQ(result.exitCode, 0) << result.output;
  EXPECT_NE(result.output.find("vertical motion: does not change sign from up (below) to down (above) on any of "
                               "the 3 vertical profiles"),
            std::string::npos)
      << result.output;
  std::ifstream in(files.output);
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["vertical_motion"]["profiles_with_convergence"], 0);
  EXPECT_TRUE(report["vertical_motion"]["median_convergence"].is_null());
  EXPECT_TRUE(report["vertical_motion"]["median_convergence_fraction"].is_null());
  EXPECT_TRUE(report["vertical"]["profiles"][0]["vertical_motion"]["convergence"].is_null());
}

TEST(WrinklesStage, RefusesBadInputsNamingTheFileOrOption) {
  const Files files = writeSheets(scratchFolder());
  const std::string base = kWrinkles + " --rest " + files.rest.string() + " --output " + files.output.string();
  struct Case {
    std::string arguments, expected;
  };
  const Case cases[] = {
      {" --deformed " + files.small.string(), files.small.string()},
      {" --deformed " + files.deformed.string() + " --outward 0,0,0", "--outward"},
      {" --deformed " + files.deformed.string() + " --up 0,2,0", "parallel"},
      {" --deformed " + files.deformed.string() + " --outward 0,-1", "--outward 0,-1: expected 3"},
      {" --deformed " + files.deformed.string() + " --up 0,x,1", "'x' is not a number"},
      {" --deformed " + files.deformed.string() + " --region 100,-1,100,120,1,120", "no profile hits"},
      {" --deformed " + files.deformed.string() + " --region 10,-1,10,5,1,50", "--region"},
      {" --deformed " + files.deformed.string() + " --min-depth 0", "--min-depth"},
      {" --deformed " + files.deformed.string() + " --margin 40", "--margin 40"},
      {" --deformed " + files.deformed.string() + " --frame 2", "--frame 2 picks a frame of a PC2 point cache"},
  };
  for (const Case& c : cases) {
    const auto result = runCommand(base + c.arguments);
    EXPECT_NE(result.exitCode, 0) << c.arguments;
    EXPECT_NE(result.output.find(c.expected), std::string::npos) << c.arguments << "\n" << result.output;
    EXPECT_NE(result.output.find("error"), std::string::npos) << result.output;
    EXPECT_FALSE(std::filesystem::exists(files.output)) << c.arguments;
  }
  const auto help = runCommand(kWrinkles + " --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--min-depth"), std::string::npos);
}

}  // namespace
}  // namespace hexflesh
