#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "hexflesh/assemble/AssembleModel.h"

namespace hexflesh {

/// What writeModelInp wrote, for the report.
struct InpStatistics {
  std::int64_t materials = 0;  ///< distinct (μ, κ, ρ): one *MATERIAL and *SOLID SECTION each
  std::int64_t bytes = 0;
};

/// Writes model.inp, a CalculiX / Abaqus input deck of `model` (docs/assemble.md): *NODE (ids from 1,
/// mm), *ELEMENT TYPE=C3D8R in the same corner order, element sets per dominant material, one material
/// per distinct (μ, κ, ρ) of the elements (*HYPERELASTIC, NEO HOOKE with C10 = μ/2, D1 = 2/κ; *DENSITY)
/// with its *SOLID SECTION, node sets of the rigid nodes (fixed by *BOUNDARY) and of the sliding nodes,
/// then one static step with gravity `gravity` (mm/ms², *DLOAD GRAV on every element; none if zero).
/// Everything before the line "*STEP" is the model definition. Lines are formatted in parallel blocks,
/// in a fixed order, so the file does not depend on the thread count.
/// Throws Error naming the file if it cannot be written.
InpStatistics writeModelInp(const std::filesystem::path& path, const AssembledModel& model,
                            const std::array<double, 3>& gravity, const std::string& heading);

}  // namespace hexflesh
