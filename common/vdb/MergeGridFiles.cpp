#include "hexflesh/vdb/MergeGridFiles.h"

#include <fmt/core.h>

#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {

openvdb::GridPtrVec mergeFloatGridFiles(const std::vector<GridFileVersion>& versions, const std::string& key) {
  initialiseOpenVdb();
  std::vector<openvdb::FloatGrid::Ptr> merged;
  for (const GridFileVersion& version : versions) {
    const std::string name = version.path.filename().string();
    openvdb::GridPtrVecPtr grids;
    try {
      openvdb::io::File file(version.path.string());
      file.open(/*delayLoad=*/false);  // leaves are copied and changed after the file is closed
      grids = file.getGrids();
      file.close();
    } catch (const openvdb::Exception& error) {
      throw Error(fmt::format("{}: cannot read {}: {}", version.label, name, error.what()));
    }
    if (merged.empty()) {
      for (const auto& base : *grids) {
        auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!grid)
          throw Error(fmt::format("{}: {}: grid '{}' is not a float grid", version.label, name, base->getName()));
        grid->insertMeta("input_hash", openvdb::StringMetadata(key));
        merged.push_back(grid);
      }
      continue;
    }
    if (grids->size() != merged.size())
      throw Error(fmt::format("{}: {} holds {} grids, the first version {}", version.label, name, grids->size(),
                              merged.size()));
    for (std::size_t g = 0; g < merged.size(); ++g) {
      auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[g]);
      if (!grid || grid->getName() != merged[g]->getName())
        throw Error(fmt::format("{}: {}: grid {} is not the float grid '{}' of the first version", version.label, name,
                                g, merged[g]->getName()));
      openvdb::FloatTree& target = merged[g]->tree();
      for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        openvdb::FloatTree::LeafNodeType* existing = target.probeLeaf(leaf->origin());
        if (!existing) {
          target.addLeaf(new openvdb::FloatTree::LeafNodeType(*leaf));
          continue;
        }
        for (auto value = leaf->cbeginValueOn(); value; ++value) existing->setValueOn(value.pos(), *value);
      }
    }
  }
  return openvdb::GridPtrVec(merged.begin(), merged.end());
}

}  // namespace hexflesh
