#include "hexflesh/sampling/WindingSamples.h"

#include <algorithm>
#include <cmath>

namespace hexflesh {
namespace {

struct LineSamples {
  const WindingLine& line;
  int n;
  double coordinate(std::int64_t k) const { return line.frame.sampleCoordinate(line.axis, k / n, int(k % n)); }
  double t(std::int64_t k) const { return coordinate(k) - line.rayStart; }
  Eigen::Vector3d point(std::int64_t k) const {
    Eigen::Vector3d p(line.origin[0], line.origin[1], line.origin[2]);
    p[line.axis] = coordinate(k);
    return p;
  }
};

/// Classifies samples lo … hi (inclusive) of one piece by halving, as windingInsideAlongLine says.
void classifyPiece(const LineSamples& samples, const WindingNumberTree& tree, const WindingRim& rim,
                   std::int64_t lo, std::int64_t hi, std::int64_t kFirst, std::int64_t kEnd, std::uint8_t* inside,
                   std::int64_t& evaluations) {
  if (hi < kFirst || lo >= kEnd) return;
  const std::int64_t mid = lo + (hi - lo) / 2;
  const double w = tree(samples.point(mid));
  ++evaluations;
  const auto fill = [&](std::int64_t from, std::int64_t to, bool in) {
    if (!in) return;
    for (std::int64_t k = std::max(from, kFirst); k <= std::min(to, kEnd - 1); ++k) inside[k - kFirst] = 1;
  };
  if (lo == hi) return fill(lo, hi, w >= 0.5);
  const double margin = std::abs(w - 0.5) - kWindingMargin;
  if (margin > 0) {
    const Eigen::Vector3d low = samples.point(lo), high = samples.point(hi);
    const double length = high[samples.line.axis] - low[samples.line.axis];
    if (rim.gradientBound(low, high, margin / length) * length < margin) return fill(lo, hi, w >= 0.5);
  }
  classifyPiece(samples, tree, rim, lo, mid, kFirst, kEnd, inside, evaluations);
  classifyPiece(samples, tree, rim, mid + 1, hi, kFirst, kEnd, inside, evaluations);
}

}  // namespace

std::int64_t windingInsideAlongLine(const WindingLine& line, const WindingNumberTree& tree, const WindingRim& rim,
                                    std::int64_t kFirst, std::int64_t kEnd, std::uint8_t* inside) {
  const int n = line.frame.samplesPerAxis;
  const LineSamples samples{line, n};
  const std::int64_t gridEnd = std::int64_t(line.frame.voxels[line.axis]) * n;
  std::int64_t evaluations = 0;
  // The first sample after each crossing of the surface (after: its t is beyond the crossing's, as
  // for parity), found from an estimate and corrected, since t(k) rounds.
  std::vector<std::int64_t> starts{0};
  for (const Crossing& crossing : line.crossings) {
    if (crossing.surface != line.surface) continue;
    const double voxels = (crossing.t + line.rayStart - line.frame.origin[line.axis]) / line.frame.voxelSize[line.axis];
    std::int64_t k = std::clamp<std::int64_t>(std::int64_t(std::floor(voxels * n - 0.5)), 0, gridEnd);
    while (k > 0 && samples.t(k - 1) > crossing.t) --k;
    while (k < gridEnd && !(samples.t(k) > crossing.t)) ++k;
    starts.push_back(std::max(k, starts.back()));
  }
  starts.push_back(gridEnd);
  const std::size_t pieces = starts.size() - 1;
  for (std::size_t piece = 0; piece < pieces; ++piece) {
    const std::int64_t lo = starts[piece], hi = starts[piece + 1] - 1;
    if (hi < lo || hi < kFirst || lo >= kEnd) continue;
    if (rim.empty()) {
      // w is an integer, constant on the piece, and 0 on the pieces that reach infinity.
      if (piece == 0 || piece + 1 == pieces) continue;
      ++evaluations;
      if (tree(samples.point(lo + (hi - lo) / 2)) < 0.5) continue;
      for (std::int64_t k = std::max(lo, kFirst); k <= std::min(hi, kEnd - 1); ++k) inside[k - kFirst] = 1;
      continue;
    }
    classifyPiece(samples, tree, rim, lo, hi, kFirst, kEnd, inside, evaluations);
  }
  return evaluations;
}

}  // namespace hexflesh
