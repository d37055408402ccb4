#pragma once
#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Where a muscle attaches, its origin or its insertion, as a user gives it: a box, the ids of some of
/// the muscle mesh's vertices, or another surface (a bone, a tendon) that the muscle touches.
struct AttachmentRegion {
  std::string description;                  ///< as given, for messages ("box:…", "vertices:…", "mesh:…")
  std::optional<Eigen::AlignedBox3d> box;   ///< the vertices inside it (mm)
  std::vector<std::int32_t> vertices;       ///< these vertex ids of the muscle mesh
  std::optional<SurfaceMesh> surface;       ///< the vertices within `reach` of this surface
  double reach = 0.5;                       ///< mm, for `surface`
};

/// Parses one region from its command-line or model.yaml spelling:
///   box:XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX     (mm)
///   vertices:I,J,K,…                      (0-based vertex ids of the muscle mesh, as loaded)
///   mesh:PATH[,REACH]                     (a surface mesh; REACH in mm, default 0.5)
/// @param[in] text   the spelling
/// @param[in] where  what to name in errors (the option or the field)
/// Throws Error naming `where` and the expected forms for anything else.
AttachmentRegion parseAttachmentRegion(const std::string& text, const std::string& where);

/// The file a `mesh:PATH[,REACH]` region reads, or nothing for the other forms.
std::optional<std::filesystem::path> attachmentRegionFile(const std::string& text);

/// The muscle mesh's vertices in the region, ascending.
/// Throws Error naming the muscle and the region when a vertex id is out of range or when no vertex of
/// the muscle lies in the region (it does not touch the muscle).
std::vector<std::int32_t> attachmentVertices(const SurfaceMesh& muscle, const AttachmentRegion& region);

/// Distance from p to triangle (a, b, c) (closest point by Voronoi regions, Ericson 2005, 5.1.5).
double pointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c);

}  // namespace hexflesh
