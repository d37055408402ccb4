#include "hexflesh/inputs/BoundaryInputs.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/scene/MeshDefects.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {
namespace {

const BoundarySpec& boundaryOf(const ModelDescription& model) {
  if (!model.boundary) throw Error(model.file.string() + ": no boundary: section (docs/model-format.md)");
  return *model.boundary;
}

}  // namespace

BoundaryInputs loadBoundaryInputs(const ModelDescription& model) {
  const BoundarySpec& spec = boundaryOf(model);
  BoundaryInputs inputs;
  inputs.restrictions.resize(spec.restrictions.size());
  inputs.regions.resize(spec.rigidRegions.size());
  inputs.regionByWinding.assign(spec.rigidRegions.size(), false);
  std::vector<std::uint8_t> byWinding(spec.rigidRegions.size(), 0);
  const std::size_t restrictions = spec.restrictions.size();
  tbb::parallel_for(std::size_t{0}, restrictions + spec.rigidRegions.size(), [&](std::size_t n) {
    if (n < restrictions) {
      const std::string& name = spec.restrictions[n].surface;
      inputs.restrictions[n] = loadSurfaceMesh(model.surface(name).file, name);
      return;
    }
    const RigidRegionSpec& region = spec.rigidRegions[n - restrictions];
    if (region.shape != RigidRegionSpec::Shape::InsideSurface) return;
    SurfaceMesh& mesh = inputs.regions[n - restrictions];
    mesh = loadSurfaceMesh(model.surface(region.surface).file, region.surface);
    if (region.inside == InsideTest::Winding) {
      byWinding[n - restrictions] = 1;
    } else if (region.inside == InsideTest::Parity) {
      const MeshTopology topology = analyseTopology(mesh);
      if (!topology.closed())
        throw Error(
            fmt::format("{}: rigid region '{}' asks for inside: parity, but its surface '{}' is not closed ({} "
                        "boundary edges in {} holes, {} non-manifold edges); use inside: winding (or auto)",
                        mesh.file.string(), region.name, region.surface, topology.boundaryEdges, topology.holes,
                        topology.nonManifoldEdges));
    } else {
      byWinding[n - restrictions] = !findMeshDefects(mesh).clean();
    }
  });
  for (std::size_t g = 0; g < byWinding.size(); ++g) inputs.regionByWinding[g] = byWinding[g] != 0;
  return inputs;
}

std::string hashBoundaryInputs(const ModelDescription& model, const ChunkSpec& chunk) {
  const BoundarySpec& spec = boundaryOf(model);
  Hasher hasher;
  hasher.text("boundary").text(kVersion).text(hashVoxeliseInputs(model, chunk));
  for (const auto& r : spec.restrictions)
    hasher.text(r.surface)
        .number(std::int64_t(r.kind))
        .number(std::int64_t(r.placement))
        .number(r.maxAngleDegrees)
        .text(hashInputFile(model.surface(r.surface).file));
  for (const auto& g : spec.rigidRegions) {
    hasher.text(g.name).number(std::int64_t(g.shape));
    for (int a = 0; a < 3; ++a) hasher.number(g.boxMin[a]).number(g.boxMax[a]);
    hasher.text(g.surface);
    if (g.inside != InsideTest::Auto) hasher.text("inside").text(insideTestName(g.inside));
    if (g.shape == RigidRegionSpec::Shape::InsideSurface) hasher.text(hashInputFile(model.surface(g.surface).file));
  }
  // Only a model with anchors hashes them, so that the keys of models without them stay as they were.
  for (const auto& anchor : spec.elasticAnchors) {
    hasher.text("elastic_anchor").text(anchor.region.name).number(std::int64_t(anchor.region.shape));
    for (int a = 0; a < 3; ++a) hasher.number(anchor.region.boxMin[a]).number(anchor.region.boxMax[a]);
    hasher.number(anchor.stiffness);
  }
  return hasher.hex();
}

}  // namespace hexflesh
