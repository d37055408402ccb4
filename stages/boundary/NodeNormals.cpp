#include "hexflesh/boundary/NodeNormals.h"

namespace hexflesh {

ElementLattice::ElementLattice(const VoxelModel& model) {
  for (int a = 0; a < 3; ++a) {
    low_[a] = model.box.firstVoxel(a) - 1;
    size_[a] = std::int64_t(model.box.endVoxel(a, model.frame)) + 1 - low_[a];
    if (size_[a] < 0) size_[a] = 0;
  }
  occupied_.assign(std::size_t(size_[0] * size_[1] * size_[2]), 0);
  for (const std::int32_t row : model.elements.voxel) {
    const auto& v = model.voxels.index[std::size_t(row)];
    occupied_[std::size_t(((v[0] - low_[0]) * size_[1] + (v[1] - low_[1])) * size_[2] + (v[2] - low_[2]))] = 1;
  }
}

std::uint8_t ElementLattice::aroundNode(const std::array<std::int32_t, 3>& node) const {
  std::uint8_t bits = 0;
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy)
      for (int dz = 0; dz < 2; ++dz)
        if (isElement(node[0] + dx - 1, node[1] + dy - 1, node[2] + dz - 1))
          bits |= std::uint8_t(1 << (dx * 4 + dy * 2 + dz));
  return bits;
}

Eigen::Vector3d nodeNormal(std::uint8_t around, const std::array<double, 3>& voxelSize) {
  int difference[3] = {0, 0, 0};  // elements on the low side minus elements on the high side
  for (int bit = 0; bit < 8; ++bit) {
    if (!(around & (1 << bit))) continue;
    const int side[3] = {(bit >> 2) & 1, (bit >> 1) & 1, bit & 1};
    for (int a = 0; a < 3; ++a) difference[a] += side[a] ? -1 : 1;
  }
  return {difference[0] * voxelSize[1] * voxelSize[2], difference[1] * voxelSize[0] * voxelSize[2],
          difference[2] * voxelSize[0] * voxelSize[1]};
}

}  // namespace hexflesh
