#include "hexflesh/inputs/VoxeliseInputs.h"

#include <tbb/parallel_for.h>

#include <fmt/core.h>

#include <algorithm>

#include "hexflesh/Version.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {
namespace {

/// The surfaces that bound a volume, in the order model.yaml lists surfaces.
std::vector<std::string> boundingSurfaces(const ModelDescription& model) {
  std::vector<std::string> names;
  for (const auto& surface : model.surfaces)
    for (const auto& volume : model.volumes)
      if (std::count(volume.surfaces.begin(), volume.surfaces.end(), surface.name)) {
        names.push_back(surface.name);
        break;
      }
  return names;
}

/// The meshes of `names`, loaded in parallel, and their ray scene; with their defects if `checkDefects`.
VoxeliseInputs loadBoundingMeshes(const ModelDescription& model, const std::vector<std::string>& names,
                                  bool checkDefects) {
  VoxeliseInputs inputs;
  inputs.meshes.resize(names.size());
  if (checkDefects) inputs.defects.resize(names.size());
  const auto firstVolume = [&](const std::string& surface) {
    for (const auto& volume : model.volumes)
      if (std::count(volume.surfaces.begin(), volume.surfaces.end(), surface)) return volume.name;
    return std::string();
  };
  tbb::parallel_for(std::size_t{0}, names.size(), [&](std::size_t s) {
    try {
      inputs.meshes[s] = loadSurfaceMesh(model.surface(names[s]).file, names[s]);
    } catch (const Error& error) {
      throw Error(fmt::format("volume '{}': {}", firstVolume(names[s]), error.what()));
    }
  });
  inputs.scene = std::make_unique<RayScene>(inputs.meshPointers());
  if (checkDefects)
    tbb::parallel_for(std::size_t{0}, names.size(),
                      [&](std::size_t s) { inputs.defects[s] = findMeshDefects(inputs.meshes[s], *inputs.scene, s); });
  return inputs;
}

/// The model's volumes with their surfaces as indices into `names`.
std::vector<VolumeBounds> volumeBounds(const ModelDescription& model, const std::vector<std::string>& names) {
  std::vector<VolumeBounds> volumes;
  for (const auto& volume : model.volumes) {
    VolumeBounds bounds{volume.name, volume.level, {}};
    for (const auto& surface : volume.surfaces)
      bounds.surfaces.push_back(int(std::find(names.begin(), names.end(), surface) - names.begin()));
    volumes.push_back(std::move(bounds));
  }
  return volumes;
}

}  // namespace

std::vector<const SurfaceMesh*> VoxeliseInputs::meshPointers() const {
  std::vector<const SurfaceMesh*> pointers;
  for (const auto& mesh : meshes) pointers.push_back(&mesh);
  return pointers;
}

VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model) {
  const std::vector<std::string> names = boundingSurfaces(model);
  VoxeliseInputs inputs = loadBoundingMeshes(model, names, /*checkDefects=*/true);
  const std::vector<VolumeBounds> volumes = volumeBounds(model, names);
  inputs.meshByWinding.assign(names.size(), false);
  std::vector<std::string> parityVolume(names.size());
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    const VolumeSpec& volume = model.volumes[v];
    const VolumeBounds& bounds = volumes[v];
    std::vector<std::string> unclean;
    for (int s : bounds.surfaces)
      if (!inputs.defects[std::size_t(s)].clean()) unclean.push_back(names[std::size_t(s)]);
    InsideTest test = volume.inside;
    std::string reason;
    if (test == InsideTest::Parity) {
      for (int s : bounds.surfaces)
        if (!inputs.defects[std::size_t(s)].topology.closed())
          throw Error(fmt::format(
              "{}: volume '{}' asks for inside: parity, but its surface '{}' is not closed ({} boundary edges in {} "
              "holes, {} non-manifold edges); use inside: winding (or auto) for a surface that is open",
              inputs.meshes[std::size_t(s)].file.string(), volume.name, names[std::size_t(s)],
              inputs.defects[std::size_t(s)].topology.boundaryEdges, inputs.defects[std::size_t(s)].topology.holes,
              inputs.defects[std::size_t(s)].topology.nonManifoldEdges));
      reason = "inside: parity";
    } else if (test == InsideTest::Winding) {
      reason = "inside: winding";
    } else if (unclean.empty()) {
      test = InsideTest::Parity;
      reason = "auto: every surface is clean";
    } else {
      test = InsideTest::Winding;
      reason = fmt::format("auto: surface '{}' is not clean", unclean.front());
    }
    for (int s : bounds.surfaces) {
      if (test == InsideTest::Winding)
        inputs.meshByWinding[std::size_t(s)] = true;
      else
        parityVolume[std::size_t(s)] = volume.name;
    }
    inputs.volumeInside.push_back(test);
    inputs.insideReason.push_back(reason);
  }
  inputs.volumes = volumes;
  // A surface is crossed once per line for every volume it bounds: one test decides it for all.
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    if (inputs.volumeInside[v] != InsideTest::Parity) continue;
    for (int s : inputs.volumes[v].surfaces) {
      if (!inputs.meshByWinding[std::size_t(s)]) continue;
      if (model.volumes[v].inside == InsideTest::Parity)
        throw Error(
            fmt::format("{}: surface '{}' bounds volume '{}' (inside: parity) and a volume whose inside is "
                        "decided by winding numbers; give both the same inside test",
                        inputs.meshes[std::size_t(s)].file.string(), names[std::size_t(s)], model.volumes[v].name));
      inputs.volumeInside[v] = InsideTest::Winding;
      inputs.insideReason[v] =
          fmt::format("auto: surface '{}' is decided by winding numbers for another volume", names[std::size_t(s)]);
    }
  }
  return inputs;
}

VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model, const VoxelModel& voxelised) {
  if (voxelised.volumeNames.size() != model.volumes.size() || voxelised.volumeByWinding.size() != model.volumes.size())
    throw Error(fmt::format("elements.h5 holds {} volumes and the model {}: run hexflesh-voxelise again",
                            voxelised.volumeNames.size(), model.volumes.size()));
  for (std::size_t v = 0; v < model.volumes.size(); ++v)
    if (voxelised.volumeNames[v] != model.volumes[v].name)
      throw Error(fmt::format("elements.h5's volume {} is '{}', the model's '{}': run hexflesh-voxelise again", v,
                              voxelised.volumeNames[v], model.volumes[v].name));
  const std::vector<std::string> names = boundingSurfaces(model);
  VoxeliseInputs inputs = loadBoundingMeshes(model, names, /*checkDefects=*/false);
  inputs.volumes = volumeBounds(model, names);
  inputs.meshByWinding.assign(names.size(), false);
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    const bool byWinding = voxelised.volumeByWinding[v] != 0;
    inputs.volumeInside.push_back(byWinding ? InsideTest::Winding : InsideTest::Parity);
    inputs.insideReason.push_back("as hexflesh-voxelise decided (elements.h5)");
    if (byWinding)
      for (int s : inputs.volumes[v].surfaces) inputs.meshByWinding[std::size_t(s)] = true;
  }
  return inputs;
}

SurfaceWindings buildSurfaceWindings(const VoxeliseInputs& inputs) {
  return SurfaceWindings(inputs.meshPointers(), inputs.meshByWinding);
}

std::string hashVoxeliseInputs(const ModelDescription& model, const ChunkSpec& chunk,
                               std::vector<std::pair<std::filesystem::path, std::string>>* meshHashes) {
  Hasher hasher;
  hasher.text("voxelise").text(kVersion);
  for (int a = 0; a < 3; ++a) hasher.number(model.grid.voxelSize[a]);
  hasher.number(std::int64_t{model.grid.samplesPerAxis}).number(model.grid.minInsideFraction);
  hasher.number(std::int64_t{model.grid.origin.has_value()});
  if (model.grid.origin)
    for (double c : *model.grid.origin) hasher.number(c);
  hasher.number(std::int64_t{chunk.index}).number(std::int64_t{chunk.count});
  for (const auto& volume : model.volumes) {
    hasher.text(volume.name).number(std::int64_t{volume.level});
    // auto follows from the meshes, hashed below; the key of a model that names no test is as before.
    if (volume.inside != InsideTest::Auto) hasher.text("inside").text(insideTestName(volume.inside));
    for (const auto& surface : volume.surfaces) hasher.text(surface);
  }
  for (const auto& name : boundingSurfaces(model)) {
    const std::filesystem::path& file = model.surface(name).file;
    const std::string content = hashInputFile(file);
    hasher.text(name).text(content);
    if (meshHashes) meshHashes->emplace_back(file, content);
  }
  return hasher.hex();
}

}  // namespace hexflesh
