// hexflesh-boundary: rigid, sliding and elastically anchored nodes from restricting surfaces, rigid
// regions and elastic anchors (paper §4.4, Figure 8).
//
//   hexflesh-boundary --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads the voxelise stage's elements.h5 from the work folder (or <work>/chunk-K-of-N/ with --chunk)
// and writes boundary.h5, one <surface>.sdf.vdb per sliding surface and boundary.report.json beside
// it; does nothing if they are up to date.
#include <CLI/CLI.hpp>

#include <tbb/task_group.h>
#include <nlohmann/json.hpp>

#include <optional>

#include "hexflesh/Version.h"
#include "hexflesh/boundary/RestrictNodes.h"
#include "hexflesh/boundary/SlidingDistanceGrid.h"
#include "hexflesh/inputs/BoundaryInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

const char* kindName(RestrictionKind kind) { return kind == RestrictionKind::Rigid ? "rigid" : "sliding"; }
const char* placementName(RestrictionPlacement placement) {
  return placement == RestrictionPlacement::External ? "external" : "internal";
}
const char* shapeName(RigidRegionSpec::Shape shape) {
  switch (shape) {
    case RigidRegionSpec::Shape::InsideBox:
      return "box";
    case RigidRegionSpec::Shape::OutsideBox:
      return "outside_box";
    case RigidRegionSpec::Shape::InsideSurface:
      return "surface";
  }
  return "";
}

/// The warnings of one restricting surface: it restricts nothing, or its normals seem to face away
/// from the tissue (a closed surface enclosing negative volume; an external surface most of whose
/// box hits face along its normals rather than against them).
std::vector<std::string> restrictionWarnings(const RestrictionSpec& spec, const RestrictionCounts& counts,
                                             const SurfaceProximity& proximity) {
  std::vector<std::string> warnings;
  if (counts.claimed == 0)
    warnings.push_back(
        fmt::format("surface '{}' restricts no node ({} candidate nodes, {} box hits): it misses the model",
                    spec.surface, counts.candidates, counts.boxHits));
  if (proximity.closed() && proximity.signedVolume() < 0)
    warnings.push_back(
        fmt::format("surface '{}' ({}) is closed but encloses a negative volume ({:.6g} mm³): its "
                    "normals point inward; reverse its triangles",
                    spec.surface, proximity.mesh().file.string(), proximity.signedVolume()));
  if (spec.placement == RestrictionPlacement::External && counts.boxHits > 0 && 2 * counts.facingAlong > counts.boxHits)
    warnings.push_back(
        fmt::format("surface '{}': {} of the {} nodes whose box it meets face along its normals instead "
                    "of against them: its normals seem to point away from the tissue",
                    spec.surface, counts.facingAlong, counts.boxHits));
  return warnings;
}

int runBoundary(const StageOptions& options) {
  StageRun run("boundary", options);
  const ModelDescription description = loadModelDescription(options.model);
  if (run.skip(hashBoundaryInputs(description, run.chunk()))) return 0;
  const BoundarySpec& spec = *description.boundary;

  // elements.h5 is read while the restricting surfaces load and their searches are built, and the
  // sliding distance grids are computed while the nodes are restricted: neither of a pair needs the
  // other, and each leaves cores idle (HDF5's reading and assimp's parsing are serial).
  std::optional<VoxelModel> read;
  std::optional<BoundaryInputs> loaded;
  std::vector<std::unique_ptr<SurfaceProximity>> proximity;
  std::vector<const SurfaceProximity*> proximityPointers;
  tbb::task_group overlapped;
  double readSeconds = 0, prepareSeconds = 0;
  overlapped.run([&] {
    const Stopwatch clock;
    // Nodes are restricted by position alone: the voxels' volume weights are not read.
    read.emplace(readCurrentVoxelModel(run.folder(), hashVoxeliseInputs(description, run.chunk()),
                                       VoxelTables::WithoutVolumeWeights));
    readSeconds = clock.seconds();
  });
  overlapped.run_and_wait([&] {
    const Stopwatch clock;
    loaded.emplace(loadBoundaryInputs(description));
    for (const auto& mesh : loaded->restrictions) {
      proximity.push_back(std::make_unique<SurfaceProximity>(mesh));
      proximityPointers.push_back(proximity.back().get());
    }
    prepareSeconds = clock.seconds();
  });
  overlapped.wait();
  run.recordSeconds("read_elements", readSeconds);
  run.recordSeconds("prepare", prepareSeconds);
  const VoxelModel& model = *read;
  const BoundaryInputs& inputs = *loaded;

  BoundaryStatistics stats;
  std::optional<BoundaryNodes> restricted;
  const double band = slidingBandWidth(model.frame);
  std::vector<std::pair<std::size_t, openvdb::FloatGrid::Ptr>> grids;
  double restrictSeconds = 0, gridSeconds = 0;
  overlapped.run([&] {
    const Stopwatch clock;
    for (std::size_t r = 0; r < spec.restrictions.size(); ++r)
      if (spec.restrictions[r].kind == RestrictionKind::Sliding)
        grids.emplace_back(r, computeSlidingDistanceGrid(*proximity[r], model.frame, model.box, band));
    gridSeconds = clock.seconds();
  });
  overlapped.run_and_wait([&] {
    const Stopwatch clock;
    restricted.emplace(restrictNodes(model, spec, inputs, proximityPointers, &stats));
    restrictSeconds = clock.seconds();
  });
  overlapped.wait();
  run.recordSeconds("restrict", restrictSeconds);
  run.recordSeconds("distance_grids", gridSeconds);
  const BoundaryNodes& nodes = *restricted;

  nlohmann::json surfaces = nlohmann::json::array();
  for (std::size_t r = 0; r < spec.restrictions.size(); ++r) {
    const RestrictionSpec& restriction = spec.restrictions[r];
    const RestrictionCounts& c = stats.restrictions[r];
    const auto warnings = restrictionWarnings(restriction, c, *proximity[r]);
    for (const auto& warning : warnings) logWarning("{}", warning);
    nlohmann::json entry = {{"surface", restriction.surface},
                            {"kind", kindName(restriction.kind)},
                            {"placement", placementName(restriction.placement)},
                            {"triangles", inputs.restrictions[r].triangles.size()},
                            {"candidates", c.candidates},
                            {"claimed", c.claimed},
                            {"restricted", c.restricted},
                            {"largest_distance_mm", c.largestDistance},
                            {"warnings", warnings}};
    if (restriction.placement == RestrictionPlacement::External) {
      entry["max_angle_degrees"] = restriction.maxAngleDegrees;
      entry["outermost_tested"] = c.candidates;
      entry["box_hits"] = c.boxHits;
      entry["angle_rejections"] = c.angleRejections;
      entry["facing_along_normals"] = c.facingAlong;
      entry["zero_normals"] = c.zeroNormals;
    } else {
      entry["intersected_elements"] = c.intersectedElements;
      entry["behind"] = c.behind;
    }
    for (const auto& [index, grid] : grids)
      if (index == r)
        entry["distance_grid"] = {{"file", restriction.surface + ".sdf.vdb"},
                                  {"active_voxels", grid->activeVoxelCount()}};
    surfaces.push_back(entry);
  }
  nlohmann::json regions = nlohmann::json::array();
  for (std::size_t g = 0; g < spec.rigidRegions.size(); ++g) {
    const RigidRegionSpec& region = spec.rigidRegions[g];
    std::vector<std::string> warnings;
    if (stats.regions[g].held == 0) warnings.push_back(fmt::format("rigid region '{}' holds no node", region.name));
    for (const auto& warning : warnings) logWarning("{}", warning);
    regions.push_back({{"name", region.name},
                       {"shape", shapeName(region.shape)},
                       {"claimed", stats.regions[g].claimed},
                       {"held", stats.regions[g].held},
                       {"warnings", warnings}});
  }

  nlohmann::json anchors = nlohmann::json::array();
  for (std::size_t a = 0; a < spec.elasticAnchors.size(); ++a) {
    const ElasticAnchorSpec& anchor = spec.elasticAnchors[a];
    const AnchorCounts& c = stats.anchors[a];
    std::vector<std::string> warnings;
    if (c.nodes == 0)
      warnings.push_back(
          fmt::format("elastic anchor '{}' holds no node: no exposed element face has all its corners "
                      "in its region",
                      anchor.region.name));
    for (const auto& warning : warnings) logWarning("{}", warning);
    anchors.push_back({{"name", anchor.region.name},
                       {"shape", shapeName(anchor.region.shape)},
                       {"stiffness_mpa_per_mm", anchor.stiffness},
                       {"nodes", c.nodes},
                       {"area_mm2", c.area},
                       {"total_stiffness_n_per_mm", c.stiffness},
                       {"warnings", warnings}});
  }

  writeBoundaryNodes(run.output("boundary.h5"), model, spec, nodes, run.provenance());
  for (const auto& [index, grid] : grids)
    writeSlidingDistanceGrid(run.output(spec.restrictions[index].surface + ".sdf.vdb"), *grid, run.key(), band);
  run.finish({{"surfaces", surfaces},
              {"rigid_regions", regions},
              {"elastic_anchors", anchors},
              {"distance_band_mm", band},
              {"counts",
               {{"nodes", model.nodeIndex.size()},
                {"owned_nodes", stats.ownedNodes},
                {"outermost_nodes", stats.outermostNodes},
                {"free", stats.freeNodes},
                {"rigid", stats.rigidNodes},
                {"sliding", stats.slidingNodes}}}});
  for (std::size_t r = 0; r < spec.restrictions.size(); ++r)
    logInfo("surface '{}' ({} {}): {} nodes restricted", spec.restrictions[r].surface,
            kindName(spec.restrictions[r].kind), placementName(spec.restrictions[r].placement),
            stats.restrictions[r].restricted);
  for (std::size_t g = 0; g < spec.rigidRegions.size(); ++g)
    logInfo("rigid region '{}': {} nodes", spec.rigidRegions[g].name, stats.regions[g].held);
  for (std::size_t a = 0; a < spec.elasticAnchors.size(); ++a)
    logInfo("elastic anchor '{}': {} nodes, {:.4g} mm² of faces, {:.4g} N/mm in all",
            spec.elasticAnchors[a].region.name, stats.anchors[a].nodes, stats.anchors[a].area,
            stats.anchors[a].stiffness);
  logInfo("{} owned nodes: {} free, {} rigid, {} sliding, in {:.3f} s; peak memory {:.0f} MB; wrote {}",
          stats.ownedNodes, stats.freeNodes, stats.rigidNodes, stats.slidingNodes, run.seconds(),
          peakResidentBytes() / 1e6, run.folder().string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::StageOptions options;
  CLI::App app{
      "Rigid, sliding and anchored nodes from the restricting surfaces, rigid regions and elastic anchors\n"
      "of model.yaml's boundary: section (paper section 4.4). Reads elements.h5 of hexflesh-voxelise; writes "
      "boundary.h5, one\n"
      "<surface>.sdf.vdb per sliding surface and boundary.report.json."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-boundary", [&] { return hexflesh::runBoundary(options); });
}
