#pragma once
#include <string>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// The fibres stage's default Newton tolerance on |x − V(u)|, mm (its --tolerance).
inline constexpr double kDefaultFibresTolerance = 1e-6;

/// The fibres stage's cache key, also the `input_hash` of its fibres.h5: program version, the voxelise
/// key, the Newton tolerance (mm) and every muscle's name, maximum active stress and NURBS file
/// content. A later stage recomputes it to tell whether fibres.h5 is current. Throws Error naming the
/// muscle if a muscle volume has no NURBS surface.
std::string hashFibresInputs(const ModelDescription& model, const ChunkSpec& chunk, double tolerance);

}  // namespace hexflesh
