#include "hexflesh/inputs/LayersInputs.h"

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/model/LayerMaterialSetup.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {

std::string hashLayersInputs(const ModelDescription& model, const ChunkSpec& chunk) {
  const LayerMaterialSetup layers = makeLayerMaterialSetup(model);
  const LayersSpec& spec = *model.layers;
  Hasher hasher;
  hasher.text("layers").text(kVersion).text(hashVoxeliseInputs(model, chunk)).text(spec.volume).text(spec.outerSurface);
  hasher.text(hashInputFile(model.surface(spec.outerSurface).file));
  for (const auto& material : layers.materials)
    hasher.text(material.name).number(material.youngsModulus).number(material.poissonRatio).number(material.density);
  for (const int m : layers.volumeMaterial) hasher.number(std::int64_t{m});
  for (const auto& layer : layers.layers)
    hasher.text(layer.name).number(std::int64_t{layer.material}).number(layer.startDepth).number(layer.endDepth);
  hasher.number(std::int64_t{layers.epidermisMaterial}).number(layers.epidermisThickness);
  return hasher.hex();
}

}  // namespace hexflesh
