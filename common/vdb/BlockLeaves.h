#pragma once
#include <openvdb/openvdb.h>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace hexflesh {

/// Leaves of a float grid made block by block from parallel tasks (a narrow band computed per block
/// of voxels, as findClosestTriangles gives it), then handed to one tree: the tree is the same
/// whatever order the blocks finish in.
class BlockLeaves {
 public:
  using Leaf = openvdb::FloatTree::LeafNodeType;

  /// Adds the leaves of the block of side³ voxels whose first voxel is `origin` (side a multiple of
  /// the leaves' 8) that hold a value: `value(xyz, v)` returns whether voxel xyz is on, with value v.
  /// Thread-safe.
  template <class Value>
  void add(const std::array<std::int32_t, 3>& origin, int side, float background, Value&& value) {
    std::vector<std::unique_ptr<Leaf>> made;
    for (int x = 0; x < side; x += int(Leaf::DIM))
      for (int y = 0; y < side; y += int(Leaf::DIM))
        for (int z = 0; z < side; z += int(Leaf::DIM)) {
          auto leaf =
              std::make_unique<Leaf>(openvdb::Coord(origin[0] + x, origin[1] + y, origin[2] + z), background, false);
          bool any = false;
          for (openvdb::Index offset = 0; offset < Leaf::SIZE; ++offset) {
            float v = background;
            if (!value(leaf->offsetToGlobalCoord(offset), v)) continue;
            leaf->setValueOn(offset, v);
            any = true;
          }
          if (any) made.push_back(std::move(leaf));
        }
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& leaf : made) leaves_.push_back(std::move(leaf));
  }

  /// Moves every leaf added into `tree`.
  void moveInto(openvdb::FloatTree& tree) {
    for (auto& leaf : leaves_) tree.addLeaf(leaf.release());
    leaves_.clear();
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Leaf>> leaves_;
};

}  // namespace hexflesh
