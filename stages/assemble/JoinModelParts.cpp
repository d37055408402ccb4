#include "hexflesh/assemble/JoinModelParts.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "hexflesh/assemble/ModelPart.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// What a row dataset's rows are, by the group it lies in.
enum class RowKind { Element, Node, Fibre, MusclePair, Anchor, None };

RowKind rowKindOf(const std::string& dataset) {
  const auto under = [&](const char* group) { return dataset.rfind(group, 0) == 0; };
  if (under("elements/") || under("display/elements/")) return RowKind::Element;
  if (under("nodes/") || under("display/nodes/")) return RowKind::Node;
  if (under("fibres/")) return RowKind::Fibre;
  if (under("display/muscles/")) return RowKind::MusclePair;
  if (under("elasticAnchors/")) return RowKind::Anchor;
  return RowKind::None;
}

/// Where the rows of one kind of one part's run go: rows [partFirst, +rows) of the part's dataset to
/// rows [first, +rows) of the model's.
struct Placement {
  std::size_t part;
  std::int64_t partFirst, first, rows;
};

struct PartFile {
  std::string name;
  TableFile file;
  ModelPartIndex index;
};

/// The placements of every part's rows of each kind, the model's row count of each kind, and the rows
/// each part holds of it. Runs of element (node) ids must tile [0, count) exactly; the sparse rows
/// (fibres, muscle pairs, anchors) follow their elements' (nodes') order.
struct Layout {
  std::map<RowKind, std::vector<Placement>> placements;
  std::map<RowKind, std::int64_t> total;
  std::map<RowKind, std::vector<std::int64_t>> partRows;
};

void placeRuns(const std::vector<PartFile>& parts, bool nodes, std::int64_t count, Layout& layout) {
  struct Ref {
    std::size_t part, run;
    std::int64_t first;
  };
  std::vector<Ref> refs;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const auto& runs = nodes ? parts[p].index.nodeRuns : parts[p].index.elementRuns;
    for (std::size_t r = 0; r < runs.size(); ++r) refs.push_back({p, r, runs[r].first});
  }
  std::sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) { return a.first < b.first; });
  const char* what = nodes ? "node" : "element";
  const std::vector<RowKind> sparse =
      nodes ? std::vector<RowKind>{RowKind::Anchor} : std::vector<RowKind>{RowKind::Fibre, RowKind::MusclePair};
  const RowKind rows = nodes ? RowKind::Node : RowKind::Element;
  for (const RowKind kind : sparse) layout.partRows[kind].assign(parts.size(), 0);
  layout.partRows[rows].assign(parts.size(), 0);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const auto& runs = nodes ? parts[p].index.nodeRuns : parts[p].index.elementRuns;
    for (const PartRun& run : runs) {
      layout.partRows[rows][p] += run.rows;
      if (nodes) {
        layout.partRows[RowKind::Anchor][p] += run.anchors;
      } else {
        layout.partRows[RowKind::Fibre][p] += run.fibres;
        layout.partRows[RowKind::MusclePair][p] += run.musclePairs;
      }
    }
  }
  // Each part's sparse rows run in its own order, the model's in id order.
  std::map<RowKind, std::vector<std::int64_t>> partNext;
  for (const RowKind kind : sparse) partNext[kind].assign(parts.size(), 0);
  std::map<RowKind, std::int64_t> next;
  std::int64_t expected = 0;
  for (const Ref& ref : refs) {
    const auto& runs = nodes ? parts[ref.part].index.nodeRuns : parts[ref.part].index.elementRuns;
    const PartRun& run = runs[ref.run];
    if (run.first != expected)
      throw Error(fmt::format("{}: its {} run from id {} {} (the parts before end at {})", parts[ref.part].name, what,
                              run.first, run.first < expected ? "overlaps another part's" : "leaves a gap", expected));
    layout.placements[rows].push_back({ref.part, run.partFirst, run.first, run.rows});
    expected += run.rows;
    for (const RowKind kind : sparse) {
      const std::int64_t n = kind == RowKind::Anchor  ? run.anchors
                             : kind == RowKind::Fibre ? run.fibres
                                                      : run.musclePairs;
      if (n == 0) continue;
      layout.placements[kind].push_back({ref.part, partNext[kind][ref.part], next[kind], n});
      partNext[kind][ref.part] += n;
      next[kind] += n;
    }
  }
  if (expected != count)
    throw Error(fmt::format("the parts' {} runs end at {}, but the model has {} {}s", what, expected, count, what));
  layout.total[rows] = count;
  for (const RowKind kind : sparse) layout.total[kind] = next[kind];
}

}  // namespace

std::vector<PointBounds> joinedSlidingBounds(const std::vector<ModelPartIndex>& parts,
                                             const std::vector<std::string>& partNames,
                                             const std::vector<std::string>& surfaceNames) {
  std::vector<PointBounds> bounds(surfaceNames.size());
  std::vector<bool> seen(surfaceNames.size(), false);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const ModelPartIndex& index = parts[p];
    if (index.slidingBounds.size() != surfaceNames.size())
      throw Error(fmt::format("{}: bounds of {} sliding surfaces, the model has {}", partNames[p],
                              index.slidingBounds.size(), surfaceNames.size()));
    for (std::size_t s = 0; s < surfaceNames.size(); ++s) {
      const auto& b = index.slidingBounds[s];
      if (std::isnan(b[0])) continue;
      for (int a = 0; a < 3; ++a) {
        bounds[s].lo[a] = seen[s] ? std::min(bounds[s].lo[a], b[std::size_t(a)]) : b[std::size_t(a)];
        bounds[s].hi[a] = seen[s] ? std::max(bounds[s].hi[a], b[std::size_t(a) + 3]) : b[std::size_t(a) + 3];
      }
      seen[s] = true;
    }
  }
  for (std::size_t s = 0; s < surfaceNames.size(); ++s)
    if (!seen[s])
      throw Error(fmt::format("no model part holds a node that slides on '{}', which the chunks' boundary.h5 count",
                              surfaceNames[s]));
  return bounds;
}

JoinedModelCounts writeJoinedModel(const std::filesystem::path& path, const std::filesystem::path& folder,
                                   const std::vector<std::string>& parts, const JoinedModelGlobals& globals) {
  if (parts.empty()) throw Error("no model parts to join");
  std::vector<PartFile> files;
  for (const std::string& name : parts) {
    TableFile file(folder / name, TableFile::Mode::Read);
    ModelPartIndex index = readModelPartIndex(file);
    files.push_back({name, std::move(file), std::move(index)});
  }
  const std::int64_t elements = files.front().index.modelElements, nodes = files.front().index.modelNodes;
  for (const PartFile& part : files)
    if (part.index.modelElements != elements || part.index.modelNodes != nodes)
      throw Error(fmt::format("{}: made for a model of {} elements and {} nodes, {} for one of {} and {}", part.name,
                              part.index.modelElements, part.index.modelNodes, files.front().name, elements, nodes));
  Layout layout;
  placeRuns(files, false, elements, layout);
  placeRuns(files, true, nodes, layout);

  std::set<std::string> names;
  for (const PartFile& part : files)
    for (const std::string& name : part.file.datasetNames())
      if (name.rfind("part/", 0) != 0) names.insert(name);

  JoinedModelCounts counts;
  counts.elements = elements;
  counts.nodes = nodes;
  counts.fibres = layout.total[RowKind::Fibre];
  for (const PartFile& part : files) counts.fibresWithoutDirection += part.index.fibresWithoutDirection;

  TableFile model(path, TableFile::Mode::Create);
  solver::writeModelHeader(model, globals.frame, globals.inputHash);
  writeModelProvenance(model, globals.keys, globals.provenance, globals.parametersJson);
  for (const std::string& name : names) {
    const RowKind kind = rowKindOf(name);
    std::size_t like = files.size();
    for (std::size_t p = 0; p < files.size() && like == files.size(); ++p)
      if (files[p].file.exists(name)) like = p;
    if (kind == RowKind::None) {
      model.copyFrom(files[like].file, name);
      continue;
    }
    std::vector<TableFile::VirtualRows> sources;
    for (const Placement& place : layout.placements[kind]) {
      const PartFile& part = files[place.part];
      const std::int64_t held = layout.partRows[kind][place.part];
      if (!part.file.exists(name) || std::int64_t(part.file.shape(name).at(0)) != held)
        throw Error(fmt::format("{}: '{}' should hold the part's {} rows of it", part.name, name, held));
      sources.push_back({part.name, name, std::uint64_t(held), std::uint64_t(place.partFirst),
                         std::uint64_t(place.first), std::uint64_t(place.rows)});
    }
    model.writeVirtualRows(name, std::uint64_t(layout.total[kind]), files[like].file, sources);
    ++counts.mappedDatasets;
    counts.mappings += std::int64_t(sources.size());
  }
  solver::writeSlidingSurfaces(model, globals.slidingSurfaces);
  solver::writeBoundSurfaces(model, globals.boundSurfaces);
  model.close();
  return counts;
}

AssembledModel readJoinedModel(const std::filesystem::path& path) {
  AssembledModel model;
  model.solver = solver::readModel(path);
  const TableFile file(path, TableFile::Mode::Read);
  model.materialNames = file.readStrings("display/materials/names");
  model.materialMu = file.read<double>("display/materials/shear_modulus");
  model.materialKappa = file.read<double>("display/materials/bulk_modulus");
  model.materialDensity = file.read<double>("display/materials/density");
  model.layerNames = file.readStrings("display/layers/names");
  model.layerMaterial = file.read<std::int32_t>("display/layers/material");
  model.restrictionNames = file.readStrings("display/restrictions/names");
  model.dominantMaterial = file.read<std::int32_t>("display/elements/dominant_material");
  const std::size_t elements = model.solver.elementCount(), materials = model.materialNames.size();
  if (model.dominantMaterial.size() != elements || model.layerMaterial.size() != model.layerNames.size())
    throw Error(fmt::format("{}: its display datasets do not match its {} elements and {} layers", path.string(),
                            elements, model.layerNames.size()));
  for (const std::int32_t m : model.dominantMaterial)
    if (m < 0 || std::size_t(m) >= materials)
      throw Error(fmt::format("{}: display/elements/dominant_material holds {}, outside its {} materials",
                              path.string(), m, materials));
  model.nodePosition.resize(model.solver.nodeCount());
  for (std::size_t n = 0; n < model.nodePosition.size(); ++n) model.nodePosition[n] = model.solver.nodePosition(n);
  return model;
}

}  // namespace hexflesh
