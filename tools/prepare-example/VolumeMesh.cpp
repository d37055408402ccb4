#include "VolumeMesh.h"

#include <fmt/core.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hexflesh/util/Error.h"

namespace hexflesh::prepare {

openvdb::FloatGrid::Ptr meshDistanceGrid(const SurfaceMesh& mesh, double voxel, double outside, double inside) {
  openvdb::initialize();
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
  std::vector<openvdb::Vec3I> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  const auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  return openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(
      *transform, points, triangles, {}, float(outside / voxel + 1.0), float(inside / voxel + 1.0));
}

DenseField::DenseField(const openvdb::Coord& lowCorner, const openvdb::Coord& highCorner, double edge)
    : lo(lowCorner), hi(highCorner), voxel(edge) {
  const std::int64_t count = std::int64_t(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1);
  values.assign(static_cast<std::size_t>(count), 0.0f);
}

DenseField DenseField::covering(const Eigen::Vector3d& low, const Eigen::Vector3d& high, double voxel, int margin) {
  openvdb::Coord a, b;
  for (int axis = 0; axis < 3; ++axis) {
    a[axis] = static_cast<int>(std::floor(low[axis] / voxel)) - margin;
    b[axis] = static_cast<int>(std::ceil(high[axis] / voxel)) + margin;
  }
  return DenseField(a, b, voxel);
}

std::int64_t DenseField::index(const openvdb::Coord& c) const {
  const std::int64_t nx = hi.x() - lo.x() + 1, ny = hi.y() - lo.y() + 1;
  return (std::int64_t(c.z() - lo.z()) * ny + (c.y() - lo.y())) * nx + (c.x() - lo.x());
}

openvdb::Coord DenseField::coord(std::int64_t index) const {
  const std::int64_t nx = hi.x() - lo.x() + 1, ny = hi.y() - lo.y() + 1;
  return openvdb::Coord(lo.x() + int(index % nx), lo.y() + int((index / nx) % ny), lo.z() + int(index / (nx * ny)));
}

bool DenseField::contains(const openvdb::Coord& c) const {
  for (int axis = 0; axis < 3; ++axis)
    if (c[axis] < lo[axis] || c[axis] > hi[axis]) return false;
  return true;
}

void DenseField::fill(const std::function<float(const openvdb::Coord&, const Eigen::Vector3d&)>& field) {
  tbb::parallel_for(lo.z(), hi.z() + 1, [&](int z) {
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const openvdb::Coord c(x, y, z);
        values[static_cast<std::size_t>(index(c))] = field(c, world(c));
      }
  });
}

std::vector<bool> connectedInside(const DenseField& field, const openvdb::Coord& seed) {
  std::vector<bool> reached(field.values.size(), false);
  if (!field.contains(seed) || !(field.values[field.index(seed)] < 0.0f)) return reached;
  std::vector<std::int64_t> stack{field.index(seed)};
  reached[stack.back()] = true;
  while (!stack.empty()) {
    const openvdb::Coord c = field.coord(stack.back());
    stack.pop_back();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const openvdb::Coord n = c.offsetBy(dx, dy, dz);
          if (!field.contains(n)) continue;
          const std::int64_t k = field.index(n);
          if (reached[k] || !(field.values[k] < 0.0f)) continue;
          reached[k] = true;
          stack.push_back(k);
        }
  }
  return reached;
}

SurfaceMesh levelSetMesh(const DenseField& field, const std::vector<bool>& keep, double adaptivity,
                         const std::string& name) {
  openvdb::initialize();
  // A narrow band of three voxels each side is all marching cubes reads; deeper voxels keep only
  // their sign, clamped, so the grid stays small.
  const float band = float(3.0 * field.voxel);
  auto grid = openvdb::FloatGrid::create(band);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(field.voxel));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  auto accessor = grid->getAccessor();
  for (std::int64_t k = 0; k < field.size(); ++k) {
    float value = field.values[static_cast<std::size_t>(k)];
    if (!keep.empty() && !keep[static_cast<std::size_t>(k)]) value = std::max(value, band);
    if (value < band) accessor.setValue(field.coord(k), std::max(value, -band));
  }
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, adaptivity, true);
  SurfaceMesh mesh;
  mesh.name = name;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  for (const auto& t : triangles) mesh.triangles.push_back({int(t[0]), int(t[1]), int(t[2])});
  for (const auto& q : quads) {
    mesh.triangles.push_back({int(q[0]), int(q[1]), int(q[2])});
    mesh.triangles.push_back({int(q[0]), int(q[2]), int(q[3])});
  }
  if (mesh.triangles.empty()) throw Error(fmt::format("surface '{}': the volume is empty", name));
  if (enclosedVolume(mesh) < 0.0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  canonicalise(mesh);
  const MeshTopology topology = analyseTopology(mesh);
  if (!topology.closed() || topology.inconsistentEdges != 0)
    throw Error(
        fmt::format("surface '{}': the level-set mesh is not closed and consistently oriented ({} boundary, "
                    "{} non-manifold, {} inconsistent edges); try a smaller adaptivity",
                    name, topology.boundaryEdges, topology.nonManifoldEdges, topology.inconsistentEdges));
  return mesh;
}

Eigen::AlignedBox3d vertexBounds(const SurfaceMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

void canonicalise(SurfaceMesh& mesh) {
  for (auto& v : mesh.vertices) v = v.cast<float>().cast<double>();
  std::vector<std::int32_t> order(mesh.vertices.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](std::int32_t a, std::int32_t b) {
    const auto &p = mesh.vertices[a], &q = mesh.vertices[b];
    if (p.z() != q.z()) return p.z() < q.z();
    if (p.y() != q.y()) return p.y() < q.y();
    return p.x() < q.x();
  };
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return less(a, b) || (!less(b, a) && a < b); });
  std::vector<std::int32_t> renumbered(mesh.vertices.size());
  std::vector<Eigen::Vector3d> vertices;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || mesh.vertices[order[k]] != vertices.back()) vertices.push_back(mesh.vertices[order[k]]);
    renumbered[order[k]] = std::int32_t(vertices.size()) - 1;
  }
  std::vector<std::array<std::int32_t, 3>> triangles;
  for (const auto& t : mesh.triangles) {
    std::array<std::int32_t, 3> r{renumbered[t[0]], renumbered[t[1]], renumbered[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
    std::rotate(r.begin(), std::min_element(r.begin(), r.end()), r.end());
    triangles.push_back(r);
  }
  std::sort(triangles.begin(), triangles.end());
  mesh.vertices = std::move(vertices);
  mesh.triangles = std::move(triangles);
}

}  // namespace hexflesh::prepare
