#include "hexflesh/inputs/VoxeliseInputs.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "hexflesh/Version.h"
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

}  // namespace

std::vector<const SurfaceMesh*> VoxeliseInputs::meshPointers() const {
  std::vector<const SurfaceMesh*> pointers;
  for (const auto& mesh : meshes) pointers.push_back(&mesh);
  return pointers;
}

VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model) {
  const std::vector<std::string> names = boundingSurfaces(model);
  VoxeliseInputs inputs;
  inputs.meshes.resize(names.size());
  tbb::parallel_for(std::size_t{0}, names.size(), [&](std::size_t s) {
    inputs.meshes[s] = loadSurfaceMesh(model.surface(names[s]).file, names[s]);
    requireClosed(inputs.meshes[s]);
  });
  for (const auto& volume : model.volumes) {
    VolumeBounds bounds{volume.name, volume.level, {}};
    for (const auto& surface : volume.surfaces)
      bounds.surfaces.push_back(int(std::find(names.begin(), names.end(), surface) - names.begin()));
    inputs.volumes.push_back(std::move(bounds));
  }
  return inputs;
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
    for (const auto& surface : volume.surfaces) hasher.text(surface);
  }
  for (const auto& name : boundingSurfaces(model)) {
    const std::filesystem::path& file = model.surface(name).file;
    const std::string content = hashFile(file);
    hasher.text(name).text(content);
    if (meshHashes) meshHashes->emplace_back(file, content);
  }
  return hasher.hex();
}

}  // namespace hexflesh
