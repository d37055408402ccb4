#include "hexflesh/mesh/SurfaceMesh.h"

#include <assimp/scene.h>
#include <fmt/core.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "hexflesh/mesh/TriangleEdges.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// Welds corners with bitwise-equal positions: an open-addressing table of vertex ids, hashed on the
/// coordinates' bits (no allocation per entry, which would dominate loading large meshes).
class VertexWelder {
 public:
  VertexWelder(std::vector<Eigen::Vector3d>& vertices, std::size_t expected) : vertices_(vertices) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, -1);
  }
  std::int32_t weld(const Eigen::Vector3d& p) {
    // splitmix64's finaliser: coordinates read from floats have their low 29 mantissa bits zero, so
    // the hash must mix high bits down.
    std::uint64_t h = 0;
    for (int a = 0; a < 3; ++a) {
      std::uint64_t bits;
      std::memcpy(&bits, &p[a], sizeof bits);
      h = (h ^ bits) + 0x9e3779b97f4a7c15ull;
      h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
      h ^= h >> 31;
    }
    for (std::size_t slot = h & (slots_.size() - 1);; slot = (slot + 1) & (slots_.size() - 1)) {
      std::int32_t& id = slots_[slot];
      if (id < 0) {
        id = static_cast<std::int32_t>(vertices_.size());
        vertices_.push_back(p);
        return id;
      }
      if (vertices_[id] == p) return id;
    }
  }

 private:
  std::vector<Eigen::Vector3d>& vertices_;
  std::vector<std::int32_t> slots_;
};

void appendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, SurfaceMesh& mesh,
                VertexWelder& welder) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    if (node.mMeshes[m] >= scene.mNumMeshes || !scene.mMeshes[node.mMeshes[m]])
      throw Error(fmt::format("{}: cannot read mesh of surface '{}': a node names mesh {} of {}", mesh.file.string(),
                              mesh.name, node.mMeshes[m], scene.mNumMeshes));
    const aiMesh& part = *scene.mMeshes[node.mMeshes[m]];
    std::vector<std::int32_t> welded(part.mNumVertices);
    for (unsigned v = 0; v < part.mNumVertices; ++v) {
      const aiVector3D p = transform * part.mVertices[v];
      const Eigen::Vector3d position(p.x, p.y, p.z);
      if (!position.allFinite())
        throw Error(
            fmt::format("{}: surface '{}' has a non-finite coordinate (vertex {})", mesh.file.string(), mesh.name, v));
      if (position.cwiseAbs().maxCoeff() > kFarthestCoordinate)
        throw Error(fmt::format(
            "{}: surface '{}' has vertex {} at ({:.6g}, {:.6g}, {:.6g}), more than {:g} mm from the origin: a stray "
            "vertex, or a mesh in other units than mm",
            mesh.file.string(), mesh.name, v, position.x(), position.y(), position.z(), kFarthestCoordinate));
      welded[v] = welder.weld(position);
    }
    for (unsigned f = 0; f < part.mNumFaces; ++f) {
      const aiFace& face = part.mFaces[f];
      // Points and lines bound nothing; a polygon becomes the fan of triangles from its first corner.
      for (unsigned c = 2; c < face.mNumIndices; ++c)
        mesh.triangles.push_back({welded[face.mIndices[0]], welded[face.mIndices[c - 1]], welded[face.mIndices[c]]});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) appendNode(scene, *node.mChildren[c], transform, mesh, welder);
}

/// Assimp 5.2's PLY reader loops for ever on a header that never ends, on one where end_header
/// appears inside another line ("property end_header"), and on one with a line of no PLY keyword
/// whose end_header ends the file ("3 1rtex_indices", all three found by fuzzing): a PLY file must end
/// its header with an end_header line of its own within its first 64 KiB, ended by a line break, each
/// line before it blank or opening with a keyword of the header, before assimp is given it.
void requireEndedPlyHeader(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  if (head.compare(0, 3, "ply") != 0) return;
  const auto fail = [&](const std::string& what) {
    throw Error(fmt::format("{}: cannot read mesh of surface '{}': {}", path.string(), name, what));
  };
  std::istringstream lines(head);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const bool broken = !lines.eof();  // the line ended with a line break
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line == "end_header") {
      if (!broken) fail("its PLY header's end_header line ends the file: no vertices or faces follow it");
      return;
    }
    if (line.find("end_header") != std::string::npos)
      fail(fmt::format("PLY header line {} '{}' is not an end_header line", number, line.substr(0, 80)));
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    static const char* const keywords[] = {"ply", "format", "comment", "obj_info", "element", "property"};
    if (!keyword.empty() &&
        std::none_of(std::begin(keywords), std::end(keywords), [&](const char* known) { return keyword == known; }))
      fail(fmt::format("PLY header line {} '{}' opens with no keyword of a PLY header (no end_header line before it)",
                       number, line.substr(0, 80)));
  }
  fail("its PLY header has no end_header line");
}

void requireFaceIndicesInRange(const aiScene& scene, const std::filesystem::path& path, const std::string& name) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& part = *scene.mMeshes[m];
    for (unsigned f = 0; f < part.mNumFaces; ++f)
      for (unsigned c = 0; c < part.mFaces[f].mNumIndices; ++c)
        if (part.mFaces[f].mIndices[c] >= part.mNumVertices)
          throw Error(fmt::format("{}: cannot read mesh of surface '{}': face {} names vertex {}, but there are {}",
                                  path.string(), name, f, part.mFaces[f].mIndices[c], part.mNumVertices));
  }
}

}  // namespace

SurfaceMesh loadSurfaceMesh(const std::filesystem::path& path, const std::string& name) {
  SurfaceMesh mesh;
  mesh.name = name;
  mesh.file = path;
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status))
    throw Error(fmt::format("{}: mesh file of surface '{}' does not exist", path.string(), name));
  if (std::filesystem::is_directory(status))
    throw Error(
        fmt::format("{}: mesh file of surface '{}' is a folder; give the mesh file in it", path.string(), name));
  if (!std::filesystem::is_regular_file(status))
    throw Error(
        fmt::format("{}: mesh file of surface '{}' is not a regular file (a device, pipe or socket); give a "
                    "mesh file (.ply, .obj, .stl, .off)",
                    path.string(), name));
  requireEndedPlyHeader(path, name);
  Assimp::Importer importer;
  // Keep every triangle as written: no welding by assimp (it would compare normals too), no removal
  // of degenerate triangles, no reordering, and no post-processing at all: assimp's steps abort the
  // process on malformed faces (found by fuzzing), so polygons are split here (appendNode).
  const aiScene* scene = importer.ReadFile(path.string(), 0);
  if (!scene || !scene->mRootNode)
    throw Error(
        fmt::format("{}: cannot read mesh of surface '{}': {}", path.string(), name, importer.GetErrorString()));
  requireFaceIndicesInRange(*scene, path, name);
  std::size_t corners = 0, faces = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    corners += scene->mMeshes[m]->mNumVertices;
    faces += scene->mMeshes[m]->mNumFaces;
  }
  mesh.triangles.reserve(faces);
  VertexWelder welder(mesh.vertices, corners);
  appendNode(*scene, *scene->mRootNode, aiMatrix4x4(), mesh, welder);
  if (mesh.triangles.empty()) throw Error(fmt::format("{}: surface '{}' has no triangles", path.string(), name));
  return mesh;
}

MeshTopology analyseTopology(const SurfaceMesh& mesh) { return analyseTopology(mesh, sortedTriangleEdges(mesh)); }

void requireClosed(const SurfaceMesh& mesh) {
  const MeshTopology topology = analyseTopology(mesh);
  if (!topology.closed())
    throw Error(
        fmt::format("{}: surface '{}' is not closed: {} boundary edge(s) and {} non-manifold edge(s); a surface that "
                    "bounds a volume must have every edge shared by exactly two triangles",
                    mesh.file.string(), mesh.name, topology.boundaryEdges, topology.nonManifoldEdges));
}

}  // namespace hexflesh
