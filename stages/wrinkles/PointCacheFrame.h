#pragma once
#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Reads frame `frame` of a PC2 point cache (hexflesh-simulate's surfaces/<name>.pc2; layout in
/// docs/solver.md, "Outputs") as the surface `topology` with the frame's vertex positions: the cache
/// holds positions only, and its surface at rest (surfaces/<name>.obj) gives the triangles.
/// @param[in] path      PC2 file
/// @param[in] frame     0-based frame; −1 for the last
/// @param[in] topology  the surface whose vertices the cache moves, vertex for vertex
/// @param[in] name      surface name for messages
/// Throws Error naming the file for an unreadable file, a wrong signature or version, a point count
/// unlike the topology's, a size that is not the header's frames, a frame out of range, or a
/// non-finite coordinate.
SurfaceMesh readPointCacheFrame(const std::filesystem::path& path, std::int64_t frame, const SurfaceMesh& topology,
                                const std::string& name);

/// The same from a stream (seekable, binary), `source` naming it in messages and in the mesh's file.
SurfaceMesh readPointCacheFrame(std::istream& input, const std::string& source, std::int64_t frame,
                                const SurfaceMesh& topology, const std::string& name);

}  // namespace hexflesh
