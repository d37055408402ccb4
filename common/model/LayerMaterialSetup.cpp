#include "hexflesh/model/LayerMaterialSetup.h"

#include <fmt/core.h>

#include <algorithm>

#include "hexflesh/util/Error.h"

namespace hexflesh {

LayerMaterialSetup makeLayerMaterialSetup(const ModelDescription& description) {
  if (!description.layers) throw Error(fmt::format("{}: has no layers: section", description.file.string()));
  const LayersSpec& spec = *description.layers;
  LayerMaterialSetup setup;
  setup.materials = description.materials;
  const auto materialIndex = [&](const std::string& name) {
    for (std::size_t m = 0; m < setup.materials.size(); ++m)
      if (setup.materials[m].name == name) return int(m);
    throw Error(fmt::format("{}: no material named '{}'", description.file.string(), name));
  };
  for (const auto& volume : description.volumes) setup.volumeMaterial.push_back(materialIndex(volume.material));
  setup.carrier = description.volumeIndex(spec.volume);
  if (setup.carrier < 0)
    throw Error(fmt::format("{}: layers.volume: no volume named '{}'", description.file.string(), spec.volume));
  for (const auto& layer : spec.layers)
    setup.layers.push_back(
        {layer.name, materialIndex(layer.material), layer.startDepth, layer.startDepth + layer.thickness});
  if (spec.epidermis) {
    setup.epidermisMaterial = materialIndex(spec.epidermis->material);
    setup.epidermisThickness = spec.epidermis->thickness;
  }
  return setup;
}

double LayerMaterialSetup::deepestLayerEnd() const {
  double deepest = 0;
  for (const auto& layer : layers) deepest = std::max(deepest, layer.endDepth);
  return deepest;
}

}  // namespace hexflesh
