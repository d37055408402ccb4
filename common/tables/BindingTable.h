#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/grid/ElementBlend.h"
#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/tables/ReadTable.h"

namespace hexflesh {

/// binding.h5's format; hexflesh-bind writes it.
inline constexpr TableFormat kBindingFormat{"hexflesh-binding", 1, "bind", "binding.h5"};

/// A visual surface bound to the hex mesh (paper section 4.5, equation 6): each vertex to the element
/// with the closest centre, with three weights along the element's local axes.
///
/// The solver moves a vertex with its element trilinearly: x(p) = Σ_c N_c(t) (X_c + u_c) over the
/// element's corners c in kHexCorners order, t_i = 1 − w_i, N_c = Π_i (t_i if corner c is on the far
/// side of axis i, else 1 − t_i) (docs/solver.md). At rest that reproduces the vertex, and under any
/// affine map of the nodes the vertex follows the same map, inside the element or not.
struct BoundSurface {
  SurfaceMesh mesh;                            ///< the surface, welded vertices
  std::vector<std::int32_t> element;           ///< #V the element each vertex is bound to
  std::vector<std::array<double, 3>> weights;  ///< #V equation 6, w_i = 1 − (p_i − x_i) / e_i
  ElementBlend blend;                          ///< `binding: blended` only, else empty
};

/// The contents of binding.h5: the grid frame the weights refer to and the bound visual surfaces, in
/// `visual_surfaces` order.
struct Binding {
  GridFrame frame;
  std::vector<BoundSurface> surfaces;
};

/// Writes binding.h5 (docs/formats.md): the surfaces' names, and per surface its welded vertex
/// positions, triangles, bound elements and equation-6 weights (and, blended, the blend elements and
/// weights); the grid frame and the provenance.
void writeBinding(const std::filesystem::path& path, const Binding& binding, const Provenance& provenance);

/// Reads binding.h5 back. Each surface's mesh is named as in `/surfaces/names`, with `path` as its
/// file. Throws Error naming the file and the dataset when it is missing, malformed or inconsistent
/// (shapes that disagree, a triangle naming a vertex that does not exist, a negative element id, a
/// blend that elementBlendProblem finds wrong).
Binding readBinding(const std::filesystem::path& path, Provenance* provenance = nullptr);

/// What a later stage reads of the bind stage: `folder`/binding.h5, which must exist and have been made
/// from the inputs whose bind cache key is `bindKey` (hashBindInputs). Throws Error telling the user to
/// run hexflesh-bind when it is missing or was made from other inputs.
Binding readCurrentBinding(const std::filesystem::path& folder, const std::string& bindKey);

}  // namespace hexflesh
