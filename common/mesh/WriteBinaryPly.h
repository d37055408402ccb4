#pragma once
#include <filesystem>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Writes a surface as binary little-endian PLY (float x y z; uchar-int triangle lists; a comment with
/// the mesh's name). It shares welded vertices, so it is a third the size of the same surface as STL and
/// loads without welding every corner. Throws Error naming the file if it cannot be written.
void writeBinaryPly(const SurfaceMesh& mesh, const std::filesystem::path& path);

}  // namespace hexflesh
