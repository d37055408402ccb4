#pragma once
#include <openvdb/openvdb.h>

#include <filesystem>
#include <string>

#include "hexflesh/boundary/SurfaceProximity.h"
#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/grid/TileBox.h"

namespace hexflesh {

/// The half-width of a sliding surface's distance band, mm: |voxelSize| (no restricted node lies
/// farther from its surface: an external node's box, an internal node's element, meets the surface
/// within that) plus four edges of the distance voxels. It depends on the grid alone, so every
/// chunk builds the same band.
double slidingBandWidth(const GridFrame& frame);

/// The narrow-band signed distance to a sliding surface (`<surface>.sdf.vdb`, docs/formats.md): a
/// float grid `distance` of cubic voxels of the smallest element edge e, voxel (i, j, k) centred at
/// origin + (i + ½) · e, holding SurfaceProximity::closestPoint's signed distance (exact, negative on
/// the side the surface's normals point away from) at every voxel centre within `bandWidth` of the
/// surface, over the voxels whose centres lie within `bandWidth` of the nodes of `box`. Inactive
/// voxels read +bandWidth.
///
/// Each voxel's closest surface point lies on a triangle that a region holding the voxel names
/// (ClosestPointRegions: the triangles' prisms, the sharp edges' wedges, the sharp corners' cones).
/// So the regions are scan-converted into voxels, and each voxel takes the smallest distance, by
/// (distance, triangle), over the triangles its regions name: closestPoint's answer, at a few
/// triangle distances a voxel rather than a BVH query (findClosestTriangles, per block of 16³ voxels
/// over the regions that meet it). Each value depends on its voxel index alone: any thread count,
/// and any chunk where its box reaches, gives the same value.
/// @param[in] surface    the sliding surface
/// @param[in] frame      the grid frame (origin and voxel size)
/// @param[in] box        the tiles of this run
/// @param[in] bandWidth  mm, > 0 (slidingBandWidth)
openvdb::FloatGrid::Ptr computeSlidingDistanceGrid(const SurfaceProximity& surface, const GridFrame& frame,
                                                   const TileBox& box, double bandWidth);

/// Writes the grid to an OpenVDB file with the metadata `input_hash` and `band_width_mm`. Throws
/// Error naming the file if it cannot be written.
void writeSlidingDistanceGrid(const std::filesystem::path& path, const openvdb::FloatGrid& grid,
                              const std::string& inputHash, double bandWidth);

}  // namespace hexflesh
