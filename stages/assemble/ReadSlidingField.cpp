#include "hexflesh/assemble/ReadSlidingField.h"

#include <fmt/core.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/solver/DistanceField.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"
#include "hexflesh/vdb/MergeGridFiles.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {
namespace {

openvdb::FloatGrid::Ptr readDistanceGrid(const std::filesystem::path& path, const std::string& boundaryKey) {
  if (!std::filesystem::exists(path))
    throw Error(
        fmt::format("{}: missing; run hexflesh-boundary with the same --model and --work first", path.string()));
  requireRecordedOutput(path, "boundary");
  initialiseOpenVdb();
  openvdb::FloatGrid::Ptr grid;
  try {
    openvdb::io::File file(path.string());
    file.open();
    if (!file.hasGrid("distance"))
      throw Error(fmt::format("{}: has no grid 'distance' (the boundary stage's level set)", path.string()));
    grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("distance"));
    file.close();
  } catch (const openvdb::Exception& error) {
    throw Error(fmt::format("{}: cannot read: {}", path.string(), error.what()));
  }
  if (!grid) throw Error(fmt::format("{}: grid 'distance' is not a float grid", path.string()));
  const auto hash = grid->getMetadata<openvdb::StringMetadata>("input_hash");
  if (!hash || hash->value() != boundaryKey)
    throw Error(
        fmt::format("{}: made from other inputs than this model description (its input hash differs); run "
                    "hexflesh-boundary again",
                    path.string()));
  return grid;
}

solver::SlidingSurfaceField slidingFieldOfBounds(const openvdb::FloatGrid& grid, const std::string& source,
                                                 const std::string& name, const PointBounds& bounds, double margin) {
  if (!(margin >= 0)) throw Error(fmt::format("{}: a bad margin {}", source, margin));
  // The solver's samples are the level set's voxels: sample (i, j, k) at origin + (i, j, k) · spacing.
  const openvdb::math::Transform& transform = grid.transform();
  const openvdb::Vec3d origin = transform.indexToWorld(openvdb::Vec3d(0, 0, 0));
  const double spacing = transform.voxelSize()[0];
  for (int axis = 0; axis < 3; ++axis) {
    openvdb::Vec3d unit(0, 0, 0);
    unit[axis] = 1;
    const openvdb::Vec3d step = transform.indexToWorld(unit) - origin;
    openvdb::Vec3d expected(0, 0, 0);
    expected[axis] = spacing;
    if (!transform.isLinear() || !(spacing > 0) || !step.eq(expected, 1e-9 * spacing))
      throw Error(fmt::format("{}: grid 'distance' is not on axis-aligned cubic voxels", source));
  }

  openvdb::Coord first, last;
  for (int a = 0; a < 3; ++a) {
    first[a] = int(std::floor((bounds.lo[a] - margin - origin[a]) / spacing));
    last[a] = int(std::ceil((bounds.hi[a] + margin - origin[a]) / spacing));
  }
  const openvdb::CoordBBox box(first, last);

  using Leaf = openvdb::FloatTree::LeafNodeType;
  static_assert(Leaf::DIM == solver::kBrickEdge, "the solver's bricks are OpenVDB's leaves");
  std::vector<const Leaf*> leaves;
  for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
    if (leaf->getNodeBoundingBox().hasOverlap(box)) leaves.push_back(leaf.getLeaf());
  if (leaves.empty())
    throw Error(
        fmt::format("{}: grid 'distance' has no voxels around the nodes that slide on '{}'; run "
                    "hexflesh-boundary again",
                    source, name));
  std::sort(leaves.begin(), leaves.end(), [](const Leaf* a, const Leaf* b) { return a->origin() < b->origin(); });

  solver::SlidingSurfaceField field;
  field.name = name;
  field.origin = {origin[0], origin[1], origin[2]};
  field.spacing = {spacing, spacing, spacing};
  field.background = grid.background();
  field.values.resize(leaves.size() * std::size_t(solver::kBrickSamples));
  for (std::size_t b = 0; b < leaves.size(); ++b) {
    const openvdb::Coord corner = leaves[b]->origin();
    field.brickOrigin.push_back({corner[0], corner[1], corner[2]});
    // OpenVDB's leaf offset (x · 8 + y) · 8 + z is the solver's brick order.
    for (openvdb::Index offset = 0; offset < Leaf::SIZE; ++offset)
      field.values[b * solver::kBrickSamples + offset] = leaves[b]->getValue(offset);
  }
  return field;
}

}  // namespace

PointBounds PointBounds::of(const std::vector<std::array<double, 3>>& points) {
  PointBounds bounds;
  if (points.empty()) return bounds;
  bounds.lo = points.front();
  bounds.hi = points.front();
  for (const auto& p : points)
    for (int a = 0; a < 3; ++a) {
      bounds.lo[a] = std::min(bounds.lo[a], p[a]);
      bounds.hi[a] = std::max(bounds.hi[a], p[a]);
    }
  return bounds;
}

solver::SlidingSurfaceField readSlidingField(const std::filesystem::path& path, const std::string& boundaryKey,
                                             const std::string& name, const std::vector<std::array<double, 3>>& points,
                                             double margin) {
  if (points.empty() || !(margin >= 0))
    throw Error(fmt::format("{}: nothing to read (no sliding nodes, or a bad margin)", path.string()));
  const openvdb::FloatGrid::Ptr grid = readDistanceGrid(path, boundaryKey);
  return slidingFieldOfBounds(*grid, path.string(), name, PointBounds::of(points), margin);
}

solver::SlidingSurfaceField mergedSlidingField(const std::vector<std::filesystem::path>& chunkFiles,
                                               const std::vector<std::string>& labels, const std::string& boundaryKey,
                                               const std::string& name, const PointBounds& bounds, double margin) {
  std::vector<GridFileVersion> versions;
  for (std::size_t k = 0; k < chunkFiles.size(); ++k) {
    if (!std::filesystem::exists(chunkFiles[k]))
      throw Error(fmt::format("{}: {} is missing; run hexflesh-boundary there again", labels[k],
                              chunkFiles[k].filename().string()));
    versions.push_back({chunkFiles[k], labels[k]});
  }
  for (const auto& grid : mergeFloatGridFiles(versions, boundaryKey))
    if (grid->getName() == "distance")
      return slidingFieldOfBounds(
          *openvdb::gridPtrCast<openvdb::FloatGrid>(grid),
          fmt::format("{} ({} chunks)", chunkFiles.front().filename().string(), chunkFiles.size()), name, bounds,
          margin);
  throw Error(fmt::format("{}: has no grid 'distance' (the boundary stage's level set)", chunkFiles.front().string()));
}

}  // namespace hexflesh
