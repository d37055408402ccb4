#pragma once
#include <openvdb/openvdb.h>
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// Distance below the outer skin surface, from a narrow-band distance grid of the surface.
///
/// The grid's voxels are cubes of edge `spacing`, placed so that their centres are the points
/// origin + (i + ½) · spacing (with spacing equal to the element edge, the element centres). Each
/// value is the exact distance to the closest triangle (the smallest (distance, triangle index),
/// found from the surface's closest-point regions: ClosestTriangles.h), signed by the side of that
/// triangle (negative on the side the triangle's normal points away from, the tissue side of an
/// outward-facing surface), so that the field is smooth across the surface and trilinear
/// interpolation does not round off the kink |d| has there. The band is one-sided: it reaches
/// `bandWidth` into the tissue and `outsideWidth` out of it, where only interpolation cells of
/// points next to the surface need it. The surface may be open (e.g. only the top face of a block).
/// Values beyond the band are ±bandWidth. A voxel's value depends on its index alone: the same grid
/// for any thread count, and a chunk's `region` holds exactly the whole band's values there.
class SkinDistance {
 public:
  /// Distance voxels (i, j, k) with lo ≤ (i, j, k) ≤ hi per axis.
  struct Region {
    std::array<std::int32_t, 3> lo, hi;
    /// Every voxel.
    static Region everywhere();
  };

  /// @param[in] surface    the outer surface, triangles counter-clockwise seen from outside
  /// @param[in] origin     a point that is a corner of the distance voxels, mm
  /// @param[in] spacing    distance voxel edge, mm, > 0
  /// @param[in] bandWidth  depth of the band on the tissue side, mm, > 0 (rounded up to whole
  ///                       voxels): depths up to it are resolved
  /// @param[in] outsideWidth  reach of the band on the other side, mm; 0: two voxel edges
  /// @param[in] region     the voxels to keep (a chunk's); the others are beyond the band
  SkinDistance(const SurfaceMesh& surface, const std::array<double, 3>& origin, double spacing, double bandWidth,
               double outsideWidth = 0, const Region& region = Region::everywhere());

  /// Reads depths for one thread: an accessor and the eight values of the last cell it read, so that
  /// consecutive samples along a line read the grid once per cell.
  class Cursor {
   public:
    explicit Cursor(const SkinDistance& distance)
        : distance_(distance), accessor_(distance.grid_->getConstAccessor()) {}
    /// Trilinear depth |d| of a point below the surface, mm: the values at the cell's eight voxel
    /// centres interpolated along x, then y, then z (the weights of tools::BoxSampler); clamped at
    /// bandWidth(). A point whose cell has a corner beyond the band (where the value has no sign)
    /// gets bandWidth().
    double depth(const Eigen::Vector3d& point);
    /// Bounds of depth() over the box centre ± halfExtent (mm): depth(centre) ± Σ_axis G_axis ·
    /// halfExtent_axis, where G_axis bounds each partial derivative of the interpolant (the largest
    /// difference of neighbouring values along the axis among the voxels whose cells meet the box,
    /// over the spacing). Returns false if one of those voxels lies beyond the band.
    bool depthBounds(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent, double& low, double& high);
    /// True if every point of the box has depth ≥ `threshold` (< bandWidth()): each voxel whose cell
    /// meets the box lies beyond the band or has |value| ≥ threshold, all of one sign (so that every
    /// interpolation is bandWidth() or a mean of values of that sign).
    bool deeperThan(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent, double threshold);

   private:
    const SkinDistance& distance_;
    openvdb::FloatGrid::ConstAccessor accessor_;
    openvdb::Coord cell_{std::numeric_limits<std::int32_t>::min()};
    bool complete_ = false;
    double values_[2][2][2];
  };

  double spacing() const { return spacing_; }
  double bandWidth() const { return bandWidth_; }
  const openvdb::FloatGrid& grid() const { return *grid_; }

  /// Writes the signed grid as "outer_distance" to an OpenVDB file (skin.sdf.vdb, docs/formats.md),
  /// with `inputHash` as metadata.
  void write(const std::filesystem::path& path, const std::string& inputHash) const;

 private:
  openvdb::FloatGrid::Ptr grid_;
  std::array<double, 3> origin_;
  double spacing_, bandWidth_;
};

}  // namespace hexflesh
