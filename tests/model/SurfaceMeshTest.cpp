#include "hexflesh/mesh/SurfaceMesh.h"

#include <gtest/gtest.h>

#include "Scratch.h"
#include "TestMeshes.h"
#include "hexflesh/util/Error.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using test::scratchFolder;

std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(SurfaceMesh, ObjStlAsciiStlBinaryAndPlyGiveTheSameMeshAndTheSameVoxels) {
  const auto folder = scratchFolder();
  const SurfaceMesh sphere = test::roundedToFloat(test::makeSphere({0.25, 0.5, -0.125}, 5.0, 3));
  test::writeObj(sphere, folder / "s.obj");
  test::writeStlAscii(sphere, folder / "s_ascii.stl");
  writeBinaryStl(sphere, folder / "s_binary.stl");
  test::writePly(sphere, folder / "s.ply");
  const SurfaceMesh obj = loadSurfaceMesh(folder / "s.obj", "sphere");
  ASSERT_EQ(obj.vertices.size(), sphere.vertices.size());
  ASSERT_EQ(obj.triangles.size(), sphere.triangles.size());
  const VoxelModel reference = test::voxelise({{obj, 0}}, test::cubes(0.5, 4));
  for (const char* name : {"s_ascii.stl", "s_binary.stl", "s.ply"}) {
    const SurfaceMesh other = loadSurfaceMesh(folder / name, "sphere");
    EXPECT_EQ(other.vertices.size(), obj.vertices.size()) << name;  // STL corners are welded again
    EXPECT_EQ(other.triangles.size(), obj.triangles.size()) << name;
    EXPECT_TRUE(analyseTopology(other).closed()) << name;
    const VoxelModel model = test::voxelise({{other, 0}}, test::cubes(0.5, 4));
    EXPECT_EQ(model.voxels.index, reference.voxels.index) << name;
    EXPECT_EQ(model.voxels.insideSamples, reference.voxels.insideSamples) << name;
  }
}

TEST(SurfaceMesh, OpenRealMeshIsReportedWithItsBoundaryEdgeCount) {
  // The Demosthenes bust is open at its base: 67 boundary edges (shared/data/real/README.md).
  HEXFLESH_SKIP_WITHOUT_REAL_DATA("demosthenes-low-res.obj");
  const SurfaceMesh bust = loadSurfaceMesh(std::string(HEXFLESH_REAL_DATA) + "/demosthenes-low-res.obj", "bust");
  const MeshTopology topology = analyseTopology(bust);
  EXPECT_EQ(topology.boundaryEdges, 67);
  EXPECT_EQ(topology.holes, 1);
  EXPECT_EQ(topology.nonManifoldEdges, 0);
  const std::string message = errorOf([&] { requireClosed(bust); });
  EXPECT_NE(message.find("'bust'"), std::string::npos);
  EXPECT_NE(message.find("67 boundary edge"), std::string::npos);
  EXPECT_NE(message.find("demosthenes-low-res.obj"), std::string::npos);
}

TEST(SurfaceMesh, PlyHeaderWithoutItsEndIsAnErrorNotAHang) {
  // Found by fuzzing: assimp's PLY reader loops for ever on it.
  const auto folder = test::scratchFolder();
  test::writeText(folder / "open-header.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const std::string message = errorOf([&] { loadSurfaceMesh(folder / "open-header.ply", "skin"); });
  EXPECT_NE(message.find("open-header.ply"), std::string::npos) << message;
  EXPECT_NE(message.find("'skin'"), std::string::npos) << message;
  EXPECT_NE(message.find("end_header"), std::string::npos) << message;
  // Also found by fuzzing: a line of no PLY keyword, and the end_header line ending the file.
  test::writeText(folder / "stray-line.ply", "ply\nformat ascii 1.0\n3 1rtex_indices\nend_header");
  const std::string stray = errorOf([&] { loadSurfaceMesh(folder / "stray-line.ply", "skin"); });
  EXPECT_NE(stray.find("stray-line.ply"), std::string::npos) << stray;
  EXPECT_NE(stray.find("'3 1rtex_indices'"), std::string::npos) << stray;
  test::writeText(folder / "header-only.ply", "ply\nformat ascii 1.0\nelement vertex 0\nend_header");
  const std::string headerOnly = errorOf([&] { loadSurfaceMesh(folder / "header-only.ply", "skin"); });
  EXPECT_NE(headerOnly.find("ends the file"), std::string::npos) << headerOnly;
}

TEST(SurfaceMesh, RealClosedMeshIsClosed) {
  HEXFLESH_SKIP_WITHOUT_REAL_DATA("armadillo.obj");
  const SurfaceMesh armadillo = loadSurfaceMesh(std::string(HEXFLESH_REAL_DATA) + "/armadillo.obj", "armadillo");
  EXPECT_EQ(armadillo.vertices.size(), 14587u);
  EXPECT_EQ(armadillo.triangles.size(), 29170u);
  const MeshTopology topology = analyseTopology(armadillo);
  EXPECT_TRUE(topology.closed());
  EXPECT_EQ(topology.inconsistentEdges, 0);
}

TEST(SurfaceMesh, NonManifoldEdgesAreCounted) {
  SurfaceMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  box.file = "fin.obj";
  box.vertices.emplace_back(0.5, 0.5, 2.0);
  box.triangles.push_back({0, 1, std::int32_t(box.vertices.size() - 1)});  // a fin on a box edge
  const MeshTopology topology = analyseTopology(box);
  EXPECT_EQ(topology.nonManifoldEdges, 1);
  EXPECT_EQ(topology.boundaryEdges, 2);
  EXPECT_NE(errorOf([&] { requireClosed(box); }).find("1 non-manifold edge"), std::string::npos);
}

TEST(SurfaceMesh, DegenerateTrianglesAreTolerated) {
  SurfaceMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  box.triangles.push_back({0, 0, 1});  // repeated vertex
  const MeshTopology topology = analyseTopology(box);
  EXPECT_EQ(topology.degenerateTriangles, 1);
  EXPECT_TRUE(topology.closed());
}

TEST(SurfaceMesh, NonFiniteCoordinatesAndEmptyMeshesAreErrors) {
  const auto folder = scratchFolder();
  test::writeText(folder / "nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  test::writeText(
      folder / "inf.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n");
  test::writeText(folder / "empty.obj", "# nothing here\n");
  const std::string nan = errorOf([&] { loadSurfaceMesh(folder / "nan.obj", "skin"); });
  EXPECT_NE(nan.find("nan.obj"), std::string::npos) << nan;
  EXPECT_NE(nan.find("'skin'"), std::string::npos) << nan;
  const std::string inf = errorOf([&] { loadSurfaceMesh(folder / "inf.ply", "skin"); });
  EXPECT_NE(inf.find("inf.ply"), std::string::npos) << inf;
  const std::string empty = errorOf([&] { loadSurfaceMesh(folder / "empty.obj", "skin"); });
  EXPECT_NE(empty.find("empty.obj"), std::string::npos) << empty;
  EXPECT_NE(errorOf([&] { loadSurfaceMesh(folder / "missing.stl", "skin"); }).find("does not exist"),
            std::string::npos);
}

}  // namespace
}  // namespace hexflesh
