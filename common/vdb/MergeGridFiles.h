#pragma once
#include <openvdb/openvdb.h>

#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh {

/// One version of a grid file: a chunk's, with how to name it in messages ("chunk K/N of stage S (<folder>)").
struct GridFileVersion {
  std::filesystem::path path;
  std::string label;
};

/// Merges the versions of one float grid file, each holding the same grids by name and order, into the
/// grids one run over their union would write: a leaf only one version holds is taken whole (its
/// inactive values too), a leaf several hold gets every version's active values, which agree where the
/// versions overlap because each value is a function of its voxel alone. Metadata comes from the first
/// version, with `input_hash` replaced by `key`. Throws Error naming the version that cannot be read or
/// whose grids differ from the first's.
openvdb::GridPtrVec mergeFloatGridFiles(const std::vector<GridFileVersion>& versions, const std::string& key);

}  // namespace hexflesh
