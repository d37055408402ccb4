#include "hexflesh/boundary/SlidingDistanceGrid.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {

double slidingBandWidth(const GridFrame& frame) {
  const Eigen::Vector3d size(frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]);
  return size.norm() + 4 * size.minCoeff();
}

namespace {

constexpr double kSmallSpread = 0.25;

/// A convex region, as half-spaces normal · x ≤ offset, that holds every point within the band
/// whose closest surface point can lie on one triangle (SurfaceProximity::closestPointSpread): the
/// slab of the band's half-width about the triangle's plane, inside the triangle's edges pushed
/// out by the band times the spread. A degenerate triangle has no planes; its box (below) alone
/// bounds it.
struct TrianglePrism {
  std::array<Eigen::Vector3d, 5> normal;
  std::array<double, 5> offset{};
  int planes = 0;
  int lineAxis = 2;  // the axis most along the normal: lines along it cross the slab shortest
  // Cheap lower bounds of a point's distance to the triangle: to its plane (normal[0] · x −
  // planeOffset; zero normal for a degenerate triangle) and to its bounding sphere.
  double planeOffset = 0;
  Eigen::Vector3d sphereCentre;
  double sphereRadius = 0;
};

/// The distance voxels of the box that holds a triangle's prism: the triangle's box grown by the
/// sideways reach plus the slab's extent along each axis. Empty (first > last) outside `first`..`last`.
struct VoxelBox {
  std::array<std::int32_t, 3> first, last;
  bool empty() const { return first[0] > last[0] || first[1] > last[1] || first[2] > last[2]; }
};

struct PrismGeometry {
  const SurfaceProximity& surface;
  const GridFrame& frame;
  double edge, reach, margin;  // reach: the band's half-width plus the margin for rounding, mm

  double centre(int axis, std::int64_t i) const { return frame.origin[std::size_t(axis)] + (double(i) + 0.5) * edge; }
  double sideways(std::int32_t t) const { return reach * surface.closestPointSpread(t) + margin; }

  VoxelBox voxelBox(std::int32_t t, const std::array<std::int32_t, 3>& first,
                    const std::array<std::int32_t, 3>& last) const {
    const auto& corners = surface.mesh().triangles[std::size_t(t)];
    const Eigen::Vector3d& n = surface.faceNormal(t);
    const bool degenerate = n.isZero();
    VoxelBox box;
    for (int a = 0; a < 3; ++a) {
      double low = std::numeric_limits<double>::infinity(), high = -low;
      for (const std::int32_t v : corners) {
        low = std::min(low, surface.mesh().vertices[std::size_t(v)][a]);
        high = std::max(high, surface.mesh().vertices[std::size_t(v)][a]);
      }
      const double grow = degenerate ? reach + margin : sideways(t) + reach * std::abs(n[a]);
      const double origin = frame.origin[std::size_t(a)];
      box.first[a] = std::int32_t(std::max<double>(first[a], std::ceil((low - grow - origin) / edge - 0.5)));
      box.last[a] = std::int32_t(std::min<double>(last[a], std::floor((high + grow - origin) / edge - 0.5)));
    }
    return box;
  }

  TrianglePrism prism(std::int32_t t) const {
    TrianglePrism prism;
    prism.normal.fill(Eigen::Vector3d::Zero());
    const auto& corners = surface.mesh().triangles[std::size_t(t)];
    const Eigen::Vector3d* p[3];
    for (int c = 0; c < 3; ++c) p[c] = &surface.mesh().vertices[std::size_t(corners[std::size_t(c)])];
    prism.sphereCentre = (*p[0] + *p[1] + *p[2]) / 3;
    for (int c = 0; c < 3; ++c) prism.sphereRadius = std::max(prism.sphereRadius, (*p[c] - prism.sphereCentre).norm());
    const Eigen::Vector3d& n = surface.faceNormal(t);
    if (n.isZero()) return prism;
    prism.planeOffset = n.dot(*p[0]);
    prism.normal[0] = n;
    prism.offset[0] = n.dot(*p[0]) + reach;
    prism.normal[1] = -n;
    prism.offset[1] = -n.dot(*p[0]) + reach;
    const double out = sideways(t);
    prism.planes = 2;
    for (int c = 0; c < 3; ++c) {
      // Counter-clockwise about n, edge × n points out of the triangle.
      const Eigen::Vector3d side = (*p[(c + 1) % 3] - *p[c]).cross(n);
      const double length = side.norm();
      if (!(length > 0)) continue;
      prism.normal[std::size_t(prism.planes)] = side / length;
      prism.offset[std::size_t(prism.planes)] = prism.normal[std::size_t(prism.planes)].dot(*p[c]) + out;
      ++prism.planes;
    }
    n.cwiseAbs().maxCoeff(&prism.lineAxis);
    return prism;
  }
};

}  // namespace

openvdb::FloatGrid::Ptr computeSlidingDistanceGrid(const SurfaceProximity& surface, const GridFrame& frame,
                                                   const TileBox& box, double bandWidth) {
  initialiseOpenVdb();
  using Leaf = openvdb::FloatTree::LeafNodeType;
  const double edge = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  double extent = 1;
  for (const auto& v : surface.mesh().vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  for (const double o : frame.origin) extent = std::max(extent, std::abs(o));
  const double margin = 1e-9 * extent;
  const PrismGeometry geometry{surface, frame, edge, bandWidth + margin, margin};

  // Distance voxels whose centres lie within the band of the box's nodes, and the leaves that hold them.
  std::array<std::int32_t, 3> first, last, leafFirst, leafCount;
  for (int a = 0; a < 3; ++a) {
    const double low = frame.planeCoordinate(a, box.firstVoxel(a)) - bandWidth;
    const double high = frame.planeCoordinate(a, box.endVoxel(a, frame)) + bandWidth;
    first[a] = std::int32_t(std::ceil((low - frame.origin[std::size_t(a)]) / edge - 0.5));
    last[a] = std::int32_t(std::floor((high - frame.origin[std::size_t(a)]) / edge - 0.5));
    leafFirst[a] = first[a] >> 3;
    leafCount[a] = (last[a] >> 3) - leafFirst[a] + 1;
  }
  const auto leafOf = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
    return (std::size_t((x >> 3) - leafFirst[0]) * std::size_t(leafCount[1]) + std::size_t((y >> 3) - leafFirst[1])) *
               std::size_t(leafCount[2]) +
           std::size_t((z >> 3) - leafFirst[2]);
  };
  const std::size_t leaves = std::size_t(leafCount[0]) * std::size_t(leafCount[1]) * std::size_t(leafCount[2]);

  // Each triangle's prism box, then the triangles of each leaf (in triangle order) that it meets.
  const auto triangles = std::int32_t(surface.mesh().triangles.size());
  std::vector<VoxelBox> boxes(static_cast<std::size_t>(triangles));
  tbb::parallel_for(std::int32_t{0}, triangles,
                    [&](std::int32_t t) { boxes[std::size_t(t)] = geometry.voxelBox(t, first, last); });
  std::vector<std::uint32_t> leafStart(leaves + 1, 0);
  const auto forEachLeaf = [&](const VoxelBox& b, auto&& visit) {
    for (std::int32_t x = b.first[0] >> 3; x <= b.last[0] >> 3; ++x)
      for (std::int32_t y = b.first[1] >> 3; y <= b.last[1] >> 3; ++y)
        for (std::int32_t z = b.first[2] >> 3; z <= b.last[2] >> 3; ++z) visit(leafOf(x << 3, y << 3, z << 3));
  };
  for (const VoxelBox& b : boxes)
    if (!b.empty()) forEachLeaf(b, [&](std::size_t l) { ++leafStart[l + 1]; });
  for (std::size_t l = 0; l < leaves; ++l) leafStart[l + 1] += leafStart[l];
  std::vector<std::uint32_t> leafTriangles(leafStart[leaves]);
  {
    std::vector<std::uint32_t> fill(leafStart.begin(), leafStart.end() - 1);
    for (std::int32_t t = 0; t < triangles; ++t)
      if (!boxes[std::size_t(t)].empty())
        forEachLeaf(boxes[std::size_t(t)], [&](std::size_t l) { leafTriangles[fill[l]++] = std::uint32_t(t); });
  }

  // Each voxel's value is the smallest distance, by (squared distance, triangle), over the
  // triangles whose prisms hold it, which include its closest one: so it is closestPoint's
  // answer, and depends on the voxel's index alone, whatever the threads or the chunk.
  std::vector<std::unique_ptr<Leaf>> built(leaves);
  tbb::parallel_for(std::size_t{0}, leaves, [&](std::size_t l) {
    if (leafStart[l] == leafStart[l + 1]) return;
    const std::int32_t origin[3] = {(leafFirst[0] + std::int32_t(l / (std::size_t(leafCount[1]) * leafCount[2]))) * 8,
                                    (leafFirst[1] + std::int32_t((l / leafCount[2]) % leafCount[1])) * 8,
                                    (leafFirst[2] + std::int32_t(l % leafCount[2])) * 8};
    std::array<double, Leaf::SIZE> bestSquared, bestDistance;
    std::array<std::uint32_t, Leaf::SIZE> bestTriangle;
    bestSquared.fill(bandWidth * bandWidth);
    bestDistance.fill(bandWidth);
    bestTriangle.fill(std::numeric_limits<std::uint32_t>::max());
    const auto scan = [&](std::uint32_t t) {
      VoxelBox range = boxes[t];
      for (int a = 0; a < 3; ++a) {
        range.first[a] = std::max(range.first[a], origin[a]);
        range.last[a] = std::min(range.last[a], origin[a] + 7);
      }
      if (range.empty()) return;
      const TrianglePrism prism = geometry.prism(std::int32_t(t));
      const int along = prism.lineAxis, u = (along + 1) % 3, v = (along + 2) % 3;
      // Plane h holds the line's voxels i with i · step[h] ≤ rest / edge − shift[h] along the
      // axis (step ±1: an upper or a lower end; 0: the plane lies along the line).
      std::array<double, 5> scale{}, step{};
      for (int h = 0; h < prism.planes; ++h) {
        const double along_ = prism.normal[std::size_t(h)][along];
        step[std::size_t(h)] = std::abs(along_) < 1e-12 ? 0.0 : along_ > 0 ? 1.0 : -1.0;
        scale[std::size_t(h)] = step[std::size_t(h)] == 0 ? 0.0 : 1 / (along_ * edge);
      }
      const double shift = frame.origin[std::size_t(along)] / edge + 0.5;
      std::int32_t voxel[3];
      for (voxel[u] = range.first[u]; voxel[u] <= range.last[u]; ++voxel[u]) {
        const double cu = geometry.centre(u, voxel[u]);
        for (voxel[v] = range.first[v]; voxel[v] <= range.last[v]; ++voxel[v]) {
          // The stretch of this line of voxel centres inside the prism.
          double low = range.first[along], high = range.last[along];
          const double cv = geometry.centre(v, voxel[v]);
          for (int h = 0; h < prism.planes && low <= high; ++h) {
            const Eigen::Vector3d& n = prism.normal[std::size_t(h)];
            const double rest = prism.offset[std::size_t(h)] - n[u] * cu - n[v] * cv;
            if (step[std::size_t(h)] == 0) {
              if (rest < 0) high = low - 1;
            } else if (step[std::size_t(h)] > 0) {
              high = std::min(high, std::floor(rest * scale[std::size_t(h)] - shift));
            } else {
              low = std::max(low, std::ceil(rest * scale[std::size_t(h)] - shift));
            }
          }
          for (voxel[along] = std::int32_t(low); voxel[along] <= std::int32_t(high) && low <= high; ++voxel[along]) {
            const Eigen::Vector3d c(geometry.centre(0, voxel[0]), geometry.centre(1, voxel[1]),
                                    geometry.centre(2, voxel[2]));
            const std::size_t slot = Leaf::coordToOffset(openvdb::Coord(voxel[0], voxel[1], voxel[2]));
            // Skip the exact distance where a lower bound already exceeds the best (with slack
            // for rounding, so that ties still meet the exact comparison).
            const double plane = prism.normal[0].dot(c) - prism.planeOffset;
            if (plane * plane > bestSquared[slot] * (1 + 1e-9)) continue;
            const double sphere = prism.sphereRadius + bestDistance[slot];
            if ((c - prism.sphereCentre).squaredNorm() > sphere * sphere * (1 + 1e-9)) continue;
            const double squared = surface.triangleSquaredDistance(c, std::int32_t(t));
            if (squared < bestSquared[slot] || (squared == bestSquared[slot] && t < bestTriangle[slot])) {
              bestSquared[slot] = squared;
              bestDistance[slot] = std::sqrt(squared);
              bestTriangle[slot] = t;
            }
          }
        }
      }
    };
    // The triangles of small spread first: their few voxels make the bounds tight that then skip
    // most of the large prisms' voxels (at sharp or open edges).
    for (int pass = 0; pass < 2; ++pass)
      for (std::uint32_t i = leafStart[l]; i < leafStart[l + 1]; ++i)
        if ((surface.closestPointSpread(std::int32_t(leafTriangles[i])) > kSmallSpread) == (pass == 1))
          scan(leafTriangles[i]);
    auto leaf = std::make_unique<Leaf>(openvdb::Coord(origin[0], origin[1], origin[2]), float(bandWidth), false);
    bool any = false;
    for (openvdb::Index slot = 0; slot < Leaf::SIZE; ++slot) {
      if (bestTriangle[slot] == std::numeric_limits<std::uint32_t>::max()) continue;
      const openvdb::Coord xyz = leaf->offsetToGlobalCoord(slot);
      const Eigen::Vector3d c(geometry.centre(0, xyz.x()), geometry.centre(1, xyz.y()), geometry.centre(2, xyz.z()));
      leaf->setValueOn(slot, float(surface.closestPointOnTriangle(c, std::int32_t(bestTriangle[slot])).signedDistance));
      any = true;
    }
    if (any) built[l] = std::move(leaf);
  });

  auto grid = openvdb::FloatGrid::create(float(bandWidth));
  auto transform = openvdb::math::Transform::createLinearTransform(edge);
  transform->postTranslate(openvdb::Vec3d(frame.origin[0], frame.origin[1], frame.origin[2]) +
                           openvdb::Vec3d(0.5 * edge));
  grid->setTransform(transform);
  grid->setName("distance");
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  for (auto& leaf : built)
    if (leaf) grid->tree().addLeaf(leaf.release());
  return grid;
}

void writeSlidingDistanceGrid(const std::filesystem::path& path, const openvdb::FloatGrid& grid,
                              const std::string& inputHash, double bandWidth) {
  openvdb::FloatGrid::Ptr copy = grid.deepCopy();
  copy->insertMeta("input_hash", openvdb::StringMetadata(inputHash));
  copy->insertMeta("band_width_mm", openvdb::DoubleMetadata(bandWidth));
  writeGridFile(path, openvdb::GridPtrVec{copy});
}

}  // namespace hexflesh
