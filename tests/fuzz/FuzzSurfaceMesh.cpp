// Fuzz target: a mesh file (its first byte picks OBJ, PLY or STL) through loadSurfaceMesh, and what
// is then asked of any surface: its defects (findMeshDefects), its rim and its winding numbers. Any
// input must load or give a hexflesh::Error; anything else is a bug.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/scene/MeshDefects.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/winding/WindingNumberTree.h"
#include "hexflesh/winding/WindingRim.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const auto folder = [] {
    const auto made = std::filesystem::temp_directory_path() / ("hexflesh-fuzz-mesh-" + std::to_string(getpid()));
    std::filesystem::create_directories(made);
    return made;
  }();
  const char* extension[] = {".obj", ".ply", ".stl"};
  const auto file = folder / (std::string("mesh") + extension[data[0] % 3]);
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  try {
    const hexflesh::SurfaceMesh mesh = hexflesh::loadSurfaceMesh(file, "fuzz");
    if (mesh.triangles.size() > 20000) return 0;
    for (const auto& t : mesh.triangles)
      for (const auto v : t)
        if (v < 0 || std::size_t(v) >= mesh.vertices.size()) __builtin_trap();  // the loader must index its vertices
    const hexflesh::MeshDefects defects = hexflesh::findMeshDefects(mesh);
    (void)defects.describe();
    const hexflesh::WindingRim rim(mesh);
    const hexflesh::WindingNumberTree tree(mesh);
    Eigen::Vector3d low = mesh.vertices.front(), high = low;
    for (const auto& p : mesh.vertices) low = low.cwiseMin(p), high = high.cwiseMax(p);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d((low + high) / 2), Eigen::Vector3d(low), Eigen::Vector3d(2 * high - low)}) {
      (void)tree(p);
      (void)rim.gradientBound(p, p, 1e300);
    }
  } catch (const hexflesh::Error&) {
  }
  return 0;
}
