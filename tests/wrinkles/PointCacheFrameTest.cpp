// readPointCacheFrame: frames of PC2 point caches written here byte by byte, read onto a rest surface,
// and every malformed cache refused with the file named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/wrinkles/PointCacheFrame.h"

namespace hexflesh {
namespace {

SurfaceMesh restSquare() {
  SurfaceMesh rest;
  rest.name = "square";
  rest.file = "square.obj";
  rest.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  rest.triangles = {{0, 1, 2}, {1, 3, 2}};
  return rest;
}

/// A cache of `frames` frames of `points` points, point p of frame f at (p + f / 4, 2 p, −f).
std::string pointCache(std::int32_t points, std::int32_t frames, std::int32_t version = 1) {
  std::vector<SurfaceMesh> meshes(static_cast<std::size_t>(frames));
  for (std::int32_t f = 0; f < frames; ++f)
    for (std::int32_t p = 0; p < points; ++p) meshes[std::size_t(f)].vertices.emplace_back(p + f / 4.0, 2.0 * p, -f);
  if (frames > 0) return test::pointCacheBytes(meshes, version);
  std::string header = pointCache(points, 1, version).substr(0, 32);  // the header alone, with no frame
  std::memcpy(&header[28], &frames, sizeof(frames));
  return header;
}

TEST(PointCacheFrame, ReadsTheFrameAskedForOntoTheRestSurfacesTriangles) {
  const auto path = test::scratchFolder() / "square.pc2";
  test::writeText(path, pointCache(4, 3));
  const SurfaceMesh rest = restSquare();
  for (const std::int64_t asked : {0, 1, 2, -1, -3}) {
    const std::int64_t frame = asked < 0 ? 3 + asked : asked;
    const SurfaceMesh moved = readPointCacheFrame(path, asked, rest, "deformed");
    EXPECT_EQ(moved.name, "deformed");
    EXPECT_EQ(moved.file, path);
    EXPECT_EQ(moved.triangles, rest.triangles);
    ASSERT_EQ(moved.vertices.size(), 4u);
    for (int p = 0; p < 4; ++p)
      EXPECT_EQ(moved.vertices[std::size_t(p)], Eigen::Vector3d(p + frame / 4.0, 2.0 * p, -double(frame)))
          << "frame " << asked << " point " << p;
  }
}

TEST(PointCacheFrame, RefusesMalformedCachesNamingTheFile) {
  const auto folder = test::scratchFolder();
  const SurfaceMesh rest = restSquare();
  std::string withNan = pointCache(4, 2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&withNan[32 + 12 * 4 + 12 * 2 + 4], &nan, 4);  // frame 1, point 2, y
  std::string signature = pointCache(4, 1);
  signature[0] = 'Q';
  struct Case {
    std::string bytes;
    std::int64_t frame;
    std::string message;
  };
  const std::vector<Case> cases = {
      {std::string("POINTCACHE2\0", 12), 0, "12 bytes, shorter than a PC2 header (32 bytes)"},
      {signature, 0, "not a PC2 point cache (no POINTCACHE2 signature)"},
      {pointCache(4, 1, 2), 0, "PC2 version 2, only version 1 is read"},
      {pointCache(3, 1), 0, "3 points per frame, but surface 'deformed' (square.obj) has 4 vertices"},
      {pointCache(4, 2).substr(0, 32 + 48 + 20), 0, "100 bytes, not the header's 2 frames of 4 points (128 bytes)"},
      {pointCache(4, 2) + "x", 0, "129 bytes, not the header's 2 frames of 4 points (128 bytes)"},
      {pointCache(4, 2), 2, "frame 2 asked for, the cache holds 2 frames (0 to 1)"},
      {pointCache(4, 2), -3, "frame -3 asked for, the cache holds 2 frames (0 to 1)"},
      {pointCache(4, 0), -1, "frame -1 asked for, the cache holds no frame"},
      {withNan, 1, "frame 1 moves vertex 2 to a non-finite position"},
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto path = folder / ("case" + std::to_string(c) + ".pc2");
    test::writeText(path, cases[c].bytes);
    const std::string message =
        test::errorMessageOf([&] { readPointCacheFrame(path, cases[c].frame, rest, "deformed"); });
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(cases[c].message), std::string::npos) << "case " << c << ": " << message;
  }
  // The frame before the damaged one still reads.
  const auto damaged = folder / "case9.pc2";
  EXPECT_NO_THROW(readPointCacheFrame(damaged, 0, rest, "deformed"));
  EXPECT_NE(test::errorMessageOf([&] {
              readPointCacheFrame(folder / "none.pc2", 0, rest, "deformed");
            }).find("cannot open the point cache of surface 'deformed'"),
            std::string::npos);
}

}  // namespace
}  // namespace hexflesh
