#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// The point of a surface closest to a query point, with the surface's normal there.
struct SurfacePoint {
  Eigen::Vector3d point;       ///< on the surface, mm
  Eigen::Vector3d normal;      ///< unit angle-weighted pseudo-normal of the closest feature (see SurfaceProximity)
  double distance = 0;         ///< |query − point|, mm
  double signedDistance = 0;   ///< ± distance: negative where (query − point) · normal < 0
  std::int32_t triangle = -1;  ///< a triangle that holds the closest point
};

/// Proximity queries on one surface (possibly open) through an Embree BVH (rtcPointQuery): which
/// triangles meet a box, and the closest point with its normal. Embree only proposes candidate
/// triangles (the BVH is built of floats, so queries are padded by float rounding of the
/// coordinates); every answer is computed in double from the mesh, the closest point as the minimum
/// over all candidates by (distance, triangle index). So answers are a pure function of the mesh and
/// the query, whatever the BVH or the thread.
///
/// The normal at the closest point is the angle-weighted pseudo-normal of Bærentzen and Aanæs (2005)
/// of the feature that holds it: the triangle's normal inside a triangle, the normalised sum of the
/// normals of the (one or two) triangles along an edge, the angle-weighted sum of the normals of
/// the triangles around a vertex. With it, the side (query − point) · normal is right also when the
/// closest point is an edge or a vertex of a closed surface, where a triangle normal can be wrong.
/// Normals follow the triangles' winding (counter-clockwise seen from the side they point to).
class SurfaceProximity {
 public:
  /// @param[in] mesh  the surface; it must outlive this object
  explicit SurfaceProximity(const SurfaceMesh& mesh);
  ~SurfaceProximity();
  SurfaceProximity(const SurfaceProximity&) = delete;
  SurfaceProximity& operator=(const SurfaceProximity&) = delete;

  /// Whether some triangle overlaps the closed box centre ± halfSize (triangleOverlapsBox, exact).
  /// Thread-safe.
  bool overlapsBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& halfSize) const;

  /// The closest surface point to `query` if it lies within `maxDistance` (mm), else false.
  /// Thread-safe.
  bool closestPoint(const Eigen::Vector3d& query, double maxDistance, SurfacePoint& out) const;

  /// The point of triangle `triangle` (an index into the mesh) closest to `query`, with the
  /// pseudo-normal of the feature that holds it: closestPoint's answer when that triangle is the
  /// closest. Thread-safe.
  SurfacePoint closestPointOnTriangle(const Eigen::Vector3d& query, std::int32_t triangle) const;

  /// Squared distance from `query` to triangle `triangle`, mm², rounded as closestPoint compares them.
  double triangleSquaredDistance(const Eigen::Vector3d& query, std::int32_t triangle) const;

  /// Signed volume enclosed by the surface (divergence theorem), mm³: positive when a closed
  /// surface's normals point out of it. Meaningless for an open surface.
  double signedVolume() const { return signedVolume_; }

  /// Whether every edge joins exactly two triangles (analyseTopology's MeshTopology::closed()).
  bool closed() const { return closed_; }

  const SurfaceMesh& mesh() const { return mesh_; }

 private:
  struct Impl;
  const SurfaceMesh& mesh_;
  std::unique_ptr<Impl> impl_;
  double signedVolume_ = 0;
  bool closed_ = true;
  double padding_ = 0;  // mm added to query radii for the BVH's float rounding
};

}  // namespace hexflesh
