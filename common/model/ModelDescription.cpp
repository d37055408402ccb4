#include "hexflesh/model/ModelDescription.h"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// Reads typed values out of the YAML tree; every failure names file, line, column and key path.
class YamlReader {
 public:
  explicit YamlReader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& problem) const {
    const YAML::Mark mark = node ? node.Mark() : YAML::Mark::null_mark();
    if (mark.line >= 0)
      throw Error(fmt::format("{}:{}:{}: {}: {}", file_.string(), mark.line + 1, mark.column + 1, key, problem));
    throw Error(fmt::format("{}: {}: {}", file_.string(), key, problem));
  }

  /// The name a mapping's key gives; a key that is itself a list or a mapping is an error.
  std::string keyName(const YAML::Node& keyNode, const std::string& key) const {
    if (!keyNode.IsScalar()) fail(keyNode, key, "expected a name as key, not a list or a mapping");
    return keyNode.as<std::string>();
  }

  /// Checks that `node` is a map with no key twice (YAML forbids it; yaml-cpp would keep both).
  void requireUniqueKeys(const YAML::Node& node, const std::string& key) const {
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const std::string name = keyName(entry.first, key);
      if (!seen.insert(name).second) fail(entry.first, key.empty() ? name : key + "." + name, "given twice");
    }
  }

  /// Checks that `node` is a map whose keys are all in `allowed`, each once.
  void requireMap(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, key, "expected a mapping");
    requireUniqueKeys(node, key);
    for (const auto& entry : node) {
      const std::string name = keyName(entry.first, key);
      if (!allowed.count(name)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        fail(entry.first, key.empty() ? name : key + "." + name, "unknown key (known keys: " + known + ")");
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& name, const std::string& key) const {
    const YAML::Node child = map[name];
    if (!child) fail(map, key.empty() ? name : key + "." + name, "missing");
    return child;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a string");
    return node.as<std::string>();
  }

  double number(const YAML::Node& node, const std::string& key) const {
    double value = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value))
      fail(node, key, "expected a finite number");
    return value;
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double value = number(node, key);
    if (value <= 0) fail(node, key, fmt::format("must be positive, got {}", value));
    return value;
  }

  int integer(const YAML::Node& node, const std::string& key) const {
    int value = 0;
    if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) fail(node, key, "expected an integer");
    return value;
  }

  /// A positive length given once (cubes) or per axis (cuboids).
  std::array<double, 3> positiveTriple(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar()) {
      const double value = positive(node, key);
      return {value, value, value};
    }
    if (!node.IsSequence() || node.size() != 3) fail(node, key, "expected a number or a list of 3 numbers");
    return {positive(node[0], key + "[0]"), positive(node[1], key + "[1]"), positive(node[2], key + "[2]")};
  }

  std::array<double, 3> triple(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, key, "expected a list of 3 numbers");
    return {number(node[0], key + "[0]"), number(node[1], key + "[1]"), number(node[2], key + "[2]")};
  }

  std::filesystem::path modelFolder() const { return file_.parent_path(); }

  std::filesystem::path existingFile(const YAML::Node& node, const std::string& key) const {
    std::filesystem::path path = text(node, key);
    if (path.is_relative()) path = file_.parent_path() / path;
    // The error_code form: a path the system cannot even look up (too long, say) is not found either.
    std::error_code error;
    const std::filesystem::file_status status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status))
      fail(node, key, "file not found: " + path.string() + (error ? " (" + error.message() + ")" : ""));
    if (std::filesystem::is_directory(status)) fail(node, key, path.string() + " is a folder, not a file");
    if (!std::filesystem::is_regular_file(status))
      fail(node, key, path.string() + " is not a regular file (a device, pipe or socket)");
    return path;
  }

 private:
  std::filesystem::path file_;
};

void readUnits(const YamlReader& in, const YAML::Node& units) {
  in.requireMap(units, "units", {"length", "time", "mass"});
  const std::pair<const char*, const char*> expected[] = {{"length", "mm"}, {"time", "ms"}, {"mass", "g"}};
  for (const auto& [key, unit] : expected) {
    const std::string value = in.text(in.required(units, key, "units"), std::string("units.") + key);
    if (value != unit)
      in.fail(units[key], std::string("units.") + key,
              fmt::format("hexflesh works in mm, ms and g; got '{}' where '{}' is required", value, unit));
  }
}

void readMaterials(const YamlReader& in, const YAML::Node& node, std::vector<Material>& materials) {
  if (!node.IsMap()) in.fail(node, "materials", "expected a mapping of material name to properties");
  in.requireUniqueKeys(node, "materials");
  for (const auto& entry : node) {
    const std::string name = in.keyName(entry.first, "materials");
    const std::string key = "materials." + name;
    in.requireMap(entry.second, key, {"youngs_modulus", "poisson_ratio", "density"});
    auto existing = std::find_if(materials.begin(), materials.end(), [&](const Material& m) { return m.name == name; });
    Material material = existing != materials.end() ? *existing : Material{name};
    if (existing == materials.end() && (!entry.second["youngs_modulus"] || !entry.second["poisson_ratio"]))
      in.fail(entry.second, key, "a new material needs youngs_modulus and poisson_ratio");
    if (entry.second["youngs_modulus"])
      material.youngsModulus = in.positive(entry.second["youngs_modulus"], key + ".youngs_modulus");
    if (entry.second["poisson_ratio"]) {
      material.poissonRatio = in.number(entry.second["poisson_ratio"], key + ".poisson_ratio");
      if (material.poissonRatio <= -1.0 || material.poissonRatio >= 0.5)
        in.fail(entry.second["poisson_ratio"], key + ".poisson_ratio", "must lie in (-1, 0.5)");
    }
    if (entry.second["density"]) material.density = in.positive(entry.second["density"], key + ".density");
    if (existing != materials.end())
      *existing = material;
    else
      materials.push_back(material);
  }
}

std::string knownSurface(const YamlReader& in, const YAML::Node& node, const std::string& key,
                         const ModelDescription& model) {
  const std::string name = in.text(node, key);
  if (std::none_of(model.surfaces.begin(), model.surfaces.end(), [&](const SurfaceSpec& s) { return s.name == name; }))
    in.fail(node, key, "no surface named '" + name + "'");
  return name;
}

}  // namespace

const char* insideTestName(InsideTest test) {
  switch (test) {
    case InsideTest::Auto:
      return "auto";
    case InsideTest::Parity:
      return "parity";
    case InsideTest::Winding:
      return "winding";
  }
  return "?";
}

namespace {

InsideTest readInsideTest(const YamlReader& in, const YAML::Node& node, const std::string& key) {
  const std::string inside = in.text(node, key);
  if (inside == "auto") return InsideTest::Auto;
  if (inside == "parity") return InsideTest::Parity;
  if (inside == "winding") return InsideTest::Winding;
  in.fail(node, key, "'" + inside + "' is not one of auto, parity, winding");
}

BindingMode readBindingMode(const YamlReader& in, const YAML::Node& node) {
  const std::string mode = in.text(node, "binding");
  if (mode == "element") return BindingMode::Element;
  if (mode == "blended") return BindingMode::Blended;
  in.fail(node, "binding", "'" + mode + "' is not one of element, blended");
}

VolumeSpec readVolume(const YamlReader& in, const YAML::Node& node, const std::string& key,
                      const ModelDescription& model) {
  in.requireMap(node, key, {"name", "level", "surfaces", "material", "muscle", "inside"});
  VolumeSpec volume;
  volume.name = in.text(in.required(node, "name", key), key + ".name");
  volume.level = in.integer(in.required(node, "level", key), key + ".level");
  if (volume.level < 0) in.fail(node["level"], key + ".level", "must be 0 or more");
  const YAML::Node surfaces = in.required(node, "surfaces", key);
  if (!surfaces.IsSequence() || surfaces.size() == 0)
    in.fail(surfaces, key + ".surfaces", "expected a non-empty list of surface names");
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const std::string name = knownSurface(in, surfaces[s], fmt::format("{}.surfaces[{}]", key, s), model);
    if (std::count(volume.surfaces.begin(), volume.surfaces.end(), name))
      in.fail(surfaces[s], fmt::format("{}.surfaces[{}]", key, s), "surface '" + name + "' listed twice");
    volume.surfaces.push_back(name);
  }
  if (node["inside"]) volume.inside = readInsideTest(in, node["inside"], key + ".inside");
  volume.material = in.text(in.required(node, "material", key), key + ".material");
  const bool knownMaterial = std::any_of(model.materials.begin(), model.materials.end(),
                                         [&](const Material& m) { return m.name == volume.material; });
  if (!knownMaterial) in.fail(node["material"], key + ".material", "no material named '" + volume.material + "'");
  if (node["muscle"]) {
    const YAML::Node muscle = node["muscle"];
    in.requireMap(muscle, key + ".muscle", {"max_active_stress", "nurbs", "fibres", "origin", "insertion"});
    MuscleSpec spec;
    spec.maxActiveStress =
        in.positive(in.required(muscle, "max_active_stress", key + ".muscle"), key + ".muscle.max_active_stress");
    if (muscle["fibres"]) {
      const std::string fibres = in.text(muscle["fibres"], key + ".muscle.fibres");
      if (fibres != "nurbs" && fibres != "harmonic")
        in.fail(muscle["fibres"], key + ".muscle.fibres", "must be nurbs or harmonic, not '" + fibres + "'");
      spec.fibres = fibres == "harmonic" ? MuscleSpec::FibreField::Harmonic : MuscleSpec::FibreField::Nurbs;
    }
    if (muscle["nurbs"]) spec.nurbs = in.existingFile(muscle["nurbs"], key + ".muscle.nurbs");
    const bool harmonic = spec.fibres == MuscleSpec::FibreField::Harmonic;
    for (const char* end : {"origin", "insertion"}) {
      const std::string field = key + ".muscle." + end;
      if (!muscle[end]) {
        if (harmonic) in.fail(muscle, field, "a harmonic fibre field needs an origin and an insertion region");
        continue;
      }
      if (!harmonic) in.fail(muscle[end], field, "only a muscle with `fibres: harmonic` takes attachment regions");
      std::string region = in.text(muscle[end], field);
      // A mesh region's path is model.yaml's own, relative to its folder.
      if (region.rfind("mesh:", 0) == 0) {
        const auto comma = region.find(',');
        std::filesystem::path path = region.substr(5, comma == std::string::npos ? std::string::npos : comma - 5);
        if (path.is_relative()) path = in.modelFolder() / path;
        region = "mesh:" + path.string() + (comma == std::string::npos ? std::string() : region.substr(comma));
      }
      (std::string(end) == "origin" ? spec.origin : spec.insertion) = region;
    }
    if (harmonic && muscle["nurbs"])
      in.fail(muscle["nurbs"], key + ".muscle.nurbs", "a muscle with `fibres: harmonic` takes no NURBS file");
    volume.muscle = spec;
  }
  return volume;
}

GridSpec readGrid(const YamlReader& in, const YAML::Node& node) {
  in.requireMap(node, "grid", {"voxel_size", "samples_per_axis", "min_inside_fraction", "origin"});
  GridSpec grid;
  grid.voxelSize = in.positiveTriple(in.required(node, "voxel_size", "grid"), "grid.voxel_size");
  if (node["samples_per_axis"]) {
    grid.samplesPerAxis = in.integer(node["samples_per_axis"], "grid.samples_per_axis");
    if (grid.samplesPerAxis < 1 || grid.samplesPerAxis > kMaxSamplesPerAxis)
      in.fail(node["samples_per_axis"], "grid.samples_per_axis",
              fmt::format("must lie in [1, {}]", kMaxSamplesPerAxis));
  }
  if (node["min_inside_fraction"]) {
    grid.minInsideFraction = in.number(node["min_inside_fraction"], "grid.min_inside_fraction");
    if (grid.minInsideFraction < 0 || grid.minInsideFraction >= 1)
      in.fail(node["min_inside_fraction"], "grid.min_inside_fraction", "must lie in [0, 1)");
  }
  if (node["origin"]) grid.origin = in.triple(node["origin"], "grid.origin");
  return grid;
}

std::string knownMaterial(const YamlReader& in, const YAML::Node& node, const std::string& key,
                          const ModelDescription& model) {
  const std::string name = in.text(node, key);
  if (std::none_of(model.materials.begin(), model.materials.end(), [&](const Material& m) { return m.name == name; }))
    in.fail(node, key, "no material named '" + name + "'");
  return name;
}

LayersSpec readLayers(const YamlReader& in, const YAML::Node& node, const ModelDescription& model) {
  in.requireMap(node, "layers", {"volume", "outer_surface", "epidermis", "layers"});
  LayersSpec spec;
  const YAML::Node volume = in.required(node, "volume", "layers");
  spec.volume = in.text(volume, "layers.volume");
  const int v = model.volumeIndex(spec.volume);
  if (v < 0) in.fail(volume, "layers.volume", "no volume named '" + spec.volume + "'");
  if (model.volumes[std::size_t(v)].level != 0)
    in.fail(volume, "layers.volume",
            fmt::format("volume '{}' is on level {}; layers are carried by a level-0 volume", spec.volume,
                        model.volumes[std::size_t(v)].level));
  spec.outerSurface = knownSurface(in, in.required(node, "outer_surface", "layers"), "layers.outer_surface", model);
  if (node["epidermis"]) {
    const YAML::Node epidermis = node["epidermis"];
    in.requireMap(epidermis, "layers.epidermis", {"material", "thickness"});
    EpidermisSpec e;
    e.material =
        knownMaterial(in, in.required(epidermis, "material", "layers.epidermis"), "layers.epidermis.material", model);
    e.thickness = in.positive(in.required(epidermis, "thickness", "layers.epidermis"), "layers.epidermis.thickness");
    spec.epidermis = e;
  }
  const YAML::Node layers = in.required(node, "layers", "layers");
  if (!layers.IsSequence()) in.fail(layers, "layers.layers", "expected a list of layers");
  if (layers.size() > 64) in.fail(layers, "layers.layers", "at most 64 layers");
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string key = fmt::format("layers.layers[{}]", l);
    in.requireMap(layers[l], key, {"name", "material", "start_depth", "thickness"});
    LayerSpec layer;
    layer.name = in.text(in.required(layers[l], "name", key), key + ".name");
    if (std::any_of(spec.layers.begin(), spec.layers.end(), [&](const LayerSpec& o) { return o.name == layer.name; }))
      in.fail(layers[l]["name"], key + ".name", "duplicate layer name '" + layer.name + "'");
    layer.material = knownMaterial(in, in.required(layers[l], "material", key), key + ".material", model);
    const YAML::Node start = in.required(layers[l], "start_depth", key);
    layer.startDepth = in.number(start, key + ".start_depth");
    if (layer.startDepth < 0)
      in.fail(start, key + ".start_depth", fmt::format("must be 0 or more, got {}", layer.startDepth));
    layer.thickness = in.positive(in.required(layers[l], "thickness", key), key + ".thickness");
    spec.layers.push_back(std::move(layer));
  }
  return spec;
}

RestrictionSpec readRestriction(const YamlReader& in, const YAML::Node& node, const std::string& key,
                                const ModelDescription& model) {
  in.requireMap(node, key, {"surface", "kind", "placement", "max_angle"});
  RestrictionSpec spec;
  spec.surface = knownSurface(in, in.required(node, "surface", key), key + ".surface", model);
  const YAML::Node kind = in.required(node, "kind", key);
  const std::string kindName = in.text(kind, key + ".kind");
  if (kindName == "rigid")
    spec.kind = RestrictionKind::Rigid;
  else if (kindName == "sliding")
    spec.kind = RestrictionKind::Sliding;
  else
    in.fail(kind, key + ".kind", "unknown kind '" + kindName + "' (known: rigid, sliding)");
  const YAML::Node placement = in.required(node, "placement", key);
  const std::string placementName = in.text(placement, key + ".placement");
  if (placementName == "internal")
    spec.placement = RestrictionPlacement::Internal;
  else if (placementName == "external")
    spec.placement = RestrictionPlacement::External;
  else
    in.fail(placement, key + ".placement", "unknown placement '" + placementName + "' (known: internal, external)");
  if (node["max_angle"]) {
    if (spec.placement == RestrictionPlacement::Internal)
      in.fail(node["max_angle"], key + ".max_angle", "only external surfaces have an angle threshold");
    spec.maxAngleDegrees = in.number(node["max_angle"], key + ".max_angle");
    if (!(spec.maxAngleDegrees > 0 && spec.maxAngleDegrees < 180))
      in.fail(node["max_angle"], key + ".max_angle",
              fmt::format("must lie in (0, 180) degrees, got {}", spec.maxAngleDegrees));
  }
  return spec;
}

// A named region of nodes: a box, the outside of a box or (where `surfaceAllowed`) a closed surface.
RigidRegionSpec readNodeRegion(const YamlReader& in, const YAML::Node& node, const std::string& key,
                               const ModelDescription& model, bool surfaceAllowed) {
  RigidRegionSpec spec;
  spec.name = in.text(in.required(node, "name", key), key + ".name");
  const int shapes = int(bool(node["box"])) + int(bool(node["outside_box"])) + int(bool(node["surface"]));
  if (!surfaceAllowed && node["surface"])
    in.fail(node["surface"], key + ".surface", "an elastic anchor takes a box or outside_box, not a surface");
  if (shapes != 1)
    in.fail(node, key, surfaceAllowed ? "give exactly one of box, outside_box, surface" : "give box or outside_box");
  if (node["surface"]) {
    spec.shape = RigidRegionSpec::Shape::InsideSurface;
    spec.surface = knownSurface(in, node["surface"], key + ".surface", model);
    if (node["inside"]) spec.inside = readInsideTest(in, node["inside"], key + ".inside");
    return spec;
  }
  if (node["inside"]) in.fail(node["inside"], key + ".inside", "only a region given by a surface has an inside test");
  const bool inside = bool(node["box"]);
  spec.shape = inside ? RigidRegionSpec::Shape::InsideBox : RigidRegionSpec::Shape::OutsideBox;
  const std::string boxKey = key + (inside ? ".box" : ".outside_box");
  const YAML::Node box = inside ? node["box"] : node["outside_box"];
  in.requireMap(box, boxKey, {"min", "max"});
  spec.boxMin = in.triple(in.required(box, "min", boxKey), boxKey + ".min");
  spec.boxMax = in.triple(in.required(box, "max", boxKey), boxKey + ".max");
  for (int a = 0; a < 3; ++a)
    if (!(spec.boxMin[a] < spec.boxMax[a]))
      in.fail(box, boxKey,
              fmt::format("min[{0}] = {1} must be below max[{0}] = {2}", a, spec.boxMin[a], spec.boxMax[a]));
  return spec;
}

ElasticAnchorSpec readElasticAnchor(const YamlReader& in, const YAML::Node& node, const std::string& key,
                                    const ModelDescription& model) {
  in.requireMap(node, key, {"name", "box", "outside_box", "surface", "stiffness"});  // surface: to say why not
  ElasticAnchorSpec spec;
  spec.region = readNodeRegion(in, node, key, model, false);
  spec.stiffness = in.number(in.required(node, "stiffness", key), key + ".stiffness");
  if (!(spec.stiffness > 0 && std::isfinite(spec.stiffness)))
    in.fail(node["stiffness"], key + ".stiffness",
            fmt::format("must be a positive traction per displacement, MPa/mm, got {}", spec.stiffness));
  return spec;
}

BoundarySpec readBoundary(const YamlReader& in, const YAML::Node& node, const ModelDescription& model) {
  in.requireMap(node, "boundary", {"surfaces", "rigid_regions", "elastic_anchors"});
  BoundarySpec spec;
  if (const YAML::Node surfaces = node["surfaces"]) {
    if (!surfaces.IsSequence()) in.fail(surfaces, "boundary.surfaces", "expected a list of restricting surfaces");
    for (std::size_t s = 0; s < surfaces.size(); ++s) {
      const std::string key = fmt::format("boundary.surfaces[{}]", s);
      RestrictionSpec restriction = readRestriction(in, surfaces[s], key, model);
      if (std::any_of(spec.restrictions.begin(), spec.restrictions.end(),
                      [&](const RestrictionSpec& o) { return o.surface == restriction.surface; }))
        in.fail(surfaces[s]["surface"], key + ".surface", "surface '" + restriction.surface + "' restricts twice");
      spec.restrictions.push_back(std::move(restriction));
    }
    const auto sliding = std::count_if(spec.restrictions.begin(), spec.restrictions.end(),
                                       [](const RestrictionSpec& r) { return r.kind == RestrictionKind::Sliding; });
    if (sliding > 16) in.fail(surfaces, "boundary.surfaces", "at most 16 sliding surfaces");
  }
  if (const YAML::Node regions = node["rigid_regions"]) {
    if (!regions.IsSequence()) in.fail(regions, "boundary.rigid_regions", "expected a list of rigid regions");
    if (regions.size() > 31) in.fail(regions, "boundary.rigid_regions", "at most 31 rigid regions");
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const std::string key = fmt::format("boundary.rigid_regions[{}]", r);
      in.requireMap(regions[r], key, {"name", "box", "outside_box", "surface", "inside"});
      RigidRegionSpec region = readNodeRegion(in, regions[r], key, model, true);
      if (std::any_of(spec.rigidRegions.begin(), spec.rigidRegions.end(),
                      [&](const RigidRegionSpec& o) { return o.name == region.name; }))
        in.fail(regions[r]["name"], key + ".name", "duplicate rigid region name '" + region.name + "'");
      spec.rigidRegions.push_back(std::move(region));
    }
  }
  if (const YAML::Node anchors = node["elastic_anchors"]) {
    if (!anchors.IsSequence()) in.fail(anchors, "boundary.elastic_anchors", "expected a list of elastic anchors");
    if (anchors.size() > 16) in.fail(anchors, "boundary.elastic_anchors", "at most 16 elastic anchors");
    for (std::size_t a = 0; a < anchors.size(); ++a) {
      const std::string key = fmt::format("boundary.elastic_anchors[{}]", a);
      ElasticAnchorSpec anchor = readElasticAnchor(in, anchors[a], key, model);
      if (std::any_of(spec.elasticAnchors.begin(), spec.elasticAnchors.end(),
                      [&](const ElasticAnchorSpec& o) { return o.region.name == anchor.region.name; }))
        in.fail(anchors[a]["name"], key + ".name", "duplicate elastic anchor name '" + anchor.region.name + "'");
      spec.elasticAnchors.push_back(std::move(anchor));
    }
  }
  return spec;
}

std::vector<std::string> readVisualSurfaces(const YamlReader& in, const YAML::Node& node,
                                            const ModelDescription& model) {
  if (!node.IsSequence() || node.size() == 0)
    in.fail(node, "visual_surfaces", "expected a non-empty list of surface names");
  std::vector<std::string> names;
  for (std::size_t s = 0; s < node.size(); ++s) {
    const std::string key = fmt::format("visual_surfaces[{}]", s);
    std::string name = knownSurface(in, node[s], key, model);
    if (std::count(names.begin(), names.end(), name)) in.fail(node[s], key, "surface '" + name + "' listed twice");
    names.push_back(std::move(name));
  }
  return names;
}

std::vector<std::string> defaultVisualSurfaces(const ModelDescription& model) {
  if (model.layers) return {model.layers->outerSurface};
  std::vector<std::string> names;
  for (const auto& volume : model.volumes)
    if (volume.level == 0)
      for (const auto& surface : volume.surfaces)
        if (!std::count(names.begin(), names.end(), surface)) names.push_back(surface);
  return names;
}

}  // namespace

const SurfaceSpec& ModelDescription::surface(const std::string& name) const {
  for (const auto& s : surfaces)
    if (s.name == name) return s;
  throw Error(fmt::format("{}: no surface named '{}'", file.string(), name));
}

const Material& ModelDescription::material(const std::string& name) const {
  for (const auto& m : materials)
    if (m.name == name) return m;
  throw Error(fmt::format("{}: no material named '{}'", file.string(), name));
}

int ModelDescription::volumeIndex(const std::string& name) const {
  for (std::size_t v = 0; v < volumes.size(); ++v)
    if (volumes[v].name == name) return static_cast<int>(v);
  return -1;
}

int ModelDescription::levelCount() const {
  int levels = 0;
  for (const auto& v : volumes) levels = std::max(levels, v.level + 1);
  return levels;
}

namespace {
ModelDescription readModelDescription(const YamlReader& in, const YAML::Node& root, const std::filesystem::path& file);
}  // namespace

ModelDescription loadModelDescription(const std::filesystem::path& file) {
  std::error_code error;
  if (!std::filesystem::exists(file, error))
    throw Error(fmt::format("{}: model file not found{}", file.string(), error ? " (" + error.message() + ")" : ""));
  if (!std::filesystem::is_regular_file(file, error))
    throw Error(
        fmt::format("{}: not a regular file (a folder, device or pipe); give the model description's file "
                    "(model.yaml)",
                    file.string()));
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& error) {
    throw Error(fmt::format("{}:{}:{}: not valid YAML: {}", file.string(), error.mark.line + 1, error.mark.column + 1,
                            error.msg));
  }
  try {
    return readModelDescription(YamlReader(file), root, file);
  } catch (const YAML::Exception& error) {
    // What the checks above do not foresee still names the file and the place.
    throw Error(fmt::format("{}:{}:{}: {}", file.string(), error.mark.line + 1, error.mark.column + 1, error.msg));
  }
}

namespace {

ModelDescription readModelDescription(const YamlReader& in, const YAML::Node& root, const std::filesystem::path& file) {
  ModelDescription model;
  model.file = file;
  model.materials = defaultTissueMaterials();
  if (!root || root.IsNull())
    throw Error(
        fmt::format("{}: the model description is empty; it is a mapping with at least units:, surfaces: "
                    "and volumes: (docs/model-format.md)",
                    file.string()));
  if (!root.IsMap())
    in.fail(root, "the document",
            "expected a mapping with at least units:, surfaces: and volumes: (docs/model-format.md)");
  in.requireMap(
      root, "",
      {"units", "surfaces", "materials", "volumes", "grid", "layers", "boundary", "visual_surfaces", "binding"});
  readUnits(in, in.required(root, "units", ""));

  const YAML::Node surfaces = in.required(root, "surfaces", "");
  if (!surfaces.IsMap() || surfaces.size() == 0)
    in.fail(surfaces, "surfaces", "expected a mapping of surface name to mesh file");
  in.requireUniqueKeys(surfaces, "surfaces");
  for (const auto& entry : surfaces) {
    const std::string name = in.keyName(entry.first, "surfaces");
    model.surfaces.push_back({name, in.existingFile(entry.second, "surfaces." + name)});
  }

  if (root["materials"]) readMaterials(in, root["materials"], model.materials);

  const YAML::Node volumes = in.required(root, "volumes", "");
  if (!volumes.IsSequence() || volumes.size() == 0) in.fail(volumes, "volumes", "expected a non-empty list");
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    const std::string key = fmt::format("volumes[{}]", v);
    VolumeSpec volume = readVolume(in, volumes[v], key, model);
    if (model.volumeIndex(volume.name) >= 0)
      in.fail(volumes[v]["name"], key + ".name", "duplicate volume name '" + volume.name + "'");
    model.volumes.push_back(std::move(volume));
  }
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    const int level = model.volumes[v].level;
    const bool parentLevelExists = level == 0 || std::any_of(model.volumes.begin(), model.volumes.end(),
                                                             [&](const VolumeSpec& o) { return o.level == level - 1; });
    if (!parentLevelExists)
      in.fail(volumes[v]["level"], fmt::format("volumes[{}].level", v),
              fmt::format("volume '{}' is on level {} but no volume is on level {}", model.volumes[v].name, level,
                          level - 1));
  }

  model.grid = readGrid(in, in.required(root, "grid", ""));
  if (root["layers"]) model.layers = readLayers(in, root["layers"], model);
  if (root["boundary"]) model.boundary = readBoundary(in, root["boundary"], model);
  model.visualSurfaces =
      root["visual_surfaces"] ? readVisualSurfaces(in, root["visual_surfaces"], model) : defaultVisualSurfaces(model);
  if (root["binding"]) model.binding = readBindingMode(in, root["binding"]);
  return model;
}

}  // namespace

}  // namespace hexflesh
