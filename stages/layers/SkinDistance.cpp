#include "hexflesh/layers/SkinDistance.h"

#include <fmt/core.h>
#include <openvdb/math/Proximity.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <unordered_map>
#include <vector>

#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {
namespace {

openvdb::Vec3d toVdb(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The point of triangle (a, b, c) closest to p.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  openvdb::Vec3d barycentric;
  const openvdb::Vec3d q =
      openvdb::math::closestPointOnTriangleToPoint(toVdb(a), toVdb(b), toVdb(c), toVdb(p), barycentric);
  return {q[0], q[1], q[2]};
}

}  // namespace

namespace {

/// Voxels of the distance grid are handled in blocks of 8³, laid out like OpenVDB leaves (offset
/// 64 x + 8 y + z), so that a finished block becomes a leaf by copying.
constexpr int kBlockSide = 8;
constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

std::uint64_t blockKey(const openvdb::Coord& block) {
  constexpr std::int64_t kBias = 1 << 20;  // block coordinates within ±2²⁰ (±8.4 million voxels)
  return (std::uint64_t(block[0] + kBias) << 42) | (std::uint64_t(block[1] + kBias) << 21) |
         std::uint64_t(block[2] + kBias);
}

openvdb::Coord blockOf(const openvdb::Coord& voxel) { return {voxel[0] >> 3, voxel[1] >> 3, voxel[2] >> 3}; }

int offsetInBlock(const openvdb::Coord& voxel) {
  return ((voxel[0] & 7) << 6) | ((voxel[1] & 7) << 3) | (voxel[2] & 7);
}

/// The narrow band of distances to a surface, grown outward from the voxels next to it.
///
/// Round 1 (seeds): every voxel whose centre lies within one voxel edge of a triangle gets the exact
/// distance to the closest triangle, from all triangles within that reach. Round r > 1: every voxel
/// not yet set, next to a voxel set in round r − 1, takes the closest of the triangles that its set
/// neighbours found closest (the surface's closest point moves little from one voxel to the next),
/// improved by walking the mesh to a vertex-adjacent triangle while that is closer (triangles smaller
/// than a voxel would otherwise be skipped where the closest points of neighbouring voxels spread
/// apart, inside a convex surface), and joins the band if it lies within the band on its side of the
/// surface. Each round reads only earlier rounds, so the band is the same for any thread count.
class DistanceBand {
 public:
  DistanceBand(const SurfaceMesh& surface, const std::array<double, 3>& origin, double spacing, double insideWidth,
               double outsideWidth, int growthRounds, const SkinDistance::Region& keep)
      : surface_(surface),
        origin_(origin),
        spacing_(spacing),
        insideWidth_(insideWidth),
        outsideWidth_(outsideWidth),
        keep_(keep),
        grown_(widened(keep, growthRounds)) {
    indexTriangleRings();
    seed();
    for (int round = 2; round <= growthRounds + 1 && grow(std::uint8_t(round)); ++round) {
    }
  }

  /// The band as an OpenVDB grid: signed distances, negative on the side the triangles face away from.
  openvdb::FloatGrid::Ptr toGrid(float background) const {
    auto grid = openvdb::FloatGrid::create(background);
    auto& tree = grid->tree();
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Block& block = blocks_[b];
      if (!block.setCount) continue;
      auto* leaf = tree.touchLeaf(openvdb::Coord(block.origin[0] * 8, block.origin[1] * 8, block.origin[2] * 8));
      for (int v = 0; v < kBlockVoxels; ++v)
        if (block.round[v] && contains(keep_, leaf->offsetToGlobalCoord(openvdb::Index(v))))
          leaf->setValueOn(openvdb::Index(v), block.value[v]);
    }
    tree.prune();
    return grid;
  }

 private:
  struct Block {
    openvdb::Coord origin;  ///< block coordinate (voxel coordinate / 8)
    std::int32_t setCount = 0;
    std::vector<std::uint16_t> fresh;  ///< offsets of the voxels set in the latest round, ascending
    float value[kBlockVoxels];
    std::int32_t triangle[kBlockVoxels];
    std::uint8_t round[kBlockVoxels];  ///< 0: not in the band (yet); r: joined in round r
  };
  struct Candidate {
    int offset;
    float value;
    std::int32_t triangle;
  };

  static bool contains(const SkinDistance::Region& region, const openvdb::Coord& voxel) {
    for (int a = 0; a < 3; ++a)
      if (voxel[a] < region.lo[std::size_t(a)] || voxel[a] > region.hi[std::size_t(a)]) return false;
    return true;
  }
  /// `region` grown by `voxels` on every side, without overflowing where it is unbounded.
  static SkinDistance::Region widened(const SkinDistance::Region& region, int voxels) {
    SkinDistance::Region wide = region;
    const std::int64_t low = std::numeric_limits<std::int32_t>::min(), high = std::numeric_limits<std::int32_t>::max();
    for (std::size_t a = 0; a < 3; ++a) {
      wide.lo[a] = std::int32_t(std::max<std::int64_t>(low, std::int64_t(region.lo[a]) - voxels));
      wide.hi[a] = std::int32_t(std::min<std::int64_t>(high, std::int64_t(region.hi[a]) + voxels));
    }
    return wide;
  }

  Eigen::Vector3d centre(const openvdb::Coord& voxel) const {
    return {origin_[0] + (voxel[0] + 0.5) * spacing_, origin_[1] + (voxel[1] + 0.5) * spacing_,
            origin_[2] + (voxel[2] + 0.5) * spacing_};
  }

  /// Squared distance from `point` to triangle t.
  double squaredDistance(const Eigen::Vector3d& point, std::int32_t t) const {
    const auto& tri = surface_.triangles[std::size_t(t)];
    return (point - closestPointOnTriangle(point, surface_.vertices[std::size_t(tri[0])],
                                           surface_.vertices[std::size_t(tri[1])],
                                           surface_.vertices[std::size_t(tri[2])]))
        .squaredNorm();
  }

  /// −1 if `point` lies behind triangle t (the side its normal points away from), else 1.
  double side(const Eigen::Vector3d& point, std::int32_t t) const {
    const auto& tri = surface_.triangles[std::size_t(t)];
    const Eigen::Vector3d& a = surface_.vertices[std::size_t(tri[0])];
    const Eigen::Vector3d& b = surface_.vertices[std::size_t(tri[1])];
    const Eigen::Vector3d& c = surface_.vertices[std::size_t(tri[2])];
    return (point - closestPointOnTriangle(point, a, b, c)).dot((b - a).cross(c - a)) < 0 ? -1.0 : 1.0;
  }

  std::int32_t blockIndex(const openvdb::Coord& block) const {
    const auto it = index_.find(blockKey(block));
    return it == index_.end() ? -1 : it->second;
  }

  /// For every triangle, the other triangles that share a vertex with it, ascending.
  void indexTriangleRings() {
    const std::size_t vertexCount = surface_.vertices.size();
    std::vector<std::int32_t> vertexStart(vertexCount + 1, 0);
    for (const auto& t : surface_.triangles)
      for (const auto v : t) ++vertexStart[std::size_t(v) + 1];
    for (std::size_t v = 0; v < vertexCount; ++v) vertexStart[v + 1] += vertexStart[v];
    std::vector<std::int32_t> vertexTriangles(std::size_t(vertexStart.back()));
    std::vector<std::int32_t> next(vertexStart.begin(), vertexStart.end() - 1);
    for (std::size_t t = 0; t < surface_.triangles.size(); ++t)
      for (const auto v : surface_.triangles[t]) vertexTriangles[std::size_t(next[std::size_t(v)]++)] = std::int32_t(t);
    ringStart_.assign(1, 0);
    std::vector<std::int32_t> ring;
    for (std::size_t t = 0; t < surface_.triangles.size(); ++t) {
      ring.clear();
      for (const auto v : surface_.triangles[t])
        ring.insert(ring.end(), vertexTriangles.begin() + vertexStart[std::size_t(v)],
                    vertexTriangles.begin() + vertexStart[std::size_t(v) + 1]);
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      ring.erase(std::remove(ring.begin(), ring.end(), std::int32_t(t)), ring.end());
      rings_.insert(rings_.end(), ring.begin(), ring.end());
      ringStart_.push_back(std::int32_t(rings_.size()));
    }
  }

  /// Walks from triangle `best` to a triangle of its ring while one is strictly closer to `point`.
  void walkToClosest(const Eigen::Vector3d& point, std::int32_t& best, double& squared) const {
    for (std::int32_t from = -1; from != best;) {
      from = best;
      for (std::int32_t i = ringStart_[std::size_t(from)]; i < ringStart_[std::size_t(from) + 1]; ++i) {
        const std::int32_t t = rings_[std::size_t(i)];
        const double candidate = squaredDistance(point, t);
        if (candidate < squared || (candidate == squared && t < best)) {
          best = t;
          squared = candidate;
        }
      }
    }
  }

  /// Adds the blocks of `keys` (sorted, unique) that do not exist yet.
  void addBlocks(const std::vector<std::pair<std::uint64_t, openvdb::Coord>>& keys) {
    for (const auto& [key, coord] : keys) {
      if (index_.count(key)) continue;
      index_.emplace(key, std::int32_t(blocks_.size()));
      Block& block = blocks_.emplace_back();
      block.origin = coord;
      std::fill(std::begin(block.round), std::end(block.round), std::uint8_t{0});
    }
  }

  void seed() {
    // Bin the triangles into the blocks that hold voxel centres within one edge of them.
    const auto& triangles = surface_.triangles;
    std::vector<std::pair<std::uint64_t, std::int32_t>> binned;
    std::vector<std::pair<std::uint64_t, openvdb::Coord>> keys;
    std::vector<std::pair<openvdb::Coord, openvdb::Coord>> reach(triangles.size());
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      Eigen::Vector3d low = surface_.vertices[std::size_t(triangles[t][0])], high = low;
      for (int corner = 1; corner < 3; ++corner) {
        low = low.cwiseMin(surface_.vertices[std::size_t(triangles[t][corner])]);
        high = high.cwiseMax(surface_.vertices[std::size_t(triangles[t][corner])]);
      }
      openvdb::Coord lo, hi;
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::int32_t(std::ceil((low[a] - origin_[a]) / spacing_ - 0.5 - 1.0));
        hi[a] = std::int32_t(std::floor((high[a] - origin_[a]) / spacing_ - 0.5 + 1.0));
      }
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], grown_.lo[std::size_t(a)]);
        hi[a] = std::min(hi[a], grown_.hi[std::size_t(a)]);
      }
      reach[t] = {lo, hi};
      if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;
      const openvdb::Coord blo = blockOf(lo), bhi = blockOf(hi);
      for (std::int32_t x = blo[0]; x <= bhi[0]; ++x)
        for (std::int32_t y = blo[1]; y <= bhi[1]; ++y)
          for (std::int32_t z = blo[2]; z <= bhi[2]; ++z) {
            const openvdb::Coord block(x, y, z);
            binned.emplace_back(blockKey(block), std::int32_t(t));
            keys.emplace_back(blockKey(block), block);
          }
    }
    std::sort(binned.begin(), binned.end());
    std::sort(keys.begin(), keys.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    keys.erase(std::unique(keys.begin(), keys.end(), [](const auto& l, const auto& r) { return l.first == r.first; }),
               keys.end());
    addBlocks(keys);
    // binned is sorted by block, then triangle: each block takes its triangles in ascending order, so
    // ties between equally close triangles go to the lowest index.
    std::vector<std::size_t> starts;
    for (std::size_t i = 0; i < binned.size(); ++i)
      if (i == 0 || binned[i].first != binned[i - 1].first) starts.push_back(i);
    starts.push_back(binned.size());
    const double reachSquared = spacing_ * spacing_;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, starts.size() - 1), [&](const tbb::blocked_range<std::size_t>& range) {
          std::vector<double> best(kBlockVoxels);
          for (std::size_t s = range.begin(); s != range.end(); ++s) {
            Block& block = blocks_[std::size_t(index_.at(binned[starts[s]].first))];
            std::fill(best.begin(), best.end(), std::numeric_limits<double>::infinity());
            const openvdb::Coord first(block.origin[0] * 8, block.origin[1] * 8, block.origin[2] * 8);
            for (std::size_t i = starts[s]; i < starts[s + 1]; ++i) {
              const std::int32_t t = binned[i].second;
              const auto& [lo, hi] = reach[std::size_t(t)];
              for (std::int32_t x = std::max(lo[0], first[0]); x <= std::min(hi[0], first[0] + 7); ++x)
                for (std::int32_t y = std::max(lo[1], first[1]); y <= std::min(hi[1], first[1] + 7); ++y)
                  for (std::int32_t z = std::max(lo[2], first[2]); z <= std::min(hi[2], first[2] + 7); ++z) {
                    const openvdb::Coord voxel(x, y, z);
                    const Eigen::Vector3d point = centre(voxel);
                    const double squared = squaredDistance(point, t);
                    const int v = offsetInBlock(voxel);
                    if (squared > reachSquared || !(squared < best[std::size_t(v)])) continue;
                    best[std::size_t(v)] = squared;
                    block.value[v] = float(side(point, t) * std::sqrt(squared));
                    block.triangle[v] = t;
                    block.round[v] = 1;
                  }
            }
            for (int v = 0; v < kBlockVoxels; ++v)
              if (block.round[v]) block.fresh.push_back(std::uint16_t(v));
            block.setCount = std::int32_t(block.fresh.size());
          }
        });
  }

  /// One round of growth; false if no voxel joined.
  bool grow(std::uint8_t round) {
    // Blocks next to voxels set in the last round must exist before the parallel pass.
    std::vector<std::pair<std::uint64_t, openvdb::Coord>> keys;
    for (const Block& block : blocks_) {
      if (block.fresh.empty()) continue;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const openvdb::Coord c = block.origin.offsetBy(dx, dy, dz);
            keys.emplace_back(blockKey(c), c);
          }
    }
    std::sort(keys.begin(), keys.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    keys.erase(std::unique(keys.begin(), keys.end(), [](const auto& l, const auto& r) { return l.first == r.first; }),
               keys.end());
    addBlocks(keys);

    std::vector<std::vector<Candidate>> joined(blocks_.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, blocks_.size()), [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t b = range.begin(); b != range.end(); ++b) {
            const Block& block = blocks_[b];
            if (block.setCount == kBlockVoxels) continue;
            // The block and its 26 neighbours, [dx + 1][dy + 1][dz + 1]; null where there is none.
            const Block* neighbours[3][3][3];
            bool near = false;
            for (int dx = -1; dx <= 1; ++dx)
              for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                  const std::int32_t n = blockIndex(block.origin.offsetBy(dx, dy, dz));
                  const Block* other = n >= 0 ? &blocks_[std::size_t(n)] : nullptr;
                  neighbours[dx + 1][dy + 1][dz + 1] = other;
                  near = near || (other && !other->fresh.empty());
                }
            if (!near) continue;
            // The voxels of the block next to a voxel of the last round, found from the fresh voxels of
            // the block and of its neighbours' facing rims.
            bool marked[kBlockSide][kBlockSide][kBlockSide] = {};
            for (int dx = -1; dx <= 1; ++dx)
              for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                  const Block* other = neighbours[dx + 1][dy + 1][dz + 1];
                  if (!other) continue;
                  for (const std::uint16_t v : other->fresh) {
                    // The fresh voxel's offset from this block's first voxel.
                    const int fx = dx * kBlockSide + (v >> 6), fy = dy * kBlockSide + ((v >> 3) & 7),
                              fz = dz * kBlockSide + (v & 7);
                    if (fx < -1 || fx > kBlockSide || fy < -1 || fy > kBlockSide || fz < -1 || fz > kBlockSide)
                      continue;
                    for (int x = std::max(0, fx - 1); x <= std::min(kBlockSide - 1, fx + 1); ++x)
                      for (int y = std::max(0, fy - 1); y <= std::min(kBlockSide - 1, fy + 1); ++y)
                        for (int z = std::max(0, fz - 1); z <= std::min(kBlockSide - 1, fz + 1); ++z)
                          marked[x][y][z] = true;
                  }
                }
            const openvdb::Coord first(block.origin[0] * 8, block.origin[1] * 8, block.origin[2] * 8);
            std::int32_t candidates[26];
            for (int x = 0; x < kBlockSide; ++x)
              for (int y = 0; y < kBlockSide; ++y)
                for (int z = 0; z < kBlockSide; ++z) {
                  if (!marked[x][y][z] || block.round[(x << 6) | (y << 3) | z]) continue;
                  // The closest triangles of the voxel's neighbours already in the band.
                  int count = 0;
                  for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                      for (int dz = -1; dz <= 1; ++dz) {
                        const int gx = x + dx, gy = y + dy, gz = z + dz;
                        const Block* other = neighbours[(gx + kBlockSide) / kBlockSide][(gy + kBlockSide) / kBlockSide]
                                                       [(gz + kBlockSide) / kBlockSide];
                        if (!other) continue;
                        const int v = ((gx & 7) << 6) | ((gy & 7) << 3) | (gz & 7);
                        if (!other->round[v]) continue;
                        const std::int32_t t = other->triangle[v];
                        if (std::find(candidates, candidates + count, t) == candidates + count) candidates[count++] = t;
                      }
                  std::sort(candidates, candidates + count);  // ties go to the lowest triangle index
                  const openvdb::Coord voxel = first.offsetBy(x, y, z);
                  if (!contains(grown_, voxel)) continue;
                  const Eigen::Vector3d point = centre(voxel);
                  double best = std::numeric_limits<double>::infinity();
                  std::int32_t bestTriangle = -1;
                  for (int c = 0; c < count; ++c) {
                    const double squared = squaredDistance(point, candidates[c]);
                    if (squared < best) {
                      best = squared;
                      bestTriangle = candidates[c];
                    }
                  }
                  walkToClosest(point, bestTriangle, best);
                  const double sign = side(point, bestTriangle);
                  const double width = sign < 0 ? insideWidth_ : outsideWidth_;
                  if (best > width * width) continue;
                  joined[b].push_back({offsetInBlock(voxel), float(sign * std::sqrt(best)), bestTriangle});
                }
          }
        });
    bool any = false;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      Block& block = blocks_[b];
      block.fresh.clear();
      block.setCount += std::int32_t(joined[b].size());
      any = any || !joined[b].empty();
      for (const Candidate& c : joined[b]) {
        block.value[c.offset] = c.value;
        block.triangle[c.offset] = c.triangle;
        block.round[c.offset] = round;
        block.fresh.push_back(std::uint16_t(c.offset));
      }
    }
    return any;
  }

  const SurfaceMesh& surface_;
  std::array<double, 3> origin_;
  double spacing_, insideWidth_, outsideWidth_;
  SkinDistance::Region keep_;   ///< the voxels the grid keeps
  SkinDistance::Region grown_;  ///< the voxels the band grows in: keep_ and the growth's reach about it
  std::vector<std::int32_t> ringStart_, rings_;  // the triangles around each triangle
  std::deque<Block> blocks_;                     // a deque: adding blocks keeps references to the others valid
  std::unordered_map<std::uint64_t, std::int32_t> index_;
};

}  // namespace

SkinDistance::Region SkinDistance::Region::everywhere() {
  constexpr std::int32_t low = std::numeric_limits<std::int32_t>::min(),
                         high = std::numeric_limits<std::int32_t>::max();
  return {{low, low, low}, {high, high, high}};
}

int SkinDistance::maxGrowthRounds(double spacing, double bandWidth, double outsideWidth) {
  return int(std::ceil(std::max(bandWidth, outsideWidth) / spacing)) + 4;
}

SkinDistance::SkinDistance(const SurfaceMesh& surface, const std::array<double, 3>& origin, double spacing,
                           double bandWidth, double outsideWidth, const Region& region)
    : origin_(origin), spacing_(spacing), bandWidth_(bandWidth) {
  if (!(spacing > 0) || !(bandWidth > 0))
    throw Error(fmt::format("surface '{}': distance grid spacing and band width must be positive", surface.name));
  initialiseOpenVdb();
  bandWidth_ = std::ceil(bandWidth / spacing) * spacing;
  const double outside = outsideWidth > 0 ? outsideWidth : 2.0 * spacing;
  const int rounds = maxGrowthRounds(spacing, bandWidth_, outside);
  if (rounds > 253)
    throw Error(fmt::format("surface '{}': a distance band {} voxels wide is more than this grid grows", surface.name,
                            rounds - 4));
  const DistanceBand band(surface, origin, spacing, bandWidth_, outside, rounds, region);
  grid_ = band.toGrid(float(bandWidth_));
  // Index space: distance voxel (i, j, k) is centred at origin + (i + ½) · spacing.
  auto transform = openvdb::math::Transform::createLinearTransform(spacing);
  transform->postTranslate(openvdb::Vec3d(origin[0], origin[1], origin[2]) + openvdb::Vec3d(0.5 * spacing));
  grid_->setTransform(transform);
  grid_->setName("outer_distance");
  grid_->setGridClass(openvdb::GRID_UNKNOWN);
}

double SkinDistance::Cursor::depth(const Eigen::Vector3d& point) {
  const SkinDistance& d = distance_;
  const double u[3] = {(point.x() - d.origin_[0]) / d.spacing_ - 0.5, (point.y() - d.origin_[1]) / d.spacing_ - 0.5,
                       (point.z() - d.origin_[2]) / d.spacing_ - 0.5};
  const openvdb::Coord low(std::int32_t(std::floor(u[0])), std::int32_t(std::floor(u[1])),
                           std::int32_t(std::floor(u[2])));
  if (low != cell_) {
    cell_ = low;
    complete_ = true;
    for (int dx = 0; dx < 2; ++dx)
      for (int dy = 0; dy < 2; ++dy)
        for (int dz = 0; dz < 2; ++dz) {
          float value = 0;
          complete_ = accessor_.probeValue(low.offsetBy(dx, dy, dz), value) && complete_;
          values_[dx][dy][dz] = value;
        }
  }
  if (!complete_) return d.bandWidth_;
  const double fx = u[0] - low[0], fy = u[1] - low[1], fz = u[2] - low[2];
  double alongX[2][2];
  for (int dy = 0; dy < 2; ++dy)
    for (int dz = 0; dz < 2; ++dz) alongX[dy][dz] = values_[0][dy][dz] + fx * (values_[1][dy][dz] - values_[0][dy][dz]);
  const double alongY0 = alongX[0][0] + fy * (alongX[1][0] - alongX[0][0]);
  const double alongY1 = alongX[0][1] + fy * (alongX[1][1] - alongX[0][1]);
  return std::min(std::abs(alongY0 + fz * (alongY1 - alongY0)), d.bandWidth_);
}

namespace {

/// The distance voxels whose cells meet the box centre ± halfExtent: index ranges lo..hi per axis.
void cellVoxels(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                const std::array<double, 3>& origin, double spacing, openvdb::Coord& lo, openvdb::Coord& hi) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::int32_t(std::floor((centre[a] - halfExtent[a] - origin[a]) / spacing - 0.5));
    hi[a] = std::int32_t(std::floor((centre[a] + halfExtent[a] - origin[a]) / spacing - 0.5)) + 1;
  }
}

}  // namespace

bool SkinDistance::Cursor::depthBounds(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                                       double& low, double& high) {
  const SkinDistance& d = distance_;
  openvdb::Coord lo, hi;
  cellVoxels(centre, halfExtent, d.origin_, d.spacing_, lo, hi);
  const int nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  thread_local std::vector<float> values;
  values.resize(std::size_t(nx) * ny * nz);
  const auto at = [&](int i, int j, int k) -> float& { return values[(std::size_t(i) * ny + j) * nz + k]; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        if (!accessor_.probeValue(lo.offsetBy(i, j, k), at(i, j, k))) return false;
  double slope[3] = {0, 0, 0};
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const double v = at(i, j, k);
        if (i + 1 < nx) slope[0] = std::max(slope[0], std::abs(at(i + 1, j, k) - v));
        if (j + 1 < ny) slope[1] = std::max(slope[1], std::abs(at(i, j + 1, k) - v));
        if (k + 1 < nz) slope[2] = std::max(slope[2], std::abs(at(i, j, k + 1) - v));
      }
  const double middle = depth(centre);
  // Slack for the rounding of the interpolation itself, far below any sample spacing.
  double reach = 1e-9 * (1.0 + d.bandWidth_);
  for (int a = 0; a < 3; ++a) reach += slope[a] / d.spacing_ * halfExtent[a];
  low = middle - reach;
  high = middle + reach;
  return true;
}

bool SkinDistance::Cursor::deeperThan(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                                      double threshold) {
  const SkinDistance& d = distance_;
  openvdb::Coord lo, hi;
  cellVoxels(centre, halfExtent, d.origin_, d.spacing_, lo, hi);
  int sign = 0;
  for (std::int32_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int32_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int32_t k = lo[2]; k <= hi[2]; ++k) {
        float v = 0;
        if (!accessor_.probeValue(openvdb::Coord(i, j, k), v)) continue;
        if (std::abs(double(v)) < threshold) return false;
        const int s = v < 0 ? -1 : 1;
        if (sign && s != sign) return false;
        sign = s;
      }
  return true;
}

void SkinDistance::write(const std::filesystem::path& path, const std::string& inputHash) const {
  openvdb::GridPtrVec grids;
  openvdb::FloatGrid::Ptr copy = grid_->deepCopy();
  copy->insertMeta("input_hash", openvdb::StringMetadata(inputHash));
  copy->insertMeta("band_width_mm", openvdb::DoubleMetadata(bandWidth_));
  grids.push_back(copy);
  writeGridFile(path, grids);
}

}  // namespace hexflesh
