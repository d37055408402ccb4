#pragma once
#include <filesystem>

#include "hexflesh/ModelDescription.h"
#include "hexflesh/Provenance.h"
#include "hexflesh/RestrictNodes.h"
#include "hexflesh/VoxelModel.h"

namespace hexflesh {

/// Writes the boundary stage's table, boundary.h5 (layout in docs/formats.md): the grid frame, the
/// restricting surfaces (name, kind, placement) and rigid regions (name) of `spec`, and per node of
/// `model` its grid index, owned flag, kind, restricting surface, rigid region and signed distance.
void writeBoundaryNodes(const std::filesystem::path& path, const VoxelModel& model, const BoundarySpec& spec,
                        const BoundaryNodes& nodes, const Provenance& provenance);

}  // namespace hexflesh
