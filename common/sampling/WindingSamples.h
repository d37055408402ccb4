#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/scene/RayScene.h"
#include "hexflesh/winding/WindingNumberTree.h"
#include "hexflesh/winding/WindingRim.h"

namespace hexflesh {

/// Winding numbers within this of ½ are evaluated sample by sample: it covers the far-field
/// approximation's error (below 5e-3 at β = 2, tested) with room to spare.
inline constexpr double kWindingMargin = 0.01;

/// One sample line of a surface whose inside the winding number decides.
struct WindingLine {
  const GridFrame& frame;
  int axis;                       ///< the ray axis
  std::array<double, 3> origin;   ///< the line's coordinates across the rays (origin[axis] unused)
  double rayStart;                ///< where the scene's rays start along the axis, as for `crossings`
  const std::vector<Crossing>& crossings;  ///< the line's crossings, every surface, sorted by t
  std::int32_t surface;
};

/// Which samples kFirst … kEnd − 1 of the line (global sample indices along the ray axis, voxel k / n,
/// sample k % n) lie inside the surface: w ≥ ½. inside[k − kFirst] is set to 1 for those.
///
/// The surface's crossings cut the line into pieces on which w is continuous. On each, w is evaluated
/// at the piece's middle sample; where the rim bound (WindingRim) shows that w cannot reach ½ across
/// the piece, the whole piece takes that side, else it is halved. A surface without a rim has w
/// constant on each piece and 0 on the two that reach infinity. The pieces and their middles are those
/// of the whole grid line, whatever part of it is asked for: every sample gets the same answer in any
/// chunk. Returns the number of winding numbers evaluated.
std::int64_t windingInsideAlongLine(const WindingLine& line, const WindingNumberTree& tree, const WindingRim& rim,
                                    std::int64_t kFirst, std::int64_t kEnd, std::uint8_t* inside);

}  // namespace hexflesh
