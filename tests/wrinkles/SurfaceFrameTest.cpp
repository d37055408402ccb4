// readSurfaceFrame: a simulated surface's OBJ frame read vertex for vertex, against the welding mesh
// loader and against hand-written files.
#include <gtest/gtest.h>

#include "Scratch.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/wrinkles/SurfaceFrame.h"

namespace hexflesh {
namespace {

TEST(SurfaceFrame, KeepsCoincidentVerticesThatTheMeshLoaderWelds) {
  // Two triangles of a strip whose vertices 1 and 3 were written at the same position (two vertices of
  // a bound surface that a frame's 7 digits cannot tell apart).
  const auto folder = test::scratchFolder();
  const auto path = folder / "frame.obj";
  test::writeText(path, "# a frame\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nf 4 5 3\n");
  const SurfaceMesh frame = readSurfaceFrame(path, "skin");
  ASSERT_EQ(frame.vertices.size(), 5u);
  EXPECT_EQ(frame.triangles, (std::vector<std::array<std::int32_t, 3>>{{0, 1, 2}, {3, 4, 2}}));
  EXPECT_EQ(frame.vertices[4], Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(loadSurfaceMesh(path, "skin").vertices.size(), 4u);
}

TEST(SurfaceFrame, SplitsPolygonsAndReadsRelativeAndSlashedIndices) {
  const auto folder = test::scratchFolder();
  const auto path = folder / "quad.obj";
  test::writeText(path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -1\n");
  const SurfaceMesh frame = readSurfaceFrame(path, "quad");
  EXPECT_EQ(frame.triangles, (std::vector<std::array<std::int32_t, 3>>{{0, 1, 2}, {0, 2, 3}, {0, 1, 3}}));
}

TEST(SurfaceFrame, RefusesMalformedFramesNamingTheLine) {
  const auto folder = test::scratchFolder();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"v 0 0\nf 1 1 1\n", ":1: a vertex needs three finite coordinates"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: vertex index 4 out of range (1 to 3)"},
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", ":3: a face needs at least 3 vertices"},
      {"v 0 0 0\nf a b c\n", ":2: 'a' is not a vertex index"},
      {"v 0 0 0\n", "has no triangles"}};
  for (const auto& [text, message] : cases) {
    const auto path = folder / "bad.obj";
    test::writeText(path, text);
    try {
      readSurfaceFrame(path, "bad");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find(message), std::string::npos) << error.what();
    }
  }
  EXPECT_THROW(readSurfaceFrame(folder / "missing.obj", "missing"), Error);
}

}  // namespace
}  // namespace hexflesh
