#include "hexflesh/assemble/ModelPart.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SolverData.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr std::size_t kRunColumns = 6;  // first, rows, part first, fibres, muscle pairs, anchors

/// Appends row `row` of the part, global id `id`, to `runs`: a new run where the id does not follow
/// the last run's.
void extendRuns(std::vector<PartRun>& runs, std::int64_t id, std::int64_t row) {
  if (runs.empty() || runs.back().first + runs.back().rows != id) runs.push_back({id, 0, row});
  ++runs.back().rows;
}

std::vector<std::int64_t> flatRuns(const std::vector<PartRun>& runs) {
  std::vector<std::int64_t> flat;
  for (const PartRun& r : runs)
    for (const std::int64_t v : {r.first, r.rows, r.partFirst, r.fibres, r.musclePairs, r.anchors}) flat.push_back(v);
  return flat;
}

}  // namespace

ModelPart extractModelPart(const AssembledModel& chunk, const VoxelModel& voxels, const TileNumbering& numbering) {
  const solver::SolverModel& c = chunk.solver;
  const std::vector<std::int32_t> elementId = numbering.elementIds(voxels);
  const std::vector<std::int32_t> nodeId = numbering.nodeIds(voxels);
  const TileBox nodeTiles = ownedNodeTiles(voxels.frame, voxels.owned);
  const bool muscles = !c.muscles.empty();

  ModelPart part;
  part.modelElements = numbering.elementCount();
  part.modelNodes = numbering.nodeCount();
  AssembledModel& p = part.rows;
  solver::SolverModel& s = p.solver;
  s.frame = c.frame;
  s.muscles = c.muscles;
  s.rigidGroupNames = c.rigidGroupNames;
  s.loadGroupNames = c.loadGroupNames;
  p.materialNames = chunk.materialNames;
  p.materialMu = chunk.materialMu;
  p.materialKappa = chunk.materialKappa;
  p.materialDensity = chunk.materialDensity;
  p.layerNames = chunk.layerNames;
  p.layerMaterial = chunk.layerMaterial;
  p.restrictionNames = chunk.restrictionNames;
  p.keys = chunk.keys;

  // Elements, in the chunk's order, which is the joined model's order restricted to the chunk.
  const std::size_t m = chunk.materialNames.size();
  std::vector<std::int32_t> runOfElement(elementId.size(), -1);
  for (std::size_t e = 0; e < elementId.size(); ++e) {
    if (elementId[e] < 0) continue;
    std::array<std::int32_t, 8> corners{};
    for (int k = 0; k < 8; ++k) {
      corners[std::size_t(k)] = nodeId[std::size_t(c.elementNodes[e][std::size_t(k)])];
      if (corners[std::size_t(k)] < 0)
        throw Error(fmt::format("element {} (global {}): corner {} has no global node id", e, elementId[e], k));
    }
    extendRuns(part.elementRuns, elementId[e], std::int64_t(s.elementNodes.size()));
    runOfElement[e] = std::int32_t(part.elementRuns.size() - 1);
    s.elementNodes.push_back(corners);
    s.mu.push_back(c.mu[e]);
    s.kappa.push_back(c.kappa[e]);
    s.density.push_back(c.density[e]);
    p.materialWeights.insert(p.materialWeights.end(), chunk.materialWeights.begin() + std::ptrdiff_t(e * m),
                             chunk.materialWeights.begin() + std::ptrdiff_t((e + 1) * m));
    p.dominantMaterial.push_back(chunk.dominantMaterial[e]);
    p.epidermisType.push_back(chunk.epidermisType[e]);
    if (muscles) {
      p.dominantMuscle.push_back(chunk.dominantMuscle[e]);
      p.muscleShare.push_back(chunk.muscleShare[e]);
      for (int a = 0; a < 3; ++a) p.fibreDirection.push_back(chunk.fibreDirection[e * 3 + std::size_t(a)]);
    }
  }
  for (solver::ElementFibre fibre : c.fibres) {
    const std::size_t e = std::size_t(fibre.element);
    if (elementId[e] < 0) continue;
    fibre.element = elementId[e];
    s.fibres.push_back(fibre);
    ++part.elementRuns[std::size_t(runOfElement[e])].fibres;
  }
  for (solver::ElementFibre pair : chunk.musclePairs) {
    const std::size_t e = std::size_t(pair.element);
    if (elementId[e] < 0) continue;
    pair.element = elementId[e];
    p.musclePairs.push_back(pair);
    ++part.elementRuns[std::size_t(runOfElement[e])].musclePairs;
  }
  p.fibresWithoutDirection = std::int64_t(p.musclePairs.size() - s.fibres.size());
  const double length = solver::characteristicLength(c.frame.voxelSize);
  part.elementStep = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < s.mu.size(); ++e)
    part.elementStep =
        std::min(part.elementStep, length / solver::dilatationalWaveSpeed(s.mu[e], s.kappa[e], s.density[e]));
  const std::vector<double> mass =
      c.elasticAnchorStiffness.empty() ? std::vector<double>{} : solver::lumpedNodeMasses(c);

  // Nodes of the owned node tiles.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  part.slidingBounds.assign(c.slidingSurfaces.size(), {nan, nan, nan, nan, nan, nan});
  for (std::size_t n = 0; n < nodeId.size(); ++n) {
    const auto& v = c.nodeIjk[n];
    if (!nodeTiles.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) continue;
    extendRuns(part.nodeRuns, nodeId[n], std::int64_t(s.nodeIjk.size()));
    s.nodeIjk.push_back(v);
    // The whole model's defaults where the chunk has no array (solver::validateModel fills them there).
    s.nodeKind.push_back(c.nodeKind.empty() ? solver::NodeKindCode::Free : c.nodeKind[n]);
    s.rigidGroup.push_back(c.rigidGroup.empty() ? -1 : c.rigidGroup[n]);
    s.loadGroup.push_back(c.loadGroup.empty() ? -1 : c.loadGroup[n]);
    s.slidingSurface.push_back(c.slidingSurface.empty() ? -1 : c.slidingSurface[n]);
    s.slidingDistance.push_back(c.slidingDistance.empty() ? 0.0 : c.slidingDistance[n]);
    if (!c.slidingSurface.empty()) {
      if (c.slidingSurface[n] >= 0) {
        std::array<double, 6>& b = part.slidingBounds[std::size_t(c.slidingSurface[n])];
        const std::array<double, 3> position = c.nodePosition(n);
        for (int a = 0; a < 3; ++a) {
          // fmin/fmax take the number over the NaN of a first node.
          b[std::size_t(a)] = std::fmin(b[std::size_t(a)], position[std::size_t(a)]);
          b[std::size_t(a) + 3] = std::fmax(b[std::size_t(a) + 3], position[std::size_t(a)]);
        }
      }
    }
    p.nodeRestriction.push_back(chunk.nodeRestriction[n]);
    part.rigidNodes += s.nodeKind.back() == solver::NodeKindCode::Rigid;
    part.slidingNodes += s.nodeKind.back() == solver::NodeKindCode::Sliding;
    if (!mass.empty() && s.nodeKind.back() != solver::NodeKindCode::Rigid)
      part.largestAnchorRate = std::max(part.largestAnchorRate, c.elasticAnchorStiffness[n] / mass[n]);
    if (!c.elasticAnchorStiffness.empty() && c.elasticAnchorStiffness[n] > 0) {
      part.anchorNode.push_back(nodeId[n]);
      part.anchorStiffness.push_back(c.elasticAnchorStiffness[n]);
      ++part.nodeRuns.back().anchors;
    }
  }
  return part;
}

void writeModelPart(const std::filesystem::path& path, const ModelPart& part, const Provenance& provenance,
                    const std::string& parametersJson) {
  TableFile file(path, TableFile::Mode::Create);
  solver::writeModel(file, part.rows.solver);
  writeModelProvenance(file, part.rows.keys, provenance, parametersJson);
  writeDisplayData(file, part.rows);
  file.setAttribute("/", "format", std::string(kModelPartFormat));
  // Anchored nodes by their global ids, which writeModel (ids by position) cannot give.
  if (!part.anchorNode.empty()) {
    const bool compress = part.anchorNode.size() > 4096;
    file.write("elasticAnchors/node", part.anchorNode, {part.anchorNode.size()}, compress);
    file.write("elasticAnchors/stiffness", part.anchorStiffness, {part.anchorStiffness.size()}, compress);
  }
  file.write("part/element_runs", flatRuns(part.elementRuns), {part.elementRuns.size(), kRunColumns});
  file.write("part/node_runs", flatRuns(part.nodeRuns), {part.nodeRuns.size(), kRunColumns});
  std::vector<double> bounds;
  for (const auto& b : part.slidingBounds) bounds.insert(bounds.end(), b.begin(), b.end());
  file.write("part/sliding_bounds", bounds, {part.slidingBounds.size(), 6});
  file.setAttribute("part", "model_elements", part.modelElements);
  file.setAttribute("part", "model_nodes", part.modelNodes);
  file.setAttribute("part", "fibres_without_direction", part.rows.fibresWithoutDirection);
  file.setAttribute("part", "rigid_nodes", part.rigidNodes);
  file.setAttribute("part", "sliding_nodes", part.slidingNodes);
  file.setAttribute("part", "element_step_ms", part.elementStep);
  file.setAttribute("part", "largest_anchor_rate", part.largestAnchorRate);
  file.close();
}

ModelPartIndex readModelPartIndex(const TableFile& file) {
  const std::string source = file.path().string();
  if (!file.hasAttribute("/", "format") || file.stringAttribute("/", "format") != kModelPartFormat)
    throw Error(fmt::format("{}: not a model part (root attribute 'format' is not '{}')", source, kModelPartFormat));
  const auto readRuns = [&](const char* name, std::int64_t& partRows) {
    std::vector<std::uint64_t> shape;
    const std::vector<std::int64_t> flat = file.read<std::int64_t>(name, &shape);
    if (shape.size() != 2 || shape[1] != kRunColumns)
      throw Error(fmt::format("{}: '{}' should have {} columns", source, name, kRunColumns));
    std::vector<PartRun> runs;
    partRows = 0;
    for (std::size_t r = 0; r < shape[0]; ++r) {
      const std::int64_t* v = &flat[r * kRunColumns];
      const PartRun run{v[0], v[1], v[2], v[3], v[4], v[5]};
      if (run.first < 0 || run.rows <= 0 || run.partFirst != partRows || run.fibres < 0 || run.musclePairs < 0 ||
          run.anchors < 0)
        throw Error(fmt::format("{}: '{}' row {} is not a run that follows the one before", source, name, r));
      partRows += run.rows;
      runs.push_back(run);
    }
    return runs;
  };
  ModelPartIndex index;
  index.elementRuns = readRuns("part/element_runs", index.partElements);
  index.nodeRuns = readRuns("part/node_runs", index.partNodes);
  std::vector<std::uint64_t> shape;
  const std::vector<double> bounds = file.read<double>("part/sliding_bounds", &shape);
  if (shape.size() != 2 || shape[1] != 6)
    throw Error(fmt::format("{}: 'part/sliding_bounds' should have 6 columns", source));
  for (std::size_t s = 0; s < shape[0]; ++s) {
    std::array<double, 6> b{};
    for (std::size_t a = 0; a < 6; ++a) b[a] = bounds[s * 6 + a];
    index.slidingBounds.push_back(b);
  }
  index.modelElements = file.intAttribute("part", "model_elements").at(0);
  index.modelNodes = file.intAttribute("part", "model_nodes").at(0);
  index.fibresWithoutDirection = file.intAttribute("part", "fibres_without_direction").at(0);
  index.rigidNodes = file.intAttribute("part", "rigid_nodes").at(0);
  index.slidingNodes = file.intAttribute("part", "sliding_nodes").at(0);
  index.elementStep = file.doubleAttribute("part", "element_step_ms").at(0);
  index.largestAnchorRate = file.doubleAttribute("part", "largest_anchor_rate").at(0);
  if (!(index.elementStep > 0) || !(index.largestAnchorRate >= 0))
    throw Error(
        fmt::format("{}: part attributes element_step_ms {} and largest_anchor_rate {} are not a step and a rate",
                    source, index.elementStep, index.largestAnchorRate));
  return index;
}

}  // namespace hexflesh
