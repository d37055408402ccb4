#pragma once
#include <string>
#include <vector>

#include "hexflesh/model/Materials.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// A layer as the computation sees it: a depth range and the column of its material.
struct LayerBand {
  std::string name;
  int material = 0;       ///< index into LayerMaterialSetup::materials
  double startDepth = 0;  ///< mm
  double endDepth = 0;    ///< mm, startDepth + thickness (exclusive)
};

/// What computeLayerMaterials needs besides the geometry: the materials (the columns of the weight
/// table), each volume's material, the carrying volume, the layers and the epidermis.
struct LayerMaterialSetup {
  std::vector<Material> materials;  ///< #M
  std::vector<int> volumeMaterial;  ///< #volumes, index into materials
  int carrier = 0;                  ///< volume index of the level-0 volume that carries the layers
  std::vector<LayerBand> layers;    ///< ≤ 64
  int epidermisMaterial = -1;       ///< index into materials, or −1 for no epidermis
  double epidermisThickness = 0;    ///< t, mm
  /// Deepest depth any layer reaches, mm (the distance grid's band must exceed it).
  double deepestLayerEnd() const;
};

/// The setup of a model description's `layers:` section: every material of the description (Table 1
/// defaults and the file's own) as the columns, in the description's order. Throws Error naming the
/// file if it has no `layers:` section.
LayerMaterialSetup makeLayerMaterialSetup(const ModelDescription& description);

}  // namespace hexflesh
