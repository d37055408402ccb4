#include "hexflesh/tables/BoundaryTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"

#include <cmath>

namespace hexflesh {

void writeBoundaryNodes(const std::filesystem::path& path, const VoxelModel& model, const BoundarySpec& spec,
                        const BoundaryNodes& nodes, const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  writeTableFormat(file, kBoundaryFormat);
  writeProvenance(file, provenance);
  writeGridFrame(file, "grid", model.frame);

  std::vector<std::string> names;
  std::vector<std::uint8_t> kind, placement;
  for (const auto& r : spec.restrictions) {
    names.push_back(r.surface);
    kind.push_back(r.kind == RestrictionKind::Rigid ? 1 : 2);
    placement.push_back(r.placement == RestrictionPlacement::External ? 1 : 0);
  }
  file.createGroup("restrictions");
  file.writeStrings("restrictions/names", names);
  file.write("restrictions/kind", kind, {kind.size()});
  file.write("restrictions/placement", placement, {placement.size()});
  // Whether a restriction holds any sliding node decides the solver's list of sliding surfaces; each
  // chunk's count lets a chunk's model part know that list without the other chunks' nodes.
  std::vector<std::int64_t> sliding(spec.restrictions.size(), 0);
  for (std::size_t n = 0; n < nodes.kind.size(); ++n)
    if (nodes.owned[n] && nodes.kind[n] == NodeKind::Sliding && nodes.restriction[n] >= 0 &&
        std::size_t(nodes.restriction[n]) < sliding.size())
      ++sliding[std::size_t(nodes.restriction[n])];
  file.write("restrictions/sliding_nodes", sliding, {sliding.size()});
  std::vector<std::string> regions;
  for (const auto& g : spec.rigidRegions) regions.push_back(g.name);
  file.createGroup("rigid_regions");
  file.writeStrings("rigid_regions/names", regions);
  std::vector<std::string> anchors;
  for (const auto& a : spec.elasticAnchors) anchors.push_back(a.region.name);
  file.createGroup("elastic_anchors");
  file.writeStrings("elastic_anchors/names", anchors);

  const std::uint64_t count = model.nodeIndex.size();
  file.write("nodes/index", reinterpret_cast<const std::int32_t*>(model.nodeIndex.data()), 3 * count, {count, 3});
  file.write("nodes/owned", nodes.owned, {count});
  file.write("nodes/kind", reinterpret_cast<const std::uint8_t*>(nodes.kind.data()), count, {count});
  file.write("nodes/restriction", nodes.restriction, {count});
  file.write("nodes/rigid_region", nodes.rigidRegion, {count});
  file.write("nodes/signed_distance", nodes.signedDistance, {count});
  file.write("nodes/anchor", nodes.anchor, {count});
  file.write("nodes/anchor_stiffness", nodes.anchorStiffness, {count});
  file.close();
}

BoundaryTable readBoundaryTable(const TableFile& file) {
  requireTableFormat(file, kBoundaryFormat);
  BoundaryTable table;
  table.restrictionNames = file.readStrings("restrictions/names");
  const std::size_t r = table.restrictionNames.size();
  for (const std::uint8_t kind : readColumn<std::uint8_t>(file, "restrictions/kind", r)) {
    if (kind != 1 && kind != 2)
      throw Error(
          fmt::format("{}: restrictions/kind holds {}, not 1 (rigid) or 2 (sliding)", file.path().string(), int(kind)));
    table.restrictionKind.push_back(kind == 1 ? RestrictionKind::Rigid : RestrictionKind::Sliding);
  }
  table.rigidRegionNames = file.readStrings("rigid_regions/names");
  table.anchorNames = file.readStrings("elastic_anchors/names");
  table.nodeIndex = readIndexRows(file, "nodes/index");
  const std::size_t count = table.nodeIndex.size();
  BoundaryNodes& nodes = table.nodes;
  nodes.owned = readColumn<std::uint8_t>(file, "nodes/owned", count);
  const auto kinds = readColumn<std::uint8_t>(file, "nodes/kind", count);
  nodes.restriction = readColumn<std::int32_t>(file, "nodes/restriction", count);
  nodes.rigidRegion = readColumn<std::int32_t>(file, "nodes/rigid_region", count);
  nodes.signedDistance = readColumn<double>(file, "nodes/signed_distance", count);
  nodes.anchor = readColumn<std::int32_t>(file, "nodes/anchor", count);
  nodes.anchorStiffness = readColumn<double>(file, "nodes/anchor_stiffness", count);
  const auto fail = [&](std::size_t n, const std::string& what) {
    throw Error(fmt::format("{}: node {}: {}", file.path().string(), n, what));
  };
  const auto onSurfaceOf = [&](std::int32_t restriction, RestrictionKind kind) {
    return restriction >= 0 && table.restrictionKind[std::size_t(restriction)] == kind;
  };
  nodes.kind.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const std::int32_t restriction = nodes.restriction[n], region = nodes.rigidRegion[n];
    if (kinds[n] > static_cast<std::uint8_t>(NodeKind::Sliding))
      fail(n, fmt::format("nodes/kind is {}, not 0, 1 or 2", int(kinds[n])));
    const auto kind = static_cast<NodeKind>(kinds[n]);
    if (restriction < -1 || restriction >= std::int32_t(r))
      fail(n, fmt::format("nodes/restriction is {}", restriction));
    if (region < -1 || region >= std::int32_t(table.rigidRegionNames.size()))
      fail(n, fmt::format("nodes/rigid_region is {}", region));
    if (kind == NodeKind::Sliding && !onSurfaceOf(restriction, RestrictionKind::Sliding))
      fail(n, "sliding, but its restriction is not a sliding surface");
    if (kind == NodeKind::Sliding && !std::isfinite(nodes.signedDistance[n]))
      fail(n, "nodes/signed_distance is not finite");
    if (kind == NodeKind::Rigid && region < 0 && !onSurfaceOf(restriction, RestrictionKind::Rigid))
      fail(n, "rigid, but neither a rigid region nor a rigid surface holds it");
    const std::int32_t anchor = nodes.anchor[n];
    const double stiffness = nodes.anchorStiffness[n];
    if (anchor < -1 || anchor >= std::int32_t(table.anchorNames.size()))
      fail(n, fmt::format("nodes/anchor is {}", anchor));
    if (anchor >= 0 ? !(stiffness > 0 && std::isfinite(stiffness)) : stiffness != 0)
      fail(n, fmt::format("nodes/anchor_stiffness is {} for nodes/anchor {}", stiffness, anchor));
    if (anchor >= 0 && kind == NodeKind::Rigid) fail(n, "rigid, but an elastic anchor holds it too");
    nodes.kind.push_back(kind);
  }
  return table;
}

BoundaryTable readCurrentBoundary(const std::filesystem::path& folder, const std::string& boundaryKey,
                                  const VoxelModel& elements) {
  const TableFile file = openCurrentTable(folder, kBoundaryFormat, boundaryKey);
  requireSameFrame(file, elements.frame);
  BoundaryTable table = readBoundaryTable(file);
  requireSameIndices(file, "nodes/index", table.nodeIndex, elements.nodeIndex, "node");
  return table;
}

std::vector<std::int64_t> readCurrentSlidingNodeCounts(const std::filesystem::path& folder,
                                                       const std::string& boundaryKey, std::size_t restrictions) {
  const TableFile file = openCurrentTable(folder, kBoundaryFormat, boundaryKey);
  std::vector<std::int64_t> counts = readColumn<std::int64_t>(file, "restrictions/sliding_nodes", restrictions);
  for (const std::int64_t count : counts)
    if (count < 0)
      throw Error(fmt::format("{}: restrictions/sliding_nodes holds {}; run hexflesh-boundary again",
                              file.path().string(), count));
  return counts;
}

}  // namespace hexflesh
