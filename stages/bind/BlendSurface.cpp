#include "hexflesh/bind/BlendSurface.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace hexflesh {

ElementBlend blendSurface(const NearestElement& nearest, const SurfaceMesh& mesh) {
  const std::size_t count = mesh.vertices.size();
  ElementBlend blend;
  blend.elements.assign(count, {-1, -1, -1, -1, -1, -1, -1, -1});
  blend.weights.assign(count, {0, 0, 0, 0, 0, 0, 0, 0});
  const GridFrame& frame = nearest.frame();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d& p = mesh.vertices[v];
      std::array<std::int64_t, 3> base;
      std::array<double, 3> fraction;
      bool nearGrid = true;
      for (int a = 0; a < 3; ++a) {
        const double c = (p[a] - frame.origin[a]) / frame.voxelSize[a] - 0.5;
        const double cell = std::floor(c);
        // Off the grid by more than a voxel no corner is an element (and the cell may not fit an integer).
        nearGrid = nearGrid && cell >= -1.0 && cell <= double(frame.voxels[a]);
        base[a] = nearGrid ? std::int64_t(cell) : 0;
        fraction[a] = c - cell;
      }
      if (!nearGrid) continue;
      std::array<std::int32_t, 8>& ids = blend.elements[v];
      std::array<double, 8>& weights = blend.weights[v];
      int used = 0;
      double sum = 0;
      for (int corner = 0; corner < 8; ++corner) {
        double weight = 1.0;
        std::array<std::int64_t, 3> voxel;
        for (int a = 0; a < 3; ++a) {
          const bool far = (corner >> (2 - a)) & 1;
          voxel[a] = base[a] + (far ? 1 : 0);
          weight *= far ? fraction[a] : 1.0 - fraction[a];
        }
        if (!(weight > 0.0)) continue;
        const std::int32_t id = nearest.elementAt(voxel);
        if (id < 0) continue;
        ids[used] = id;
        weights[used] = weight;
        sum += weight;
        ++used;
      }
      for (int s = 0; s < used; ++s) weights[s] /= sum;
    }
  });
  return blend;
}

std::int64_t blendedVertexCount(const ElementBlend& blend) {
  std::int64_t count = 0;
  for (const auto& ids : blend.elements) count += ids[0] >= 0;
  return count;
}

}  // namespace hexflesh
