#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/util/CoordinateRange.h"

namespace hexflesh {

/// A triangle surface with welded vertices (positions in mm).
struct SurfaceMesh {
  std::string name;                                    ///< the surface's name in model.yaml, for messages
  std::filesystem::path file;                          ///< where it was loaded from
  std::vector<Eigen::Vector3d> vertices;               ///< #V positions
  std::vector<std::array<std::int32_t, 3>> triangles;  ///< #F vertex indices, counter-clockwise seen from outside
};

/// Loads an OBJ, STL (ASCII or binary) or PLY file through assimp, triangulates polygons and welds
/// vertices with bitwise-equal positions (STL stores every triangle's corners separately).
/// @param[in] path  mesh file
/// @param[in] name  surface name used in error messages
/// Throws Error naming the file if it is missing, not a regular file, cannot be read, has no
/// triangles, or has NaN/inf coordinates or one beyond kFarthestCoordinate.
SurfaceMesh loadSurfaceMesh(const std::filesystem::path& path, const std::string& name);

/// Edge topology of a surface: a closed surface has every edge shared by exactly two triangles.
struct MeshTopology {
  std::int64_t boundaryEdges = 0;        ///< edges of one triangle
  std::int64_t nonManifoldEdges = 0;     ///< edges of three or more triangles
  std::int64_t degenerateTriangles = 0;  ///< triangles with a repeated vertex or zero area (tolerated)
  std::int64_t inconsistentEdges = 0;    ///< edges whose two triangles traverse them the same way
  std::int64_t holes = 0;                ///< loops the boundary edges form (connected sets of them)
  bool closed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};

/// Counts boundary, non-manifold and inconsistently oriented edges and the holes the boundary edges
/// form; triangles with a repeated vertex index are left out of the edge count.
MeshTopology analyseTopology(const SurfaceMesh& mesh);

/// Throws Error naming the mesh and the counts of boundary and non-manifold edges unless it is closed.
void requireClosed(const SurfaceMesh& mesh);

}  // namespace hexflesh
