#pragma once
#include <string>
#include <vector>

namespace hexflesh {

/// A neo-Hookean material, W = μ/2 (Ī₁ − 3) + κ/2 (J − 1)², given by Young's modulus and Poisson's
/// ratio (the paper's Table 1) and a density. Units: MPa, g/mm³.
struct Material {
  std::string name;
  double youngsModulus = 0;  ///< E, MPa
  double poissonRatio = 0;   ///< ν, in (−1, 0.5)
  double density = 1.0e-3;   ///< ρ, g/mm³ (soft tissue ≈ water)

  /// Shear modulus μ = E / (2 (1 + ν)), MPa.
  double shearModulus() const { return youngsModulus / (2.0 * (1.0 + poissonRatio)); }
  /// Bulk modulus κ = E / (3 (1 − 2ν)), MPa.
  double bulkModulus() const { return youngsModulus / (3.0 * (1.0 - 2.0 * poissonRatio)); }
};

/// The paper's Table 1 (stratum corneum, dermis, hypodermis, muscle, tendon; ν = 0.49), the default
/// tissue library that model.yaml may override or extend.
std::vector<Material> defaultTissueMaterials();

}  // namespace hexflesh
