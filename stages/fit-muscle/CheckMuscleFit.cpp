#include "hexflesh/fit-muscle/CheckMuscleFit.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "hexflesh/nurbs/NurbsFibreDirection.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/winding/WindingNumberTree.h"

namespace hexflesh {

MuscleFitCheck checkMuscleFit(const SurfaceMesh& mesh, const NurbsVolume& volume, double spacing, bool keepSamples) {
  if (!(spacing > 0)) throw Error(fmt::format("muscle '{}': the check's spacing {} mm must be positive", mesh.name, spacing));
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  Eigen::Array3i counts;
  for (int a = 0; a < 3; ++a) counts[a] = std::max(1, int(std::floor(box.diagonal()[a] / spacing)));
  if (double(counts.prod()) > 2e8)
    throw Error(fmt::format("muscle '{}': {} check points at {} mm: give a larger spacing", mesh.name, counts.prod(), spacing));
  const WindingNumberTree winding(mesh);
  const NurbsInverseLattice lattice = buildNurbsInverseLattice(volume);
  const NurbsInverseOptions options;
  std::vector<MuscleFitCheck> slices(static_cast<std::size_t>(counts[2]));
  tbb::parallel_for(0, counts[2], [&](int k) {
    MuscleFitCheck& slice = slices[std::size_t(k)];
    for (int j = 0; j < counts[1]; ++j) {
      std::optional<NurbsInverse> previous;
      for (int i = 0; i < counts[0]; ++i) {
        const Eigen::Vector3d x = box.min() + spacing * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        if (winding(x) < 0.5) {
          previous.reset();
          continue;
        }
        const NurbsInverse inverse =
            previous ? invertNurbsVolumeFrom(lattice, x, *previous, options) : invertNurbsVolume(lattice, x, options);
        previous = inverse;
        ++slice.samples;
        slice.inside += inverse.converged();
        slice.outside += inverse.status == NurbsInverseStatus::Outside;
        slice.notConverged += inverse.status == NurbsInverseStatus::NotConverged;
        slice.newtonIterations += inverse.iterations;
        if (keepSamples) {
          MuscleFitSample sample{x, inverse.status, inverse.parameter, inverse.residual, Eigen::Vector3d::Zero()};
          if (!nurbsFibreDirection(volume, inverse, sample.direction)) sample.direction.setZero();
          slice.detail.push_back(sample);
        }
      }
    }
  });
  MuscleFitCheck total;
  for (auto& slice : slices) {
    total.samples += slice.samples;
    total.inside += slice.inside;
    total.outside += slice.outside;
    total.notConverged += slice.notConverged;
    total.newtonIterations += slice.newtonIterations;
    total.detail.insert(total.detail.end(), slice.detail.begin(), slice.detail.end());
  }
  if (total.samples == 0)
    throw Error(fmt::format("muscle '{}': no point of the {} mm check grid lies inside the mesh: give a smaller spacing",
                            mesh.name, spacing));
  return total;
}

}  // namespace hexflesh
