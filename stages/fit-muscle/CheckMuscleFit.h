#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/nurbs/NurbsInverse.h"
#include "hexflesh/nurbs/NurbsVolume.h"

namespace hexflesh {

/// One point inside the muscle mesh and what the fitted volume says there.
struct MuscleFitSample {
  Eigen::Vector3d point;
  NurbsInverseStatus status;
  Eigen::Vector3d parameter;  ///< u = V⁻¹(point), or the boundary point nearest found where it is outside
  double residual;            ///< mm, |point − V(parameter)|
  Eigen::Vector3d direction;  ///< unit fibre direction dV/d(along) at V⁻¹(point); zero where there is none
};

/// How well a fitted volume holds its muscle, measured on the points of a regular grid inside the mesh.
struct MuscleFitCheck {
  std::int64_t samples = 0, inside = 0, outside = 0, notConverged = 0, newtonIterations = 0;
  std::vector<MuscleFitSample> detail;  ///< every sample, in grid order, when asked for
  double insideShare() const { return samples ? double(inside) / double(samples) : 0.0; }
};

/// Inverts the volume at every point of the grid of `spacing` (axis-aligned, through the mesh's
/// bounding-box minimum offset by half a spacing) that lies inside the mesh (generalised winding
/// number ≥ ½), each warm-started from the previous point of its row: the share that falls inside the
/// volume (Converged), and the fibre directions there.
/// @param[in] spacing      mm between the points
/// @param[in] keepSamples  fill `detail`
/// Throws Error naming the muscle if no grid point lies inside the mesh (give a smaller spacing).
MuscleFitCheck checkMuscleFit(const SurfaceMesh& mesh, const NurbsVolume& volume, double spacing, bool keepSamples);

}  // namespace hexflesh
