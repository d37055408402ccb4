#pragma once
#include <string>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// The layers stage's cache key, also the `input_hash` of its materials.h5: program version, the
/// voxelise key (the elements it read), the `layers:` section, the materials with their parameters,
/// each volume's material and the content of the outer surface's mesh file. A later stage recomputes
/// it to tell whether materials.h5 is current. Throws Error if the model has no `layers:` section.
std::string hashLayersInputs(const ModelDescription& model, const ChunkSpec& chunk);

}  // namespace hexflesh
