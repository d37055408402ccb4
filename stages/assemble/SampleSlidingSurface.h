#pragma once
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/solver/SolverModel.h"

namespace hexflesh {

/// Resamples a sliding surface's narrow-band level set (`<surface>.sdf.vdb` of the boundary stage,
/// float grid `distance`) into the dense box the solver reads (docs/solver.md, "Sliding surfaces"):
/// trilinear samples at origin + (i, j, k) ∘ spacing over the bounds of `points` grown by `margin` on
/// every side. Each sample is a pure function of its index, so the result does not depend on threads.
/// @param[in] path          the .vdb file
/// @param[in] boundaryKey   the boundary stage key its `input_hash` metadata must equal
/// @param[in] name          the surface name (the result's name, and for messages)
/// @param[in] points        #P positions (mm) of the nodes that slide on it, at least one
/// @param[in] spacing       mm between samples, > 0
/// @param[in] margin        mm added around the points' bounds, ≥ 0
/// Throws Error naming the file if it cannot be read, has no `distance` grid, or was made from other inputs.
solver::SlidingSurfaceGrid sampleSlidingSurface(const std::filesystem::path& path, const std::string& boundaryKey,
                                                const std::string& name,
                                                const std::vector<std::array<double, 3>>& points, double spacing,
                                                double margin);

}  // namespace hexflesh
