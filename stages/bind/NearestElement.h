#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/grid/GridFrame.h"

namespace hexflesh {

/// The element whose centre is closest to a point (paper section 4.5: "the closest element, determined
/// by distance tests from the element centres"), found through an element-index grid.
///
/// The index holds what the voxelise stage's `element_index` grid holds, the way OpenVDB holds it, built
/// from the elements' grid indices: tiles of kTileSize³ voxels, only the tiles holding an element
/// stored, each a block of element ids (−1 where the voxel is no element). A query visits the voxels in shells of
/// growing Chebyshev radius around the point's voxel (whole empty tiles skipped) and stops as soon as no unvisited
/// voxel of the elements' bounding box can hold a centre as close as the best found, so points outside the model,
/// however far, get the exact answer too. Cuboid voxels are allowed: the stopping test is the
/// Euclidean distance to the unvisited part of the box.
///
/// The answer is a pure function of the point and the elements: the squared distance is evaluated as
/// Σ_a (c_a − p_a)², c_a = origin_a + (i_a + ½) · voxelSize_a, and ties go to the lowest element id.
/// Queries are const and may run concurrently.
class NearestElement {
 public:
  /// @param[in] frame         the grid frame of the elements
  /// @param[in] elementIndex  #E × 3 voxel grid indices of the elements, row e for element id e (as
  ///                          elements.h5 stores them); each inside the frame's voxels, each voxel
  ///                          at most once
  /// Throws Error for an index outside the frame, a voxel given twice or a size not a multiple of 3.
  NearestElement(const GridFrame& frame, const std::vector<std::int32_t>& elementIndex);

  struct Found {
    std::int32_t element = -1;            ///< the element id, −1 if there are no elements
    std::array<std::int32_t, 3> voxel{};  ///< its voxel grid index
  };
  /// The element with the closest centre to `point` (mm).
  Found find(const Eigen::Vector3d& point) const;
  /// The element at grid index `voxel`, or −1 where that voxel is no element (or lies off the grid).
  std::int32_t elementAt(const std::array<std::int64_t, 3>& voxel) const;

  const GridFrame& frame() const { return frame_; }
  std::size_t elementCount() const { return count_; }

 private:
  struct Best;
  /// Offers every element of the voxel box lo ≤ index ≤ hi (clipped to the elements' bounds) to `best`.
  void visitBox(const Eigen::Vector3d& point, std::array<std::int64_t, 3> lo, std::array<std::int64_t, 3> hi,
                Best& best) const;

  GridFrame frame_;
  std::size_t count_ = 0;
  std::array<std::int32_t, 3> tiles_{0, 0, 0};
  std::array<std::int64_t, 3> lo_{0, 0, 0}, hi_{-1, -1, -1};  ///< voxel bounds of the elements, inclusive
  std::vector<std::int32_t> tileBlock_;  ///< per tile (x-major), its block in blocks_, or −1 if it has no element
  std::vector<std::int32_t> blocks_;     ///< kTileSize³ element ids per stored tile, leaf order
};

}  // namespace hexflesh
