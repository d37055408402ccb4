#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Volume enclosed by a closed mesh (divergence theorem), mm³; negative if its normals point inward.
double enclosedVolume(const SurfaceMesh& mesh);

/// Total area of the mesh's triangles, mm².
double surfaceArea(const SurfaceMesh& mesh);

/// The mean position of the given vertices (ids into mesh.vertices, non-empty).
Eigen::Vector3d vertexCentroid(const SurfaceMesh& mesh, const std::vector<std::int32_t>& vertices);

/// The triangles of each connected component (triangles sharing a vertex), largest first (ties: by
/// lowest triangle index).
std::vector<std::vector<std::int32_t>> triangleComponents(const SurfaceMesh& mesh);

/// The sub-mesh of the given triangles, its vertices renumbered in order of first use.
SurfaceMesh subMesh(const SurfaceMesh& mesh, const std::vector<std::int32_t>& triangles, const std::string& name);

}  // namespace hexflesh
