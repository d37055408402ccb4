#include "hexflesh/assemble/AssembleModel.h"

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/assemble/ReadSlidingField.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/inputs/BindInputs.h"
#include "hexflesh/inputs/BoundaryInputs.h"
#include "hexflesh/inputs/LayersInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/solver/SlidingFieldTable.h"
#include "hexflesh/tables/BindingTable.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/tables/FibresTable.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh {
namespace {

bool hasMuscles(const ModelDescription& description) {
  return std::any_of(description.volumes.begin(), description.volumes.end(),
                     [](const VolumeSpec& volume) { return volume.muscle.has_value(); });
}

/// Without a `layers:` section every element's materials are its volumes' materials, weighted by the
/// volume weights of elements.h5 and blended linearly, as the layers stage blends.
void blendVolumeMaterials(const ModelDescription& description, const VoxelModel& voxels, AssembledModel& model) {
  const std::size_t m = description.materials.size(), volumes = voxels.volumeCount();
  for (const Material& material : description.materials) {
    model.materialNames.push_back(material.name);
    model.materialMu.push_back(material.shearModulus());
    model.materialKappa.push_back(material.bulkModulus());
    model.materialDensity.push_back(material.density);
  }
  std::vector<std::size_t> column(volumes);
  for (std::size_t v = 0; v < volumes; ++v) {
    const std::string& name = description.volumes.at(v).material;
    column[v] = std::size_t(&description.material(name) - description.materials.data());
  }
  const std::size_t count = voxels.elements.voxel.size();
  model.materialWeights.assign(count * m, 0.0);
  model.solver.mu.resize(count);
  model.solver.kappa.resize(count);
  model.solver.density.resize(count);
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t e) {
    const double* w = &voxels.voxels.volumeWeights[std::size_t(voxels.elements.voxel[e]) * volumes];
    double* row = &model.materialWeights[e * m];
    for (std::size_t v = 0; v < volumes; ++v) row[column[v]] += w[v];
    double mu = 0, kappa = 0, density = 0;
    for (std::size_t c = 0; c < m; ++c) {
      mu += row[c] * model.materialMu[c];
      kappa += row[c] * model.materialKappa[c];
      density += row[c] * model.materialDensity[c];
    }
    model.solver.mu[e] = mu;
    model.solver.kappa[e] = kappa;
    model.solver.density[e] = density;
  });
  model.epidermisType.assign(count, 0);
}

void takeLayerMaterials(MaterialsTable table, AssembledModel& model) {
  model.materialNames = std::move(table.materialNames);
  model.materialMu = std::move(table.materialShearModulus);
  model.materialKappa = std::move(table.materialBulkModulus);
  model.materialDensity = std::move(table.materialDensity);
  model.materialWeights = std::move(table.elements.weights);
  model.layerNames = std::move(table.layerNames);
  model.layerMaterial = std::move(table.layerMaterial);
  model.epidermisType.clear();
  for (const EpidermisType type : table.elements.epidermisType) model.epidermisType.push_back(std::uint8_t(type));
  model.solver.mu = std::move(table.elements.shearModulus);
  model.solver.kappa = std::move(table.elements.bulkModulus);
  model.solver.density = std::move(table.elements.density);
}

void takeFibres(const FibresTable& table, std::size_t elements, AssembledModel& model) {
  const std::size_t u = table.muscles.size();
  model.fibreDirection.assign(elements * 3, 0.0f);
  std::vector<solver::ElementFibre>& fibres = model.solver.fibres;
  for (std::size_t m = 0; m < u; ++m) {
    const MuscleFibres& muscle = table.muscles[m].fibres;
    model.solver.muscles.push_back({table.muscles[m].muscle.name, table.muscles[m].muscle.maxActiveStress});
    for (std::size_t k = 0; k < muscle.element.size(); ++k) {
      const std::size_t e = std::size_t(muscle.element[k]);
      model.musclePairs.push_back({std::int32_t(e), std::int32_t(m), muscle.weight[k], {}});
      // A pair without a direction (fibres.h5 source 2) can pull along nothing: it stays passive.
      if (muscle.source[k] == FibreSource::None) {
        ++model.fibresWithoutDirection;
        continue;
      }
      const Eigen::Vector3d& d = muscle.direction[k];
      fibres.push_back({std::int32_t(e), std::int32_t(m), muscle.weight[k], {d.x(), d.y(), d.z()}});
    }
  }
  std::stable_sort(fibres.begin(), fibres.end(),
                   [](const solver::ElementFibre& a, const solver::ElementFibre& b) { return a.element < b.element; });
  std::stable_sort(model.musclePairs.begin(), model.musclePairs.end(),
                   [](const solver::ElementFibre& a, const solver::ElementFibre& b) { return a.element < b.element; });
  // The display's dominant muscle and direction are those of the heaviest muscle (the heaviest with a
  // direction); pairs are in element order, muscles ascending within an element, so the first of
  // equal weights wins.
  model.dominantMuscle.assign(elements, -1);
  model.muscleShare.assign(elements, 0.0f);
  std::vector<double> heaviest(elements, -1.0);
  for (const solver::ElementFibre& pair : model.musclePairs) {
    const std::size_t e = std::size_t(pair.element);
    model.muscleShare[e] += float(pair.weight);
    if (pair.weight > heaviest[e]) {
      heaviest[e] = pair.weight;
      model.dominantMuscle[e] = pair.muscle;
    }
  }
  std::fill(heaviest.begin(), heaviest.end(), -1.0);
  for (const solver::ElementFibre& fibre : fibres) {
    const std::size_t e = std::size_t(fibre.element);
    if (fibre.weight > heaviest[e]) {
      heaviest[e] = fibre.weight;
      for (int a = 0; a < 3; ++a) model.fibreDirection[e * 3 + a] = float(fibre.direction[a]);
    }
  }
}

void takeBoundary(const std::filesystem::path& folder, const BoundaryTable& table, const AssembleOptions& options,
                  const std::vector<std::int32_t>* chunkSliding, AssembledModel& model) {
  solver::SolverModel& s = model.solver;
  const std::size_t nodes = s.nodeCount();
  s.rigidGroupNames = table.rigidRegionNames;
  model.restrictionNames = table.restrictionNames;
  model.nodeRestriction = table.nodes.restriction;
  std::vector<std::int64_t> slidingCount(table.restrictionNames.size(), 0);
  for (std::size_t n = 0; n < nodes; ++n)
    if (table.nodes.kind[n] == NodeKind::Sliding) ++slidingCount[std::size_t(table.nodes.restriction[n])];
  // A chunk's part numbers the surfaces as the whole model does, by every chunk's nodes.
  const std::vector<std::int32_t> slidingIndex = chunkSliding ? *chunkSliding : slidingSurfaceIndices(slidingCount);
  if (slidingIndex.size() != slidingCount.size())
    throw Error(fmt::format("{}: {} restricting surfaces, the chunks' counts {}", (folder / "boundary.h5").string(),
                            slidingCount.size(), slidingIndex.size()));
  std::vector<std::vector<std::array<double, 3>>> slidingPoints(std::size_t(
      std::count_if(slidingIndex.begin(), slidingIndex.end(), [](std::int32_t index) { return index >= 0; })));
  std::vector<std::string> slidingNames(slidingPoints.size());
  for (std::size_t r = 0; r < slidingIndex.size(); ++r)
    if (slidingIndex[r] >= 0) slidingNames[std::size_t(slidingIndex[r])] = table.restrictionNames[r];
  s.nodeKind.resize(nodes);
  s.rigidGroup.assign(nodes, -1);
  s.slidingSurface.assign(nodes, -1);
  s.slidingDistance.assign(nodes, 0.0);
  for (std::size_t n = 0; n < nodes; ++n) {
    s.nodeKind[n] = static_cast<solver::NodeKindCode>(table.nodes.kind[n]);
    if (table.nodes.kind[n] == NodeKind::Rigid) s.rigidGroup[n] = table.nodes.rigidRegion[n];
    if (table.nodes.kind[n] == NodeKind::Sliding) {
      const std::int32_t surface = slidingIndex[std::size_t(table.nodes.restriction[n])];
      if (surface < 0)
        throw Error(fmt::format("{}: node {} slides on '{}', which the chunks' boundary.h5 count no sliding node on",
                                (folder / "boundary.h5").string(), n,
                                table.restrictionNames[std::size_t(table.nodes.restriction[n])]));
      s.slidingSurface[n] = surface;
      s.slidingDistance[n] = table.nodes.signedDistance[n];
      slidingPoints[std::size_t(surface)].push_back(model.nodePosition[n]);
    }
  }
  if (!table.anchorNames.empty()) s.elasticAnchorStiffness = table.nodes.anchorStiffness;
  const auto& size = s.frame.voxelSize;
  const double edge = std::min({size[0], size[1], size[2]});
  for (std::size_t i = 0; i < slidingPoints.size(); ++i) {
    if (slidingPoints[i].empty()) {
      // Only a chunk's part meets a surface none of its nodes slide on; it needs no field of it.
      s.slidingSurfaces.push_back({});
      s.slidingSurfaces.back().name = slidingNames[i];
      continue;
    }
    s.slidingSurfaces.push_back(readSlidingField(folder / (slidingNames[i] + ".sdf.vdb"), model.keys.boundary,
                                                 slidingNames[i], slidingPoints[i], options.slidingMargin * edge));
  }
  // Each sliding node keeps the distance the solver's interpolated field gives at its rest position,
  // not the exact one of boundary.h5: where the field's interpolation errs (near a curved surface's
  // kinks, by up to a fifth of a millimetre on the face-scale skull) the exact value would make the
  // first step pull the node onto another level set, which tears the thin elements around it.
  std::vector<solver::SlidingFieldTable> tables;
  for (const solver::SlidingSurfaceField& field : s.slidingSurfaces)
    tables.push_back(field.brickOrigin.empty() ? solver::SlidingFieldTable{} : buildSlidingFieldTable(field));
  for (std::size_t n = 0; n < nodes; ++n)
    if (s.slidingSurface[n] >= 0) {
      const std::size_t surface = std::size_t(s.slidingSurface[n]);
      s.slidingDistance[n] = restDistance(s.slidingSurfaces[surface], tables[surface], model.nodePosition[n]);
    }
}

void takeBindings(const ModelDescription& description, const std::filesystem::path& folder, AssembledModel& model) {
  model.solver.boundSurfaces =
      readBoundSurfaces(description, folder, model.keys.bind, model.solver.frame, model.solver.elementCount());
}

}  // namespace

std::vector<solver::BoundSurface> readBoundSurfaces(const ModelDescription& description,
                                                    const std::filesystem::path& folder, const std::string& bindKey,
                                                    const GridFrame& frame, std::size_t elementCount) {
  const Binding binding = readCurrentBinding(folder, bindKey);
  const std::string file = (folder / "binding.h5").string();
  const auto& f = binding.frame;
  if (f.origin != frame.origin || f.voxelSize != frame.voxelSize || f.voxels != frame.voxels)
    throw Error(fmt::format("{}: its grid frame differs from elements.h5's; run hexflesh-bind again", file));
  std::vector<std::string> names;
  for (const BoundSurface& surface : binding.surfaces) names.push_back(surface.mesh.name);
  if (names != description.visualSurfaces)
    throw Error(
        fmt::format("{}: binds the surfaces [{}], but model.yaml's visual_surfaces are [{}]; run hexflesh-bind "
                    "again",
                    file, fmt::format("{}", fmt::join(names, ", ")),
                    fmt::format("{}", fmt::join(description.visualSurfaces, ", "))));
  const std::int32_t elements = std::int32_t(elementCount);
  std::vector<solver::BoundSurface> surfaces;
  for (const BoundSurface& surface : binding.surfaces) {
    for (std::size_t v = 0; v < surface.element.size(); ++v)
      if (surface.element[v] < 0 || surface.element[v] >= elements)
        throw Error(fmt::format("{}: surface '{}' binds vertex {} to element {}, but the model has {} elements", file,
                                surface.mesh.name, v, surface.element[v], elements));
    if (!surface.blend.empty()) {
      const std::string problem = elementBlendProblem(surface.blend, surface.element.size(), std::size_t(elements));
      if (!problem.empty())
        throw Error(fmt::format("{}: surface '{}': {}; run hexflesh-bind again", file, surface.mesh.name, problem));
    }
    surfaces.push_back({surface.mesh.name, surface.element, surface.weights, surface.mesh.triangles, surface.blend});
  }
  return surfaces;
}

void AssembleOptions::check() const {
  if (!(fibresTolerance > 0)) throw Error(fmt::format("--fibres-tolerance must be > 0 (mm), not {}", fibresTolerance));
  if (!(slidingMargin >= 1 && slidingMargin <= 4))
    throw Error(fmt::format("--sliding-margin must be in [1, 4] voxel edges, not {}", slidingMargin));
  for (double g : gravity)
    if (!std::isfinite(g)) throw Error("--gravity must be finite");
}

StageKeys currentStageKeys(const ModelDescription& description, const AssembleOptions& options,
                           const ChunkSpec& chunk) {
  StageKeys keys;
  keys.voxelise = hashVoxeliseInputs(description, chunk);
  if (description.layers) keys.layers = hashLayersInputs(description, chunk);
  if (hasMuscles(description)) keys.fibres = hashFibresInputs(description, chunk, options.fibresTolerance);
  if (description.boundary) keys.boundary = hashBoundaryInputs(description, chunk);
  keys.bind = hashBindInputs(description);
  return keys;
}

std::vector<std::int32_t> slidingSurfaceIndices(const std::vector<std::int64_t>& slidingNodes) {
  std::vector<std::int32_t> index(slidingNodes.size(), -1);
  std::int32_t next = 0;
  for (std::size_t r = 0; r < slidingNodes.size(); ++r)
    if (slidingNodes[r] > 0) index[r] = next++;
  return index;
}

namespace {

/// assembleModel and assembleChunkModel: `chunkSliding` is null for the whole model.
AssembledModel buildModel(const ModelDescription& description, const std::filesystem::path& folder,
                          const AssembleOptions& options, const StageKeys& keys, VoxelModel voxels,
                          const std::vector<std::int32_t>* chunkSliding) {
  AssembledModel model;
  model.keys = keys;
  if (voxels.elements.voxel.empty())
    throw Error(fmt::format("{}: has no elements; nothing to assemble", (folder / "elements.h5").string()));
  solver::SolverModel& s = model.solver;
  s.frame = voxels.frame;
  s.nodeIjk = voxels.nodeIndex;  // copied: the boundary table is checked against elements.h5's nodes below
  s.elementNodes = std::move(voxels.elements.nodes);
  const std::size_t elements = voxels.elements.voxel.size(), nodes = voxels.nodeIndex.size();
  model.nodePosition.resize(nodes);
  for (std::size_t n = 0; n < nodes; ++n)
    for (int a = 0; a < 3; ++a) model.nodePosition[n][a] = s.frame.planeCoordinate(a, s.nodeIjk[n][a]);

  if (description.layers)
    takeLayerMaterials(readCurrentMaterials(folder, model.keys.layers, voxels), model);
  else
    blendVolumeMaterials(description, voxels, model);
  const std::size_t m = model.materialNames.size();
  model.dominantMaterial.resize(elements);
  for (std::size_t e = 0; e < elements; ++e) {
    const double* row = &model.materialWeights[e * m];
    model.dominantMaterial[e] = std::int32_t(std::max_element(row, row + m) - row);
  }

  if (hasMuscles(description)) takeFibres(readCurrentFibres(folder, model.keys.fibres, voxels), elements, model);
  if (model.fibresWithoutDirection > 0)
    logWarning("{} (element, muscle) pairs of fibres.h5 have no fibre direction (source 2); they stay passive",
               model.fibresWithoutDirection);

  if (description.boundary)
    takeBoundary(folder, readCurrentBoundary(folder, model.keys.boundary, voxels), options, chunkSliding, model);
  else
    model.nodeRestriction.assign(nodes, -1);
  if (chunkSliding) return model;  // the joined model is validated whole (joinModelParts)
  takeBindings(description, folder, model);
  solver::validateModel(s, (folder / "model.h5").string());
  return model;
}

}  // namespace

VoxelTables assembledVoxelTables(const ModelDescription& description) {
  // The voxels' volume weights only blend the materials of a model without layers.
  return description.layers ? VoxelTables::WithoutVolumeWeights : VoxelTables::All;
}

AssembledModel assembleModel(const ModelDescription& description, const std::filesystem::path& folder,
                             const AssembleOptions& options, const StageKeys& keys) {
  return buildModel(description, folder, options, keys,
                    readCurrentVoxelModel(folder, keys.voxelise, assembledVoxelTables(description)), nullptr);
}

AssembledModel assembleChunkModel(const ModelDescription& description, const std::filesystem::path& folder,
                                  const AssembleOptions& options, const StageKeys& keys, const VoxelModel& voxels,
                                  const std::vector<std::int32_t>& slidingSurfaceOfRestriction) {
  return buildModel(description, folder, options, keys, voxels, &slidingSurfaceOfRestriction);
}

void writeAssembledModel(const std::filesystem::path& path, const AssembledModel& model, const Provenance& provenance,
                         const std::string& parametersJson) {
  TableFile file(path, TableFile::Mode::Create);
  const solver::SolverModel& s = model.solver;
  solver::writeModel(file, s);
  writeModelProvenance(file, model.keys, provenance, parametersJson);
  writeDisplayData(file, model);
  file.close();
}

void writeModelProvenance(TableFile& file, const StageKeys& stageKeys, const Provenance& provenance,
                          const std::string& parametersJson) {
  writeProvenance(file, provenance);
  const std::pair<const char*, const std::string*> keys[] = {{"voxelise_input_hash", &stageKeys.voxelise},
                                                             {"layers_input_hash", &stageKeys.layers},
                                                             {"fibres_input_hash", &stageKeys.fibres},
                                                             {"boundary_input_hash", &stageKeys.boundary},
                                                             {"bind_input_hash", &stageKeys.bind}};
  for (const auto& [name, key] : keys) file.setAttribute("/", name, *key);
  file.setAttribute("/", "parameters", parametersJson);
}

void writeDisplayData(TableFile& file, const AssembledModel& model) {
  const solver::SolverModel& s = model.solver;

  // Display data: float32 (what a viewer draws needs no more), deflated, nothing the grid indices
  // already give (node positions), muscle weights as the sparse pairs they are.
  const std::uint64_t e = s.elementCount(), n = s.nodeCount(), m = model.materialNames.size();
  const bool compress = true;
  file.write("display/nodes/restriction", model.nodeRestriction, {n}, compress);
  file.writeStrings("display/restrictions/names", model.restrictionNames);
  file.writeStrings("display/materials/names", model.materialNames);
  file.write("display/materials/shear_modulus", model.materialMu, {m});
  file.write("display/materials/bulk_modulus", model.materialKappa, {m});
  file.write("display/materials/density", model.materialDensity, {m});
  file.writeStrings("display/layers/names", model.layerNames);
  file.write("display/layers/material", model.layerMaterial, {model.layerMaterial.size()});
  const std::vector<float> materialWeights(model.materialWeights.begin(), model.materialWeights.end());
  file.write("display/elements/material_weights", materialWeights, {e, m}, compress);
  file.write("display/elements/dominant_material", model.dominantMaterial, {e}, compress);
  file.write("display/elements/epidermis_type", model.epidermisType, {e}, compress);
  if (!s.muscles.empty()) {
    std::vector<std::int32_t> element, muscle;
    std::vector<float> weight;
    for (const solver::ElementFibre& pair : model.musclePairs) {
      element.push_back(pair.element);
      muscle.push_back(pair.muscle);
      weight.push_back(float(pair.weight));
    }
    const std::uint64_t pairs = model.musclePairs.size();
    file.write("display/muscles/element", element, {pairs}, compress);
    file.write("display/muscles/muscle", muscle, {pairs}, compress);
    file.write("display/muscles/weight", weight, {pairs}, compress);
    file.write("display/elements/dominant_muscle", model.dominantMuscle, {e}, compress);
    file.write("display/elements/muscle_weight", model.muscleShare, {e}, compress);
    file.write("display/elements/fibre_direction", model.fibreDirection, {e, 3}, compress);
  }
}

}  // namespace hexflesh
