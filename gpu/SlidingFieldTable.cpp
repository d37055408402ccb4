#include "hexflesh/solver/SlidingFieldTable.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

// Brick origins farther than this from 0 would overflow the relative indices of the kernels.
constexpr std::int32_t kMaxSampleIndex = std::int32_t{1} << 28;

}  // namespace

std::string slidingFieldProblem(const SlidingSurfaceField& field) {
  for (int axis = 0; axis < 3; ++axis) {
    if (!(field.spacing[axis] > 0) || !std::isfinite(field.spacing[axis])) return "has a spacing that is not positive";
    if (!std::isfinite(field.origin[axis])) return "has an origin that is not finite";
  }
  if (!std::isfinite(field.background)) return "has a background that is not finite";
  const std::size_t bricks = field.brickOrigin.size();
  if (bricks == 0) return "has no bricks";
  if (field.values.size() != bricks * std::size_t(kBrickSamples))
    return fmt::format("has {} values for {} bricks of {} samples", field.values.size(), bricks, kBrickSamples);
  std::array<std::int64_t, 3> low{}, high{};
  for (std::size_t b = 0; b < bricks; ++b) {
    const auto& origin = field.brickOrigin[b];
    for (int axis = 0; axis < 3; ++axis) {
      if (origin[axis] % kBrickEdge != 0 || std::abs(origin[axis]) > kMaxSampleIndex)
        return fmt::format("brick {} starts at sample ({}, {}, {}): each index must be a multiple of {} within ±{}", b,
                           origin[0], origin[1], origin[2], kBrickEdge, kMaxSampleIndex);
      low[axis] = b == 0 ? origin[axis] : std::min<std::int64_t>(low[axis], origin[axis]);
      high[axis] = b == 0 ? origin[axis] : std::max<std::int64_t>(high[axis], origin[axis]);
    }
    if (b > 0 && !(field.brickOrigin[b - 1] < origin))
      return fmt::format("brick {} does not follow brick {} in ascending (x, y, z) order", b, b - 1);
  }
  std::int64_t table = 1;
  for (int axis = 0; axis < 3; ++axis) table *= (high[axis] - low[axis]) / kBrickEdge + 1;
  if (table > kMaxFieldTableBricks)
    return fmt::format("has bricks spread over a box of {} bricks, more than the {} the solver takes", table,
                       kMaxFieldTableBricks);
  for (std::size_t v = 0; v < field.values.size(); ++v)
    if (!std::isfinite(field.values[v]))
      return fmt::format("has a value that is not finite in brick {}", v / kBrickSamples);
  return "";
}

SlidingFieldTable buildSlidingFieldTable(const SlidingSurfaceField& field) {
  const std::string problem = slidingFieldProblem(field);
  if (!problem.empty()) throw Error(fmt::format("sliding surface '{}' {}", field.name, problem));
  SlidingFieldTable table;
  std::array<std::int32_t, 3> last = field.brickOrigin.front();
  table.firstSample = last;
  for (const auto& origin : field.brickOrigin)
    for (int axis = 0; axis < 3; ++axis) {
      table.firstSample[axis] = std::min(table.firstSample[axis], origin[axis]);
      last[axis] = std::max(last[axis], origin[axis]);
    }
  for (int axis = 0; axis < 3; ++axis)
    table.brickCounts[axis] = (last[axis] - table.firstSample[axis]) / kBrickEdge + 1;
  table.brickTable.assign(std::size_t(table.brickCounts[0]) * table.brickCounts[1] * table.brickCounts[2], -1);
  for (std::size_t b = 0; b < field.brickOrigin.size(); ++b) {
    std::size_t entry = 0;
    for (int axis = 0; axis < 3; ++axis)
      entry = entry * std::size_t(table.brickCounts[axis]) +
              std::size_t((field.brickOrigin[b][axis] - table.firstSample[axis]) / kBrickEdge);
    table.brickTable[entry] = std::int32_t(b);
  }
  return table;
}

DistanceFieldView fieldView(const SlidingSurfaceField& field, const SlidingFieldTable& table) {
  DistanceFieldView view;
  for (int axis = 0; axis < 3; ++axis) {
    view.spacing[axis] = static_cast<float>(field.spacing[axis]);
    view.brickCounts[axis] = table.brickCounts[axis];
  }
  view.brickTable = table.brickTable.data();
  view.values = field.values.data();
  view.background = field.background;
  return view;
}

SlidingAnchor slidingAnchorAt(const SlidingSurfaceField& field, const SlidingFieldTable& table,
                              const std::array<double, 3>& position, Vec3* offset) {
  SlidingAnchor anchor;
  for (int axis = 0; axis < 3; ++axis) {
    const double first = field.origin[axis] + table.firstSample[axis] * field.spacing[axis];
    const double local = (position[axis] - first) / field.spacing[axis];
    const std::int32_t last = table.brickCounts[axis] * kBrickEdge - 2;
    anchor.cell[axis] = static_cast<std::int32_t>(std::clamp(std::floor(local), 0.0, double(last)));
    (*offset)[axis] = static_cast<float>(position[axis] - (first + anchor.cell[axis] * field.spacing[axis]));
  }
  return anchor;
}

float restDistance(const SlidingSurfaceField& field, const SlidingFieldTable& table,
                   const std::array<double, 3>& position) {
  Vec3 offset;
  const SlidingAnchor anchor = slidingAnchorAt(field, table, position, &offset);
  return sampleDistanceNear(fieldView(field, table), anchor.cell, offset, nullptr);
}

}  // namespace hexflesh::solver
