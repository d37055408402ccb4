#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// One place where an axis-aligned line passes through a surface.
struct Crossing {
  double t;              ///< distance from the line's origin, mm
  std::int32_t surface;  ///< index of the surface in the scene
  std::int8_t entering;  ///< +1 where the line enters the surface's inside, −1 where it leaves
};

/// An Embree scene (robust mode) of several closed surfaces that answers one question fast: where
/// does a line parallel to a grid axis cross each surface (Figure 5 of the paper)?
class RayScene {
 public:
  /// @param[in] surfaces  the meshes; surface index s in crossings() is the position here.
  /// The meshes must outlive the scene.
  explicit RayScene(const std::vector<const SurfaceMesh*>& surfaces);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Every crossing of the line {origin + t·e_axis, t ≥ 0}, sorted by (t, surface).
  ///
  /// A line that passes exactly through an edge or a vertex that several triangles share would
  /// otherwise be seen crossing once per triangle (or, with a non-robust test, not at all): hits of
  /// one surface closer together than `mergeDistance()` form one cluster, which counts as one crossing
  /// if all its triangles face the same way along the line, and as none if they face both ways (the
  /// line grazes a fold and stays on the same side). Triangles parallel to the line are ignored.
  /// Thread-safe; `out` is overwritten.
  void crossings(const std::array<double, 3>& origin, int axis, std::vector<Crossing>& out) const;

  /// Every triangle of surface `surface` that the segment from → to touches, ends and edges included
  /// (robust mode), unordered; `triangles` is overwritten. Thread-safe.
  void segmentHits(std::size_t surface, const Eigen::Vector3f& from, const Eigen::Vector3f& to,
                   std::vector<std::uint32_t>& triangles) const;

  /// Distance under which hits of one surface are taken to be the same crossing: 1e-6 of the
  /// scene's extent, far above float rounding of hit distances and far below any voxel.
  double mergeDistance() const { return mergeDistance_; }
  std::size_t surfaceCount() const { return surfaces_.size(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<const SurfaceMesh*> surfaces_;
  double mergeDistance_ = 0;
};

}  // namespace hexflesh
