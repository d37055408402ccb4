#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Where the points whose closest surface point lies on each feature of a surface can be: convex
/// regions to scan-convert, so that a point needs the distance to the few triangles whose regions
/// hold it rather than a search (Mauch's characteristic scan conversion, with the smooth edges and
/// corners folded into their triangles' prisms).
///
/// A point p within `reach` of the surface whose closest point q lies
/// - inside a triangle lies in that triangle's prism: p − q is along its normal;
/// - inside a smooth edge (two triangles whose normals are less than kSmoothAngle apart) lies in both
///   triangles' prisms, pushed out across that edge by reach · sin γ, γ the normals' angle: p − q
///   lies between the two normals;
/// - at a smooth corner (its edges each join two triangles, its triangles' normals less than
///   kSmoothAngle apart) lies in each of its triangles' prisms, pushed out across the triangle's
///   edges at that corner by reach · sin θ, θ the largest angle between that triangle's normal and
///   the corner's: around the corner the surface is a graph over the triangle's plane with slopes
///   below tan θ, so a p − q leaning farther from the normal would have a nearer surface point;
/// - inside a sharp edge lies in its wedge: between the planes through the edge that face into each
///   of its triangles (moving q into a triangle would bring it nearer), within its ends;
/// - at a sharp corner lies in its cone: on the far side of the plane across each of its edges;
/// - on a degenerate triangle (zero area) lies in that triangle's box grown by the reach.
/// So the smallest distance over the triangles that a point's regions name is its distance to the
/// surface, for any mesh: open, non-manifold, folded or degenerate.
class ClosestPointRegions {
 public:
  /// Normals less than this apart make an edge or a corner smooth. A smaller angle pushes prisms out
  /// less but scans more wedges and cones. 10° folds every edge of the face-scale skull but its rims
  /// into the prisms; it was not tuned further.
  static constexpr double kSmoothAngleDegrees = 10;

  /// A half-space normal · x ≤ offset.
  struct Plane {
    Eigen::Vector3d normal;
    double offset = 0;
  };

  /// Regions are bounded by at most this many half-spaces; a corner of more edges keeps the first
  /// ones, which bound a larger region that still holds its own.
  static constexpr int kMaxPlanes = 16;

  /// One region: the half-spaces that bound it inside its box (box()), and the triangles to
  /// measure the distance to for the points it holds.
  struct Region {
    std::array<Plane, kMaxPlanes> planes;
    int planeCount = 0;
    int lineAxis = 2;                          // the axis to scan lines of voxels along: the region is long along it
    std::uint32_t triangle = 0;                // a triangle's prism: that triangle
    const std::uint32_t* triangles = nullptr;  // a wedge or a cone: its triangles
    std::uint32_t triangleCount = 0;
    const std::uint32_t* begin() const { return triangles ? triangles : &triangle; }
    const std::uint32_t* end() const { return triangles ? triangles + triangleCount : &triangle + 1; }
  };

  /// @param[in] mesh    the surface; it must outlive this object
  /// @param[in] reach   mm, how far from the surface the regions must hold the points (> 0)
  /// @param[in] margin  mm added to every region's bounds, for rounding (≥ 0)
  ClosestPointRegions(const SurfaceMesh& mesh, double reach, double margin);

  const SurfaceMesh& mesh() const { return mesh_; }
  double reach() const { return reach_; }
  /// Unit normal of triangle t, (b − a) × (c − a) normalised; zero for a degenerate triangle.
  const Eigen::Vector3d& faceNormal(std::int32_t t) const { return faceNormal_[std::size_t(t)]; }

  /// Triangles, then sharp edges, then sharp corners.
  std::size_t size() const { return triangles_ + sharpEdges_.size() + sharpCorners_.size(); }
  bool isTriangle(std::size_t region) const { return region < triangles_; }

  /// The box that holds region `region` (cheap: for binning regions before they are built).
  void box(std::size_t region, Eigen::Vector3d& low, Eigen::Vector3d& high) const;

  /// Region `region`, whole. Thread-safe.
  Region region(std::size_t region) const;

  /// How far out across its edge k (corners k and k + 1) triangle t's prism reaches, per mm of
  /// reach: 0 across a sharp edge between sharp corners, up to sin(kSmoothAngle) otherwise.
  double edgeSpread(std::int32_t t, int k) const { return edgeSpread_[3 * std::size_t(t) + std::size_t(k)]; }
  std::size_t sharpEdges() const { return sharpEdges_.size(); }
  std::size_t sharpCorners() const { return sharpCorners_.size(); }

 private:
  struct SharpEdge {
    std::int32_t from, to;
    std::uint32_t firstFace, faceCount;  // into edgeFaces_
  };
  const SurfaceMesh& mesh_;
  std::vector<Eigen::Vector3d> faceNormal_;
  double reach_, margin_;
  std::size_t triangles_ = 0;
  std::vector<double> edgeSpread_;  // 3 per triangle
  std::vector<SharpEdge> sharpEdges_;
  std::vector<std::uint32_t> edgeFaces_;
  std::vector<std::int32_t> sharpCorners_;
  std::vector<std::uint32_t> cornerStart_, cornerFaces_;  // every corner's triangles (CSR)
};

}  // namespace hexflesh
