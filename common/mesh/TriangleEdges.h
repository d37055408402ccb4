#pragma once
// The edges of a surface's triangles, sorted so that the uses of one undirected edge lie side by side:
// what the topology check, the self-intersection search and the closest-point pseudo-normals each need,
// found by one sort in place of a hash map of lists.
#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// One corner's edge: from corner k of triangle t to its corner k + 1.
struct TriangleEdge {
  std::uint64_t key;     ///< the undirected edge: the smaller vertex index in the high 32 bits, the larger below
  std::uint32_t corner;  ///< 3 · t + k
  std::uint32_t from() const { return std::uint32_t(key >> 32); }
  std::uint32_t to() const { return std::uint32_t(key); }
  std::uint32_t triangle() const { return corner / 3; }
  bool operator<(const TriangleEdge& other) const { return key != other.key ? key < other.key : corner < other.corner; }
};

/// The three edges of every triangle without a repeated vertex index, sorted by (key, corner): the
/// same order for any thread count.
std::vector<TriangleEdge> sortedTriangleEdges(const SurfaceMesh& mesh);

/// Whether triangle t names one vertex twice (it has no edges of its own).
inline bool hasRepeatedCorner(const std::array<std::int32_t, 3>& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

/// analyseTopology(mesh) from the mesh's sortedTriangleEdges.
MeshTopology analyseTopology(const SurfaceMesh& mesh, const std::vector<TriangleEdge>& edges);

}  // namespace hexflesh
