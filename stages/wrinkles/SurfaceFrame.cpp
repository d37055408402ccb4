#include "hexflesh/wrinkles/SurfaceFrame.h"

#include <fmt/core.h>

#include <fstream>
#include <sstream>

#include "hexflesh/util/Error.h"

namespace hexflesh {

SurfaceMesh readSurfaceFrame(const std::filesystem::path& path, const std::string& name) {
  std::ifstream input(path);
  if (!input) throw Error(fmt::format("{}: cannot open the frame of surface '{}'", path.string(), name));
  SurfaceMesh mesh;
  mesh.name = name;
  mesh.file = path;
  std::vector<std::int64_t> corners;
  std::string line;
  for (std::int64_t number = 1; std::getline(input, line); ++number) {
    std::istringstream words(line);
    std::string kind;
    words >> kind;
    if (kind == "v") {
      Eigen::Vector3d p;
      if (!(words >> p.x() >> p.y() >> p.z()) || !p.allFinite())
        throw Error(fmt::format("{}:{}: a vertex needs three finite coordinates", path.string(), number));
      mesh.vertices.push_back(p);
    } else if (kind == "f") {
      const std::size_t first = corners.size();
      for (std::string corner; words >> corner;) {
        std::int64_t index = 0;
        try {
          index = std::stoll(corner.substr(0, corner.find('/')));
        } catch (const std::exception&) {
          throw Error(fmt::format("{}:{}: '{}' is not a vertex index", path.string(), number, corner));
        }
        // Negative indices count back from the vertices read so far (OBJ); stored 0-based.
        const std::int64_t resolved = index < 0 ? std::int64_t(mesh.vertices.size()) + index : index - 1;
        if (index == 0 || resolved < 0 || resolved >= std::int64_t(mesh.vertices.size()))
          throw Error(fmt::format("{}:{}: vertex index {} out of range (1 to {})", path.string(), number, index,
                                  mesh.vertices.size()));
        corners.push_back(resolved);
      }
      const std::size_t count = corners.size() - first;
      if (count < 3) throw Error(fmt::format("{}:{}: a face needs at least 3 vertices", path.string(), number));
      for (std::size_t c = 1; c + 1 < count; ++c)
        mesh.triangles.push_back(
            {std::int32_t(corners[first]), std::int32_t(corners[first + c]), std::int32_t(corners[first + c + 1])});
    }
  }
  if (mesh.triangles.empty()) throw Error(fmt::format("{}: surface '{}' has no triangles", path.string(), name));
  return mesh;
}

}  // namespace hexflesh
