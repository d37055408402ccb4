#pragma once
#include <cstdint>
#include <string>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/scene/RayScene.h"

namespace hexflesh {

/// What is wrong with a surface, for the mesh report and for `inside: auto`.
struct MeshDefects {
  std::int64_t triangles = 0;
  MeshTopology topology;                   ///< boundary, non-manifold, inconsistent edges; holes; degenerate triangles
  std::int64_t duplicateTriangles = 0;     ///< triangles on the same three vertices as an earlier one, either way round
  std::int64_t selfIntersectingPairs = 0;  ///< pairs of triangles with no vertex in common that meet
  double enclosedVolume = 0;               ///< signed, mm³: negative for a surface oriented inwards
  /// Parity counts its inside right: closed, manifold and free of self-intersections.
  bool clean() const { return topology.closed() && selfIntersectingPairs == 0 && duplicateTriangles == 0; }
  /// One line: the counts, or "clean".
  std::string describe() const;
};

/// Finds the defects of one surface. Self-intersections: every edge is cast as a ray (Embree, robust
/// mode) and every triangle it properly passes through (checked again in double, clear of the
/// edge's ends and of the triangle's edges) that shares no vertex with it makes a pair with each
/// triangle of the edge (two triangles that cross have an edge of one through the other; coplanar
/// overlaps are not found, duplicates are counted apart). Parallel over edges; counts do not depend
/// on the threads.
MeshDefects findMeshDefects(const SurfaceMesh& mesh);

/// The same, casting the edges in a ray scene already built over the mesh: surface `surface` of
/// `scene` must be `mesh`.
MeshDefects findMeshDefects(const SurfaceMesh& mesh, const RayScene& scene, std::size_t surface);

}  // namespace hexflesh
