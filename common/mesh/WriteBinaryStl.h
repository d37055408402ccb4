#pragma once
#include <filesystem>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Writes a surface as binary STL (float coordinates, one normal per triangle), the format of ours
/// that loads fastest. Throws Error naming the file if it cannot be written.
void writeBinaryStl(const SurfaceMesh& mesh, const std::filesystem::path& path);

}  // namespace hexflesh
