#include "hexflesh/bind/BindSurface.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "hexflesh/util/Error.h"

namespace hexflesh {

BoundSurface bindSurface(const NearestElement& nearest, SurfaceMesh mesh) {
  if (nearest.elementCount() == 0)
    throw Error(fmt::format("{}: surface '{}' has no element to be bound to (the model has no elements)",
                            mesh.file.string(), mesh.name));
  const std::size_t count = mesh.vertices.size();
  BoundSurface bound{std::move(mesh), std::vector<std::int32_t>(count), std::vector<std::array<double, 3>>(count), {}};
  const GridFrame& frame = nearest.frame();
  const std::vector<Eigen::Vector3d>& vertices = bound.mesh.vertices;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d& p = vertices[v];
      const NearestElement::Found found = nearest.find(p);
      bound.element[v] = found.element;
      for (int a = 0; a < 3; ++a)
        bound.weights[v][a] = 1.0 - (p[a] - frame.planeCoordinate(a, found.voxel[a])) / frame.voxelSize[a];
    }
  });
  return bound;
}

BindStatistics bindStatistics(const BoundSurface& surface) {
  BindStatistics stats;
  stats.vertices = std::int64_t(surface.weights.size());
  for (const auto& w : surface.weights) {
    double excursion = 0;
    for (const double wi : w) excursion = std::max({excursion, -wi, wi - 1.0});
    if (excursion > 0) ++stats.extrapolated;
    stats.largestExcursion = std::max(stats.largestExcursion, excursion);
  }
  return stats;
}

}  // namespace hexflesh
