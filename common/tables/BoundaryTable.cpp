#include "hexflesh/tables/BoundaryTable.h"

#include "hexflesh/hdf5/GridFrameFile.h"
#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

void writeBoundaryNodes(const std::filesystem::path& path, const VoxelModel& model, const BoundarySpec& spec,
                        const BoundaryNodes& nodes, const Provenance& provenance) {
  TableFile file(path, TableFile::Mode::Create);
  file.setAttribute("/", "format", std::string("hexflesh-boundary"));
  file.setAttribute("/", "format_version", std::int64_t{1});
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
  std::vector<std::string> regions;
  for (const auto& g : spec.rigidRegions) regions.push_back(g.name);
  file.createGroup("rigid_regions");
  file.writeStrings("rigid_regions/names", regions);

  const std::uint64_t count = model.nodeIndex.size();
  file.write("nodes/index", reinterpret_cast<const std::int32_t*>(model.nodeIndex.data()), 3 * count, {count, 3});
  file.write("nodes/owned", nodes.owned, {count});
  file.write("nodes/kind", reinterpret_cast<const std::uint8_t*>(nodes.kind.data()), count, {count});
  file.write("nodes/restriction", nodes.restriction, {count});
  file.write("nodes/rigid_region", nodes.rigidRegion, {count});
  file.write("nodes/signed_distance", nodes.signedDistance, {count});
  file.close();
}

}  // namespace hexflesh
