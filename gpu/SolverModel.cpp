#include "hexflesh/solver/SolverModel.h"

#include <fmt/core.h>

#include <cmath>

#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SlidingFieldTable.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh::solver {
namespace {

constexpr const char* kFormatName = "hexflesh-model";
constexpr std::int64_t kFormatVersion = 4;

template <typename T, std::size_t K>
std::vector<std::array<T, K>> readRows(const TableFile& file, const std::string& name) {
  const std::vector<std::uint64_t> shape = file.shape(name);
  if (shape.size() != 2 || shape[1] != K)
    throw Error(fmt::format("{}: '{}' must have {} columns", file.path().string(), name, K));
  static_assert(sizeof(std::array<T, K>) == K * sizeof(T), "rows of K values lie back to back");
  std::vector<std::array<T, K>> rows(shape[0]);
  file.readInto(name, rows.empty() ? nullptr : rows.front().data(), rows.size() * K);
  return rows;
}

template <typename T, std::size_t K>
void writeRows(TableFile& file, const std::string& name, const std::vector<std::array<T, K>>& rows) {
  std::vector<T> flat;
  flat.reserve(rows.size() * K);
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  file.write(name, flat, {rows.size(), K}, rows.size() * K > 4096);
}

template <typename T>
std::vector<T> readColumn(const TableFile& file, const std::string& name, std::size_t expected) {
  std::vector<std::uint64_t> shape;
  std::vector<T> values = file.read<T>(name, &shape);
  if (shape.size() != 1 || values.size() != expected)
    throw Error(
        fmt::format("{}: '{}' must hold {} values, one per row of its table", file.path().string(), name, expected));
  return values;
}

template <typename T>
void writeColumn(TableFile& file, const std::string& name, const std::vector<T>& values) {
  file.write(name, values, {values.size()}, values.size() > 4096);
}

std::array<double, 3> threeDoubles(const std::vector<double>& values, const std::string& what) {
  if (values.size() != 3) throw Error(what + " must have 3 values");
  return {values[0], values[1], values[2]};
}

}  // namespace

void validateModel(SolverModel& model, const std::string& source) {
  auto fail = [&](const std::string& message) { throw Error(fmt::format("{}: {}", source, message)); };
  const std::size_t nodes = model.nodeCount(), elements = model.elementCount();
  if (elements == 0) fail("the model has no elements");
  for (int axis = 0; axis < 3; ++axis)
    if (!(model.frame.voxelSize[axis] > 0)) fail("voxelSize must be positive");
  if (model.nodeKind.empty()) model.nodeKind.assign(nodes, NodeKindCode::Free);
  if (model.rigidGroup.empty()) model.rigidGroup.assign(nodes, -1);
  if (model.loadGroup.empty()) model.loadGroup.assign(nodes, -1);
  if (model.slidingSurface.empty()) model.slidingSurface.assign(nodes, -1);
  if (model.slidingDistance.empty()) model.slidingDistance.assign(nodes, 0.0);
  auto requireSize = [&](std::size_t size, std::size_t expected, const char* field) {
    if (size != expected) fail(fmt::format("{} has {} rows, expected {}", field, size, expected));
  };
  requireSize(model.nodeKind.size(), nodes, "nodes/kind");
  requireSize(model.rigidGroup.size(), nodes, "nodes/rigidGroup");
  requireSize(model.loadGroup.size(), nodes, "nodes/loadGroup");
  requireSize(model.slidingSurface.size(), nodes, "nodes/slidingSurface");
  requireSize(model.slidingDistance.size(), nodes, "nodes/slidingDistance");
  if (!model.elasticAnchorStiffness.empty())
    requireSize(model.elasticAnchorStiffness.size(), nodes, "elastic anchors (per node)");
  if (!model.elementIjk.empty()) requireSize(model.elementIjk.size(), elements, "elements/ijk");
  requireSize(model.mu.size(), elements, "elements/mu");
  requireSize(model.kappa.size(), elements, "elements/kappa");
  requireSize(model.density.size(), elements, "elements/density");

  std::vector<char> used(nodes, 0);
  for (std::size_t e = 0; e < elements; ++e) {
    for (std::int32_t n : model.elementNodes[e]) {
      if (n < 0 || static_cast<std::size_t>(n) >= nodes)
        fail(fmt::format("elements/nodes row {} names node {}, but there are {} nodes", e, n, nodes));
      used[n] = 1;
    }
    if (!(model.mu[e] > 0) || !(model.kappa[e] > 0) || !(model.density[e] > 0) || !std::isfinite(model.mu[e]) ||
        !std::isfinite(model.kappa[e]) || !std::isfinite(model.density[e]))
      fail(fmt::format("element {} has mu {}, kappa {}, density {}: all must be positive and finite", e, model.mu[e],
                       model.kappa[e], model.density[e]));
  }
  for (std::size_t n = 0; n < nodes; ++n)
    if (!used[n]) fail(fmt::format("node {} belongs to no element", n));
  // The voxel of an element is the grid index of its corner 0, which model.h5 does not store twice.
  if (model.elementIjk.empty())
    for (const auto& corners : model.elementNodes) model.elementIjk.push_back(model.nodeIjk[std::size_t(corners[0])]);

  for (const Muscle& muscle : model.muscles)
    if (!(muscle.maxStress >= 0) || !std::isfinite(muscle.maxStress))
      fail(fmt::format("muscle '{}' has maximum stress {}", muscle.name, muscle.maxStress));
  std::int32_t lastElement = -1;
  for (std::size_t f = 0; f < model.fibres.size(); ++f) {
    const ElementFibre& fibre = model.fibres[f];
    if (fibre.element < 0 || static_cast<std::size_t>(fibre.element) >= elements)
      fail(fmt::format("fibres/element row {} names element {}", f, fibre.element));
    if (fibre.element < lastElement) fail("fibres must be sorted by element");
    lastElement = fibre.element;
    if (fibre.muscle < 0 || static_cast<std::size_t>(fibre.muscle) >= model.muscles.size())
      fail(fmt::format("fibres/muscle row {} names muscle {}, but there are {} muscles", f, fibre.muscle,
                       model.muscles.size()));
    const double length = std::sqrt(fibre.direction[0] * fibre.direction[0] + fibre.direction[1] * fibre.direction[1] +
                                    fibre.direction[2] * fibre.direction[2]);
    if (std::abs(length - 1.0) > 1e-3) fail(fmt::format("fibres/direction row {} has length {}, not 1", f, length));
    if (!(fibre.weight >= 0 && fibre.weight <= 1))
      fail(fmt::format("fibres/weight row {} is {}, outside [0, 1]", f, fibre.weight));
  }

  for (std::size_t n = 0; n < nodes; ++n) {
    const auto kind = model.nodeKind[n];
    if (kind != NodeKindCode::Free && kind != NodeKindCode::Rigid && kind != NodeKindCode::Sliding)
      fail(fmt::format("nodes/kind of node {} is {}, not 0 (free), 1 (rigid) or 2 (sliding)", n, int(kind)));
    const std::int32_t group = model.rigidGroup[n];
    if (group < -1 || group >= static_cast<std::int32_t>(model.rigidGroupNames.size()))
      fail(fmt::format("nodes/rigidGroup of node {} is {}, but there are {} rigid groups", n, group,
                       model.rigidGroupNames.size()));
    const std::int32_t load = model.loadGroup[n];
    if (load < -1 || load >= static_cast<std::int32_t>(model.loadGroupNames.size()))
      fail(fmt::format("nodes/loadGroup of node {} is {}, but there are {} load groups", n, load,
                       model.loadGroupNames.size()));
    if (load >= 0 && kind != NodeKindCode::Free) fail(fmt::format("node {} is in a load group but not free", n));
    const std::int32_t surface = model.slidingSurface[n];
    if (kind == NodeKindCode::Sliding) {
      if (surface < 0 || surface >= static_cast<std::int32_t>(model.slidingSurfaces.size()))
        fail(fmt::format("sliding node {} names surface {}, but there are {} sliding surfaces", n, surface,
                         model.slidingSurfaces.size()));
      if (!std::isfinite(model.slidingDistance[n]))
        fail(fmt::format("nodes/slidingDistance of node {} is not finite", n));
    }
    if (model.elasticAnchorStiffness.empty()) continue;
    const double stiffness = model.elasticAnchorStiffness[n];
    if (!(stiffness >= 0 && std::isfinite(stiffness)))
      fail(fmt::format("elasticAnchors/stiffness of node {} is {}: must be finite and positive", n, stiffness));
    if (stiffness > 0 && kind == NodeKindCode::Rigid) fail(fmt::format("node {} is rigid and elastically anchored", n));
  }
  for (const SlidingSurfaceField& field : model.slidingSurfaces) {
    const std::string problem = slidingFieldProblem(field);
    if (!problem.empty()) fail(fmt::format("sliding surface '{}' {}", field.name, problem));
  }
  for (const BoundSurface& surface : model.boundSurfaces) {
    if (surface.weights.size() != surface.element.size())
      fail(fmt::format("surface '{}' has {} weights for {} vertices", surface.name, surface.weights.size(),
                       surface.element.size()));
    for (std::int32_t e : surface.element)
      if (e < 0 || static_cast<std::size_t>(e) >= elements)
        fail(fmt::format("surface '{}' binds a vertex to element {}", surface.name, e));
    for (const auto& triangle : surface.triangles)
      for (std::int32_t v : triangle)
        if (v < 0 || static_cast<std::size_t>(v) >= surface.element.size())
          fail(fmt::format("surface '{}' has a triangle with vertex {}", surface.name, v));
    if (!surface.blend.empty()) {
      const std::string problem = elementBlendProblem(surface.blend, surface.element.size(), elements);
      if (!problem.empty()) fail(fmt::format("surface '{}': {}", surface.name, problem));
    }
  }
}

SolverModel readModel(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw Error(fmt::format("{}: no such file; hexflesh-assemble makes the model", path.string()));
  requireRecordedOutput(path, "assemble", /*requireManifest=*/false);
  const TableFile file(path, TableFile::Mode::Read);
  const std::string source = path.string();
  if (!file.hasAttribute("/", "format") || file.stringAttribute("/", "format") != kFormatName)
    throw Error(fmt::format("{}: not a hexflesh model (root attribute 'format' is not '{}')", source, kFormatName));
  const std::int64_t version = file.intAttribute("/", "formatVersion").at(0);
  if (version != kFormatVersion)
    throw Error(fmt::format("{}: model format version {}, this solver reads version {}; run hexflesh-assemble again",
                            source, version, kFormatVersion));
  // A model joined from chunks reads its rows from their parts (docs/assemble.md, "Chunks").
  if (const auto missing = file.missingVirtualSources(); !missing.empty())
    throw Error(
        fmt::format("{}: its rows lie in {}, which is missing ({} part(s) missing); keep the chunk folders "
                    "beside it, or run hexflesh-assemble --chunk K/N and --join N again",
                    source, missing.front(), missing.size()));
  SolverModel model;
  model.frame.origin = threeDoubles(file.doubleAttribute("/", "gridOrigin"), source + ": attribute gridOrigin");
  model.frame.voxelSize = threeDoubles(file.doubleAttribute("/", "voxelSize"), source + ": attribute voxelSize");
  const auto voxels = file.intAttribute("/", "voxels");
  if (voxels.size() != 3) throw Error(source + ": attribute voxels must have 3 values");
  for (int axis = 0; axis < 3; ++axis) model.frame.voxels[axis] = static_cast<std::int32_t>(voxels[axis]);
  if (file.hasAttribute("/", "samplesPerAxis"))
    model.frame.samplesPerAxis = static_cast<std::int32_t>(file.intAttribute("/", "samplesPerAxis").at(0));
  if (file.hasAttribute("/", "inputHash")) model.inputHash = file.stringAttribute("/", "inputHash");

  model.nodeIjk = readRows<std::int32_t, 3>(file, "nodes/ijk");
  const std::size_t nodes = model.nodeIjk.size();
  model.elementNodes = readRows<std::int32_t, 8>(file, "elements/nodes");
  const std::size_t elements = model.elementNodes.size();
  if (file.exists("elements/ijk")) model.elementIjk = readRows<std::int32_t, 3>(file, "elements/ijk");
  model.mu = readColumn<double>(file, "elements/mu", elements);
  model.kappa = readColumn<double>(file, "elements/kappa", elements);
  model.density = readColumn<double>(file, "elements/density", elements);

  if (file.exists("muscles/names")) {
    const auto names = file.readStrings("muscles/names");
    const auto stresses = readColumn<double>(file, "muscles/maxStress", names.size());
    for (std::size_t m = 0; m < names.size(); ++m) model.muscles.push_back({names[m], stresses[m]});
  }
  if (file.exists("fibres/element")) {
    const auto element = file.read<std::int32_t>("fibres/element");
    const auto muscle = readColumn<std::int32_t>(file, "fibres/muscle", element.size());
    const auto weight = readColumn<float>(file, "fibres/weight", element.size());
    const auto direction = readRows<float, 3>(file, "fibres/direction");
    if (direction.size() != element.size()) throw Error(source + ": fibres/direction must have one row per fibre");
    for (std::size_t f = 0; f < element.size(); ++f)
      model.fibres.push_back({element[f], muscle[f], weight[f], {direction[f][0], direction[f][1], direction[f][2]}});
  }

  if (file.exists("nodes/kind")) {
    for (std::uint8_t kind : readColumn<std::uint8_t>(file, "nodes/kind", nodes))
      model.nodeKind.push_back(static_cast<NodeKindCode>(kind));
  }
  if (file.exists("nodes/rigidGroup")) model.rigidGroup = readColumn<std::int32_t>(file, "nodes/rigidGroup", nodes);
  if (file.exists("rigidGroups/names")) model.rigidGroupNames = file.readStrings("rigidGroups/names");
  if (file.exists("nodes/loadGroup")) model.loadGroup = readColumn<std::int32_t>(file, "nodes/loadGroup", nodes);
  if (file.exists("loadGroups/names")) model.loadGroupNames = file.readStrings("loadGroups/names");
  if (file.exists("nodes/slidingSurface")) {
    model.slidingSurface = readColumn<std::int32_t>(file, "nodes/slidingSurface", nodes);
    model.slidingDistance = readColumn<double>(file, "nodes/slidingDistance", nodes);
  }
  if (file.exists("elasticAnchors/node")) {
    const auto node = file.read<std::int32_t>("elasticAnchors/node");
    const auto stiffness = readColumn<double>(file, "elasticAnchors/stiffness", node.size());
    model.elasticAnchorStiffness.assign(nodes, 0.0);
    for (std::size_t r = 0; r < node.size(); ++r) {
      if (node[r] < 0 || std::size_t(node[r]) >= nodes || model.elasticAnchorStiffness[std::size_t(node[r])] != 0 ||
          !(stiffness[r] > 0))
        throw Error(
            fmt::format("{}: elasticAnchors row {}: node {} with stiffness {} (each node once, in range, "
                        "stiffness positive)",
                        source, r, node[r], stiffness[r]));
      model.elasticAnchorStiffness[std::size_t(node[r])] = stiffness[r];
    }
  }
  if (file.exists("slidingSurfaces/names")) {
    const auto names = file.readStrings("slidingSurfaces/names");
    for (std::size_t s = 0; s < names.size(); ++s) {
      SlidingSurfaceField field;
      field.name = names[s];
      const std::string group = fmt::format("slidingSurfaces/{}", s), values = group + "/values";
      field.brickOrigin = readRows<std::int32_t, 3>(file, group + "/brickOrigin");
      std::vector<std::uint64_t> shape;
      field.values = file.read<float>(values, &shape);
      if (shape.size() != 2 || shape[0] != field.brickOrigin.size() || shape[1] != std::uint64_t(kBrickSamples))
        throw Error(fmt::format("{}: '{}' must hold {} samples for each of the {} rows of '{}/brickOrigin'", source,
                                values, kBrickSamples, field.brickOrigin.size(), group));
      field.origin = threeDoubles(file.doubleAttribute(values, "origin"), source + ": " + values + " origin");
      field.spacing = threeDoubles(file.doubleAttribute(values, "spacing"), source + ": " + values + " spacing");
      const auto background = file.doubleAttribute(values, "background");
      if (background.size() != 1) throw Error(source + ": " + values + " background must have 1 value");
      field.background = static_cast<float>(background[0]);
      model.slidingSurfaces.push_back(std::move(field));
    }
  }
  if (file.exists("surfaces/names")) {
    const auto names = file.readStrings("surfaces/names");
    for (std::size_t b = 0; b < names.size(); ++b) {
      BoundSurface surface;
      surface.name = names[b];
      const std::string group = fmt::format("surfaces/{}", b);
      surface.element = file.read<std::int32_t>(group + "/element");
      surface.weights = readRows<double, 3>(file, group + "/weights");
      surface.triangles = readRows<std::int32_t, 3>(file, group + "/triangles");
      if (file.exists(group + "/blend_elements") || file.exists(group + "/blend_weights")) {
        surface.blend.elements = readRows<std::int32_t, 8>(file, group + "/blend_elements");
        surface.blend.weights = readRows<double, 8>(file, group + "/blend_weights");
      }
      model.boundSurfaces.push_back(std::move(surface));
    }
  }
  validateModel(model, source);
  return model;
}

void writeModel(const std::filesystem::path& path, const SolverModel& model) {
  TableFile file(path, TableFile::Mode::Create);
  writeModel(file, model);
  file.close();
}

void writeModelHeader(TableFile& file, const GridFrame& frame, const std::string& inputHash) {
  file.setAttribute("/", "format", std::string(kFormatName));
  file.setAttribute("/", "formatVersion", kFormatVersion);
  file.setAttribute("/", "gridOrigin", std::vector<double>(frame.origin.begin(), frame.origin.end()));
  file.setAttribute("/", "voxelSize", std::vector<double>(frame.voxelSize.begin(), frame.voxelSize.end()));
  file.setAttribute("/", "voxels", std::vector<std::int64_t>(frame.voxels.begin(), frame.voxels.end()));
  file.setAttribute("/", "samplesPerAxis", std::int64_t{frame.samplesPerAxis});
  if (!inputHash.empty()) file.setAttribute("/", "inputHash", inputHash);
}

void writeSlidingSurfaces(TableFile& file, const std::vector<SlidingSurfaceField>& surfaces) {
  if (surfaces.empty()) return;
  std::vector<std::string> names;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const SlidingSurfaceField& field = surfaces[s];
    names.push_back(field.name);
    const std::string group = fmt::format("slidingSurfaces/{}", s), values = group + "/values";
    writeRows(file, group + "/brickOrigin", field.brickOrigin);
    file.write(values, field.values, {field.brickOrigin.size(), std::uint64_t(kBrickSamples)}, true);
    file.setAttribute(values, "origin", std::vector<double>(field.origin.begin(), field.origin.end()));
    file.setAttribute(values, "spacing", std::vector<double>(field.spacing.begin(), field.spacing.end()));
    file.setAttribute(values, "background", std::vector<double>{double(field.background)});
  }
  file.writeStrings("slidingSurfaces/names", names);
}

void writeBoundSurfaces(TableFile& file, const std::vector<BoundSurface>& surfaces) {
  if (surfaces.empty()) return;
  std::vector<std::string> names;
  for (std::size_t b = 0; b < surfaces.size(); ++b) {
    const BoundSurface& surface = surfaces[b];
    names.push_back(surface.name);
    const std::string group = fmt::format("surfaces/{}", b);
    writeColumn(file, group + "/element", surface.element);
    writeRows(file, group + "/weights", surface.weights);
    writeRows(file, group + "/triangles", surface.triangles);
    if (!surface.blend.empty()) {
      writeRows(file, group + "/blend_elements", surface.blend.elements);
      writeRows(file, group + "/blend_weights", surface.blend.weights);
    }
  }
  file.writeStrings("surfaces/names", names);
}

void writeModel(TableFile& file, const SolverModel& model) {
  writeModelHeader(file, model.frame, model.inputHash);

  writeRows(file, "nodes/ijk", model.nodeIjk);
  if (!model.nodeKind.empty()) {
    std::vector<std::uint8_t> kinds;
    for (auto kind : model.nodeKind) kinds.push_back(static_cast<std::uint8_t>(kind));
    writeColumn(file, "nodes/kind", kinds);
  }
  if (!model.rigidGroup.empty()) writeColumn(file, "nodes/rigidGroup", model.rigidGroup);
  if (!model.rigidGroupNames.empty()) file.writeStrings("rigidGroups/names", model.rigidGroupNames);
  if (!model.loadGroup.empty()) writeColumn(file, "nodes/loadGroup", model.loadGroup);
  if (!model.loadGroupNames.empty()) file.writeStrings("loadGroups/names", model.loadGroupNames);
  if (!model.slidingSurface.empty()) {
    writeColumn(file, "nodes/slidingSurface", model.slidingSurface);
    writeColumn(file, "nodes/slidingDistance", model.slidingDistance);
  }
  if (!model.elasticAnchorStiffness.empty()) {
    // Sparse: few nodes are anchored.
    std::vector<std::int32_t> node;
    std::vector<double> stiffness;
    for (std::size_t n = 0; n < model.elasticAnchorStiffness.size(); ++n)
      if (model.elasticAnchorStiffness[n] > 0) {
        node.push_back(std::int32_t(n));
        stiffness.push_back(model.elasticAnchorStiffness[n]);
      }
    writeColumn(file, "elasticAnchors/node", node);
    writeColumn(file, "elasticAnchors/stiffness", stiffness);
  }

  writeRows(file, "elements/nodes", model.elementNodes);
  writeColumn(file, "elements/mu", model.mu);
  writeColumn(file, "elements/kappa", model.kappa);
  writeColumn(file, "elements/density", model.density);

  if (!model.muscles.empty()) {
    std::vector<std::string> names;
    std::vector<double> stresses;
    for (const Muscle& muscle : model.muscles) {
      names.push_back(muscle.name);
      stresses.push_back(muscle.maxStress);
    }
    file.writeStrings("muscles/names", names);
    writeColumn(file, "muscles/maxStress", stresses);
  }
  if (!model.fibres.empty()) {
    std::vector<std::int32_t> element, muscle;
    // float32: the solver computes with float, and these are the largest data of a muscled model.
    std::vector<float> weight;
    std::vector<std::array<float, 3>> direction;
    for (const ElementFibre& fibre : model.fibres) {
      element.push_back(fibre.element);
      muscle.push_back(fibre.muscle);
      weight.push_back(static_cast<float>(fibre.weight));
      direction.push_back({static_cast<float>(fibre.direction[0]), static_cast<float>(fibre.direction[1]),
                           static_cast<float>(fibre.direction[2])});
    }
    writeColumn(file, "fibres/element", element);
    writeColumn(file, "fibres/muscle", muscle);
    writeColumn(file, "fibres/weight", weight);
    writeRows(file, "fibres/direction", direction);
  }
  writeSlidingSurfaces(file, model.slidingSurfaces);
  writeBoundSurfaces(file, model.boundSurfaces);
}

std::array<double, 3> boundVertexRestPosition(const SolverModel& model, const BoundSurface& surface, std::size_t v) {
  const std::array<double, 3> first = model.nodePosition(model.elementNodes[surface.element[v]][0]);
  std::array<double, 3> p{};
  for (int axis = 0; axis < 3; ++axis)
    p[axis] = first[axis] + (1.0 - surface.weights[v][axis]) * model.frame.voxelSize[axis];
  return p;
}

}  // namespace hexflesh::solver
