#pragma once
#include <filesystem>
#include <string>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Reads one frame of a simulated surface, an OBJ file as hexflesh-simulate writes it ("v x y z" and
/// "f a b c" lines), keeping the vertices in the file's order and unwelded. loadSurfaceMesh welds
/// vertices whose written positions coincide, and which ones coincide changes from frame to frame, so
/// two frames read through it need not correspond vertex by vertex; frames read through this do.
/// Polygons are split into fans; texture and normal indices ("f 1/2/3") and negative indices are
/// accepted, other lines ignored.
/// @param[in] path  OBJ file
/// @param[in] name  surface name for messages
/// Throws Error naming the file and line for an unreadable file, a malformed vertex or face, an index
/// out of range, non-finite coordinates, or a file with no triangles.
SurfaceMesh readSurfaceFrame(const std::filesystem::path& path, const std::string& name);

}  // namespace hexflesh
