#include "hexflesh/BindSurface.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "hexflesh/Error.h"

namespace hexflesh {

BoundSurface bindSurface(const GridFrame& frame, const std::vector<std::array<std::int32_t, 3>>& elementIndex,
                         const NearestElement& nearest, const SurfaceMesh& mesh) {
  if (elementIndex.empty())
    throw Error(fmt::format("{}: surface '{}' has no element to be bound to (the model has no elements)",
                            mesh.file.string(), mesh.name));
  BoundSurface bound{mesh, std::vector<std::int32_t>(mesh.vertices.size()),
                     std::vector<std::array<double, 3>>(mesh.vertices.size())};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.vertices.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t v = range.begin(); v != range.end(); ++v) {
                        const Eigen::Vector3d& p = mesh.vertices[v];
                        const std::int32_t e = nearest.find(p);
                        const auto& index = elementIndex[std::size_t(e)];
                        bound.element[v] = e;
                        for (int a = 0; a < 3; ++a)
                          bound.weights[v][a] = 1.0 - (p[a] - frame.planeCoordinate(a, index[a])) / frame.voxelSize[a];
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
