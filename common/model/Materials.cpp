#include "hexflesh/model/Materials.h"

namespace hexflesh {

std::vector<Material> defaultTissueMaterials() {
  return {
      {"stratum_corneum", 48.0, 0.49, 1.0e-3}, {"dermis", 0.0814, 0.49, 1.0e-3}, {"hypodermis", 0.034, 0.49, 1.0e-3},
      {"muscle", 0.5, 0.49, 1.0e-3},           {"tendon", 24.0, 0.49, 1.0e-3},
  };
}

}  // namespace hexflesh
