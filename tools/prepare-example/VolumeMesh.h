#pragma once
// Geometry helpers of hexflesh-prepare-example: signed distance grids of closed meshes, scalar fields on a
// dense voxel box, their zero level set as a closed triangle mesh, connected components, and meshes written
// so that a second run gives the same bytes.
#include <openvdb/openvdb.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh::prepare {

/// Signed distance grid of a closed mesh (negative inside, mm), voxel edge `voxel`, exact within
/// `outside` mm outside and `inside` mm inside the surface and ± those values beyond.
openvdb::FloatGrid::Ptr meshDistanceGrid(const SurfaceMesh& mesh, double voxel, double outside, double inside);

/// A scalar field sampled at the voxel centres i·h (world = index · h, OpenVDB's cell-centred
/// convention) of the index box [lo, hi], stored densely; negative is inside.
struct DenseField {
  openvdb::Coord lo, hi;
  double voxel = 0;
  std::vector<float> values;  ///< x fastest, then y, then z

  DenseField(const openvdb::Coord& lo, const openvdb::Coord& hi, double voxel);
  /// The index box of the voxel centres within `margin` voxels of the world box [low, high].
  static DenseField covering(const Eigen::Vector3d& low, const Eigen::Vector3d& high, double voxel, int margin);
  std::int64_t size() const { return static_cast<std::int64_t>(values.size()); }
  std::int64_t index(const openvdb::Coord& c) const;
  openvdb::Coord coord(std::int64_t index) const;
  Eigen::Vector3d world(const openvdb::Coord& c) const { return voxel * Eigen::Vector3d(c.x(), c.y(), c.z()); }
  bool contains(const openvdb::Coord& c) const;
  /// Sets every value to field(world position), threaded: `field` must be thread-safe (read grids through
  /// their tree, not a shared ValueAccessor, which caches nodes per thread).
  void fill(const std::function<float(const openvdb::Coord&, const Eigen::Vector3d&)>& field);
};

/// The voxels of the inside (value < 0) that are 26-connected to `seed`; empty if the seed is outside.
/// 26-connectivity, so that two components kept apart by it share no marching cube.
std::vector<bool> connectedInside(const DenseField& field, const openvdb::Coord& seed);

/// The zero level set of `field` as a closed, consistently oriented triangle mesh with outward normals
/// (float coordinates, welded, vertices and triangles in a canonical order). Voxels with `keep` false
/// (if not empty) count as outside. `adaptivity` in [0, 1] merges flat regions into larger triangles
/// (OpenVDB volumeToMesh). Throws Error naming `name` if the result is not closed.
SurfaceMesh levelSetMesh(const DenseField& field, const std::vector<bool>& keep, double adaptivity,
                         const std::string& name);

/// The smallest axis-aligned box holding every vertex of a mesh that has some.
Eigen::AlignedBox3d vertexBounds(const SurfaceMesh& mesh);

/// Rounds vertices to float, welds equal ones, drops triangles left with a repeated vertex, and puts
/// vertices (lexicographic z, y, x) and triangles (rotated to start at their lowest vertex, then
/// sorted) in a canonical order, so the bytes written do not depend on how the mesh was computed.
void canonicalise(SurfaceMesh& mesh);

}  // namespace hexflesh::prepare
