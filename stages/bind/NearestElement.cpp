#include "hexflesh/bind/NearestElement.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr int kTileVoxels = kTileSize * kTileSize * kTileSize;

double centre(const GridFrame& frame, int axis, std::int64_t index) {
  return frame.origin[axis] + (double(index) + 0.5) * frame.voxelSize[axis];
}

}  // namespace

struct NearestElement::Best {
  double squaredDistance = std::numeric_limits<double>::infinity();
  Found found;
  void offer(double d2, std::int32_t id, std::int64_t i, std::int64_t j, std::int64_t k) {
    if (d2 < squaredDistance || (d2 == squaredDistance && id < found.element)) {
      squaredDistance = d2;
      found = {id, {std::int32_t(i), std::int32_t(j), std::int32_t(k)}};
    }
  }
};

NearestElement::NearestElement(const GridFrame& frame, const std::vector<std::int32_t>& elementIndex) : frame_(frame) {
  for (int a = 0; a < 3; ++a) tiles_[a] = frame.tiles(a);
  tileBlock_.assign(std::size_t(tiles_[0]) * tiles_[1] * tiles_[2], -1);
  if (elementIndex.size() % 3)
    throw Error(fmt::format("element grid indices: {} values are no rows of 3", elementIndex.size()));
  const std::size_t count = count_ = elementIndex.size() / 3;
  if (count > 0) {
    lo_.fill(std::numeric_limits<std::int64_t>::max());
    hi_.fill(std::numeric_limits<std::int64_t>::min());
  }
  const auto tileOf = [&](const std::int32_t* v) -> std::int32_t& {
    return tileBlock_[(std::size_t(v[0] / kTileSize) * tiles_[1] + v[1] / kTileSize) * tiles_[2] + v[2] / kTileSize];
  };
  // Blocks are numbered in the order their tiles first appear, and allocated once: growing the block
  // store tile by tile would copy it over and over.
  std::int32_t blocks = 0;
  for (std::size_t e = 0; e < count; ++e) {
    const std::int32_t* v = &elementIndex[3 * e];
    for (int a = 0; a < 3; ++a) {
      if (v[a] < 0 || v[a] >= frame.voxels[a])
        throw Error(fmt::format("element {} at voxel ({}, {}, {}) lies outside the grid of {} x {} x {} voxels", e,
                                v[0], v[1], v[2], frame.voxels[0], frame.voxels[1], frame.voxels[2]));
      lo_[a] = std::min<std::int64_t>(lo_[a], v[a]);
      hi_[a] = std::max<std::int64_t>(hi_[a], v[a]);
    }
    std::int32_t& block = tileOf(v);
    if (block < 0) block = blocks++;
  }
  blocks_.assign(std::size_t(blocks) * kTileVoxels, -1);
  for (std::size_t e = 0; e < count; ++e) {
    const std::int32_t* v = &elementIndex[3 * e];
    std::int32_t& slot = blocks_[std::size_t(tileOf(v)) * kTileVoxels +
                                 ((v[0] % kTileSize) * kTileSize + v[1] % kTileSize) * kTileSize + v[2] % kTileSize];
    if (slot >= 0) throw Error(fmt::format("elements {} and {} share voxel ({}, {}, {})", slot, e, v[0], v[1], v[2]));
    slot = std::int32_t(e);
  }
}

void NearestElement::visitBox(const Eigen::Vector3d& point, std::array<std::int64_t, 3> lo,
                              std::array<std::int64_t, 3> hi, Best& best) const {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(lo[a], lo_[a]);
    hi[a] = std::min(hi[a], hi_[a]);
    if (lo[a] > hi[a]) return;
  }
  for (std::int64_t ti = lo[0] / kTileSize; ti <= hi[0] / kTileSize; ++ti)
    for (std::int64_t tj = lo[1] / kTileSize; tj <= hi[1] / kTileSize; ++tj)
      for (std::int64_t tk = lo[2] / kTileSize; tk <= hi[2] / kTileSize; ++tk) {
        const std::int32_t block =
            tileBlock_[(std::size_t(ti) * tiles_[1] + std::size_t(tj)) * tiles_[2] + std::size_t(tk)];
        if (block < 0) continue;
        const std::int32_t* ids = blocks_.data() + std::size_t(block) * kTileVoxels;
        const std::int64_t i0 = std::max(lo[0], ti * kTileSize), i1 = std::min(hi[0], ti * kTileSize + kTileSize - 1);
        const std::int64_t j0 = std::max(lo[1], tj * kTileSize), j1 = std::min(hi[1], tj * kTileSize + kTileSize - 1);
        const std::int64_t k0 = std::max(lo[2], tk * kTileSize), k1 = std::min(hi[2], tk * kTileSize + kTileSize - 1);
        for (std::int64_t i = i0; i <= i1; ++i) {
          const double dx = centre(frame_, 0, i) - point.x();
          for (std::int64_t j = j0; j <= j1; ++j) {
            const double dy = centre(frame_, 1, j) - point.y();
            const std::int32_t* row = ids + ((i % kTileSize) * kTileSize + j % kTileSize) * kTileSize;
            for (std::int64_t k = k0; k <= k1; ++k) {
              const std::int32_t id = row[k % kTileSize];
              if (id < 0) continue;
              const double dz = centre(frame_, 2, k) - point.z();
              best.offer(dx * dx + dy * dy + dz * dz, id, i, j, k);
            }
          }
        }
      }
}

std::int32_t NearestElement::elementAt(const std::array<std::int64_t, 3>& voxel) const {
  for (int a = 0; a < 3; ++a)
    if (voxel[a] < lo_[a] || voxel[a] > hi_[a]) return -1;
  const std::int32_t block =
      tileBlock_[(std::size_t(voxel[0] / kTileSize) * tiles_[1] + std::size_t(voxel[1] / kTileSize)) * tiles_[2] +
                 std::size_t(voxel[2] / kTileSize)];
  if (block < 0) return -1;
  return blocks_[std::size_t(block) * kTileVoxels +
                 std::size_t((voxel[0] % kTileSize) * kTileSize + voxel[1] % kTileSize) * kTileSize +
                 std::size_t(voxel[2] % kTileSize)];
}

NearestElement::Found NearestElement::find(const Eigen::Vector3d& point) const {
  if (count_ == 0) return {};
  // The first shell is the voxel holding the point, or the nearest voxel of the elements' bounds to it:
  // the stopping test below holds for any start voxel, and a far point then starts where elements are.
  std::array<std::int64_t, 3> start;
  for (int a = 0; a < 3; ++a) {
    const double cell = std::floor((point[a] - frame_.origin[a]) / frame_.voxelSize[a]);
    start[a] = std::int64_t(std::clamp(cell, double(lo_[a]), double(hi_[a])));
  }
  Best best;
  for (std::int64_t r = 0;; ++r) {
    const auto& s = start;
    if (r == 0) {
      visitBox(point, s, s, best);
    } else {
      // The shell of Chebyshev radius r, as six disjoint faces: two of x, two of y without the x
      // edges, two of z without the x and y edges.
      for (const std::int64_t x : {s[0] - r, s[0] + r})
        visitBox(point, {x, s[1] - r, s[2] - r}, {x, s[1] + r, s[2] + r}, best);
      for (const std::int64_t y : {s[1] - r, s[1] + r})
        visitBox(point, {s[0] - r + 1, y, s[2] - r}, {s[0] + r - 1, y, s[2] + r}, best);
      for (const std::int64_t z : {s[2] - r, s[2] + r})
        visitBox(point, {s[0] - r + 1, s[1] - r + 1, z}, {s[0] + r - 1, s[1] + r - 1, z}, best);
    }
    // The unvisited voxels of the bounds lie beyond the shell along some axis, in up to six boxes. No
    // centre in a box is closer than the box of their centres; the distance to it is summed from the
    // same differences find() squares, and rounding is monotone, so a centre there can not compare
    // below this bound: stopping when the bound exceeds the best (ties included) is exact.
    double bound = std::numeric_limits<double>::infinity();
    bool unvisited = false;
    for (int a = 0; a < 3; ++a)
      for (const int side : {-1, 1}) {
        std::array<std::int64_t, 3> lo = lo_, hi = hi_;
        if (side > 0) {
          lo[a] = s[a] + r + 1;
          if (lo[a] > hi_[a]) continue;
        } else {
          hi[a] = s[a] - r - 1;
          if (hi[a] < lo_[a]) continue;
        }
        unvisited = true;
        double d2 = 0;
        for (int b = 0; b < 3; ++b) {
          const double low = centre(frame_, b, lo[b]) - point[b], high = centre(frame_, b, hi[b]) - point[b];
          const double d = low > 0 ? low : (high < 0 ? high : 0.0);
          d2 += d * d;
        }
        bound = std::min(bound, d2);
      }
    if (!unvisited || bound > best.squaredDistance) return best.found;
  }
}

}  // namespace hexflesh
