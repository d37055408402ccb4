#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// Which voxels are elements, over a voxel model's box grown by one voxel on every side, so that
/// each of the model's nodes can look at the eight voxels around it. Voxels outside the box (or
/// outside the grid) are not elements. A chunk's box carries a halo of a whole tile, so the eight
/// voxels around every node of an owned element lie inside it: the answers for those nodes are the
/// ones an unchunked run gives.
class ElementLattice {
 public:
  /// @param[in] model  a voxel model (its elements and box)
  explicit ElementLattice(const VoxelModel& model);

  /// Whether voxel (i, j, k) (global grid indices) is an element.
  bool isElement(std::int32_t i, std::int32_t j, std::int32_t k) const {
    const std::int64_t x = i - low_[0], y = j - low_[1], z = k - low_[2];
    if (x < 0 || y < 0 || z < 0 || x >= size_[0] || y >= size_[1] || z >= size_[2]) return false;
    return occupied_[std::size_t((x * size_[1] + y) * size_[2] + z)] != 0;
  }

  /// Bit (dx · 4 + dy · 2 + dz) set where voxel node + (dx − 1, dy − 1, dz − 1) is an element: the
  /// eight voxels that share node (i, j, k) as a corner.
  std::uint8_t aroundNode(const std::array<std::int32_t, 3>& node) const;

 private:
  std::array<std::int32_t, 3> low_{};
  std::array<std::int64_t, 3> size_{};
  std::vector<std::uint8_t> occupied_;
};

/// A node is outermost when some of the eight voxels around it is not an element (paper section
/// 4.4: "nodes not surrounded by elements on all sides").
inline bool isOutermost(std::uint8_t around) { return around != 0xFF; }

/// The outward normal of a node: the area-weighted sum of the outward unit normals of the exposed
/// element faces that have the node as a corner. A face between two of the eight voxels around the
/// node is exposed when one is an element and the other is not; its outward normal points from the
/// element to the other voxel. Summed, this is, per axis a,
///   n_a = A_a · (elements on the low side of the node along a − elements on its high side),
/// A_a the area of a face normal to a (voxelSize of the two other axes), so the normal points away
/// from the elements. Not normalised; zero for a node surrounded on all sides, and also for the
/// rare outermost node whose exposed faces cancel (elements only at opposite corners).
/// @param[in] around     aroundNode() of the node
/// @param[in] voxelSize  voxel edges, mm
Eigen::Vector3d nodeNormal(std::uint8_t around, const std::array<double, 3>& voxelSize);

}  // namespace hexflesh
