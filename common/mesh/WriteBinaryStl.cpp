#include "hexflesh/mesh/WriteBinaryStl.h"

#include <fmt/core.h>

#include <cstdio>
#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {

void writeBinaryStl(const SurfaceMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = {};
  std::snprintf(header, sizeof header, "hexflesh surface %s", mesh.name.c_str());
  out.write(header, sizeof header);
  const std::uint32_t count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d normal =
        (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized();
    float values[12] = {float(normal.x()), float(normal.y()), float(normal.z())};
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) values[3 + 3 * c + a] = float(mesh.vertices[t[c]][a]);
    out.write(reinterpret_cast<const char*>(values), sizeof values);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), sizeof attributes);
  }
  closeWritten(out, path);
}

}  // namespace hexflesh
