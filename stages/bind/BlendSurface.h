#pragma once
#include "hexflesh/bind/NearestElement.h"
#include "hexflesh/grid/ElementBlend.h"
#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// The blended binding of `mesh`'s vertices (model.yaml `binding: blended`, docs/stages/bind.md, "Blended binding").
///
/// A vertex at p lies in one cell of the lattice of element centres: with c = (p − origin) ∘ / voxelSize
/// − ½ and b = ⌊c⌋, the cell's corners are the voxels b + δ, δ ∈ {0, 1}³, and their trilinear weights
/// Π_a (δ_a ? f_a : 1 − f_a), f = c − b. The blend keeps the corners that are elements, with their weights
/// divided by the sum of those, so it changes continuously with p wherever the sum is not 0; where no
/// corner with a weight above 0 is an element (p more than a voxel outside the model), the row is empty
/// and the vertex keeps equation 6 with its nearest element. Elements are listed first in their row, in
/// δ order (x slowest). Parallel over vertices (TBB), independent of the thread count.
ElementBlend blendSurface(const NearestElement& nearest, const SurfaceMesh& mesh);

/// The number of rows of `blend` that name an element (the rest follow their nearest element alone).
std::int64_t blendedVertexCount(const ElementBlend& blend);

}  // namespace hexflesh
