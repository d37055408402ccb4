#pragma once
// From a sliding surface's stored bricks (SlidingSurfaceField) to what the kernels read: a dense table
// of brick indices over the bricks' bounding box, the view over it, and each sliding node's anchor.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/solver/DistanceField.h"
#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::solver {

/// Bricks a field's table may span: 64 Mi entries (256 MB of indices), which bounds what a damaged
/// model.h5 can make the solver allocate; a face at 0.1 mm needs a few hundred thousand.
inline constexpr std::int64_t kMaxFieldTableBricks = std::int64_t{1} << 26;

/// Why `field` cannot be read (its bricks not on multiples of 8, not in ascending order, too far
/// apart for the table, values not B × 512 or not finite, a spacing not positive), or "" if it can.
std::string slidingFieldProblem(const SlidingSurfaceField& field);

/// The brick table over the bounding box of `field`'s bricks (the field must have no problem).
struct SlidingFieldTable {
  std::array<std::int32_t, 3> firstSample{0, 0, 0};  ///< field sample index of the table's relative (0, 0, 0)
  std::array<std::int32_t, 3> brickCounts{0, 0, 0};  ///< bricks per axis
  std::vector<std::int32_t> brickTable;             ///< (x · counts[1] + y) · counts[2] + z: brick index, −1 for none
};
SlidingFieldTable buildSlidingFieldTable(const SlidingSurfaceField& field);

/// The kernels' view of `field` through `table`, pointing into both (they must outlive it).
DistanceFieldView fieldView(const SlidingSurfaceField& field, const SlidingFieldTable& table);

/// The anchor of a sliding node at rest position `position` (mm): the table cell that holds it (clamped
/// into the table) and, in `offset`, the position relative to that cell's lowest sample, formed in double.
SlidingAnchor slidingAnchorAt(const SlidingSurfaceField& field, const SlidingFieldTable& table,
                              const std::array<double, 3>& position, Vec3* offset);

/// The field's value at `position` as the node kernel interpolates it for a node resting there.
float restDistance(const SlidingSurfaceField& field, const SlidingFieldTable& table,
                   const std::array<double, 3>& position);

}  // namespace hexflesh::solver
