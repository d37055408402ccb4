#pragma once
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// Loads (in parallel) the visual surfaces of `visual_surfaces:`, in that order. They may be open.
/// Throws Error naming the surface and its file if one cannot be read.
std::vector<SurfaceMesh> loadVisualSurfaces(const ModelDescription& model);

/// The bind stage's cache key, which binding.h5 carries as its `input_hash`: program version, the
/// voxelise stage's key of the whole grid (the elements the surfaces are bound to) and the names and
/// file contents of the visual surfaces. A later stage compares it with binding.h5's to know that the
/// bindings belong to this model description.
std::string hashBindInputs(const ModelDescription& model);

}  // namespace hexflesh
