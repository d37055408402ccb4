#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/NearestElement.h"
#include "hexflesh/SurfaceMesh.h"

namespace hexflesh {

/// A visual surface bound to the hex mesh (paper section 4.5, equation 6): each vertex to the element
/// with the closest centre, with three weights along the element's local axes.
///
/// The solver moves a vertex with its element trilinearly: x(p) = Σ_c N_c(t) (X_c + u_c) over the
/// element's corners c in kHexCorners order, t_i = 1 − w_i, N_c = Π_i (t_i if corner c is on the far
/// side of axis i, else 1 − t_i) (docs/solver.md). At rest that reproduces the vertex, and under any
/// affine map of the nodes the vertex follows the same map, inside the element or not.
struct BoundSurface {
  SurfaceMesh mesh;                               ///< the surface, welded vertices
  std::vector<std::int32_t> element;              ///< #V the element each vertex is bound to
  std::vector<std::array<double, 3>> weights;     ///< #V equation 6, w_i = 1 − (p_i − x_i) / e_i
};

/// Binds every vertex of `mesh` to its nearest element by centre distance and computes equation 6
/// from the element's corner 0, x = origin + index ∘ voxelSize, with e the voxel edges. Weights
/// outside [0, 1] (vertices outside the model, the paper's extrapolation) are kept. Parallel over
/// vertices (TBB); the result does not depend on the thread count.
/// @param[in] nearest  the elements, indexed (its frame is the grid frame of the weights)
/// @param[in] mesh     the visual surface, taken over as the result's mesh
/// Throws Error naming the surface if there are no elements to bind to.
BoundSurface bindSurface(const NearestElement& nearest, SurfaceMesh mesh);

/// What bind.report.json tells of one bound surface.
struct BindStatistics {
  std::int64_t vertices = 0;
  std::int64_t extrapolated = 0;  ///< vertices with a weight outside [0, 1]: outside every element
  double largestExcursion = 0;    ///< the largest distance of a weight below 0 or above 1
};

BindStatistics bindStatistics(const BoundSurface& surface);

}  // namespace hexflesh
