#include "hexflesh/mesh/WriteBinaryPly.h"

#include <fmt/core.h>

#include <cstdint>
#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {

void writeBinaryPly(const SurfaceMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment hexflesh surface " << mesh.name << "\nelement vertex "
      << mesh.vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : mesh.vertices) {
    const float p[3] = {float(v.x()), float(v.y()), float(v.z())};
    out.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  for (const auto& t : mesh.triangles) {
    const unsigned char three = 3;
    out.write(reinterpret_cast<const char*>(&three), 1);
    out.write(reinterpret_cast<const char*>(t.data()), 3 * sizeof(std::int32_t));
  }
  closeWritten(out, path);
}

}  // namespace hexflesh
