#pragma once
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/solver/SolverModel.h"

namespace hexflesh {

/// The sparse field the solver reads for one sliding surface (docs/solver.md, "slidingSurfaces"): the
/// leaves of the boundary stage's narrow-band level set (`<surface>.sdf.vdb`, float grid `distance`)
/// that meet the bounds of `points` grown by `margin`, copied value for value, in ascending order of
/// their origins. Its samples are the level set's voxel centres, so the solver's trilinear field is
/// the level set's own trilinear interpolant (resampling it finer would add samples, not accuracy).
/// Its background is the level set's. The result depends on the file alone, not on threads.
/// @param[in] path          the .vdb file
/// @param[in] boundaryKey   the boundary stage key its `input_hash` metadata must equal
/// @param[in] name          the surface name (the result's name, and for messages)
/// @param[in] points        #P positions (mm) of the nodes that slide on it, at least one
/// @param[in] margin        mm added around the points' bounds, ≥ 0
/// Throws Error naming the file if it cannot be read, has no `distance` grid, was made from other inputs,
/// is not on an axis-aligned uniform grid, or has no leaf within the bounds.
solver::SlidingSurfaceField readSlidingField(const std::filesystem::path& path, const std::string& boundaryKey,
                                             const std::string& name, const std::vector<std::array<double, 3>>& points,
                                             double margin);

/// The bounds of positions: lowest and highest coordinate per axis (the first point's for none).
struct PointBounds {
  std::array<double, 3> lo{}, hi{};
  static PointBounds of(const std::vector<std::array<double, 3>>& points);
};

/// The field of one sliding surface of the model joined from chunks (assemble --join): the chunks' level
/// sets (`chunkFiles`, each chunk's `<surface>.sdf.vdb`, named in messages by `labels`) merged leaf by
/// leaf as hexflesh-merge merges them (mergeFloatGridFiles), then readSlidingField's selection with
/// `bounds`, the union of the chunks' sliding nodes' bounds: the field one assemble of the whole grid
/// reads.
solver::SlidingSurfaceField mergedSlidingField(const std::vector<std::filesystem::path>& chunkFiles,
                                               const std::vector<std::string>& labels, const std::string& boundaryKey,
                                               const std::string& name, const PointBounds& bounds, double margin);

}  // namespace hexflesh
