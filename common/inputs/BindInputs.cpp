#include "hexflesh/inputs/BindInputs.h"

#include <tbb/parallel_for.h>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {

std::vector<SurfaceMesh> loadVisualSurfaces(const ModelDescription& model) {
  std::vector<SurfaceMesh> meshes(model.visualSurfaces.size());
  tbb::parallel_for(std::size_t{0}, meshes.size(), [&](std::size_t s) {
    const std::string& name = model.visualSurfaces[s];
    meshes[s] = loadSurfaceMesh(model.surface(name).file, name);
  });
  return meshes;
}

std::string hashBindInputs(const ModelDescription& model) {
  Hasher hasher;
  hasher.text("bind").text(kVersion).text(hashVoxeliseInputs(model, ChunkSpec{}));
  for (const auto& name : model.visualSurfaces) hasher.text(name).text(hashInputFile(model.surface(name).file));
  // Only a non-default mode enters the key, so element binding keeps the key it always had.
  if (model.binding == BindingMode::Blended) hasher.text("binding: blended");
  return hasher.hex();
}

}  // namespace hexflesh
