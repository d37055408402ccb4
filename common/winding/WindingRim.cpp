#include "hexflesh/winding/WindingRim.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace hexflesh {
namespace {

constexpr double kFourPi = 4.0 * 3.14159265358979323846;
constexpr std::int32_t kRimLeafSize = 4;

double boxDistanceSquared(const Eigen::Vector3d& lowA, const Eigen::Vector3d& highA, const Eigen::Vector3d& lowB,
                          const Eigen::Vector3d& highB) {
  double sum = 0;
  for (int a = 0; a < 3; ++a) {
    const double gap = std::max({0.0, lowB[a] - highA[a], lowA[a] - highB[a]});
    sum += gap * gap;
  }
  return sum;
}

}  // namespace

WindingRim::WindingRim(const SurfaceMesh& mesh) {
  // Net traversals of each undirected edge (a < b): +1 for a → b, −1 for b → a.
  std::map<std::pair<std::int32_t, std::int32_t>, int> net;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t from = t[e], to = t[(e + 1) % 3];
      if (from == to) continue;
      net[{std::min(from, to), std::max(from, to)}] += from < to ? 1 : -1;
    }
  for (const auto& [edge, count] : net) {
    if (count == 0) continue;
    const Eigen::Vector3d& a = mesh.vertices[std::size_t(edge.first)];
    const Eigen::Vector3d& b = mesh.vertices[std::size_t(edge.second)];
    edges_.push_back({a.cwiseMin(b), a.cwiseMax(b), std::abs(count) * (b - a).norm() / kFourPi});
  }
  if (!edges_.empty()) build(0, std::int32_t(edges_.size()));
}

std::int32_t WindingRim::build(std::int32_t first, std::int32_t count) {
  const std::int32_t index = std::int32_t(nodes_.size());
  nodes_.emplace_back();
  Node node;
  node.first = first;
  node.count = count;
  node.low = edges_[std::size_t(first)].low;
  node.high = edges_[std::size_t(first)].high;
  for (std::int32_t e = first; e < first + count; ++e) {
    node.low = node.low.cwiseMin(edges_[std::size_t(e)].low);
    node.high = node.high.cwiseMax(edges_[std::size_t(e)].high);
    node.weight += edges_[std::size_t(e)].weight;
  }
  if (count > kRimLeafSize) {
    Eigen::Index axis = 0;
    (node.high - node.low).maxCoeff(&axis);
    const auto centre = [&](const Edge& e) { return e.low[axis] + e.high[axis]; };
    std::sort(edges_.begin() + first, edges_.begin() + first + count, [&](const Edge& a, const Edge& b) {
      return centre(a) != centre(b) ? centre(a) < centre(b) : a.weight < b.weight;
    });
    node.left = build(first, count / 2);
    node.right = build(first + count / 2, count - count / 2);
  }
  nodes_[std::size_t(index)] = node;
  return index;
}

double WindingRim::gradientBound(const Eigen::Vector3d& low, const Eigen::Vector3d& high, double enough) const {
  if (nodes_.empty()) return 0.0;
  double bound = 0;
  std::int32_t stack[96];
  int top = 0;
  stack[top++] = 0;
  while (top > 0 && bound <= enough) {
    const Node& node = nodes_[std::size_t(stack[--top])];
    const double distanceSquared = boxDistanceSquared(low, high, node.low, node.high);
    const double extentSquared = (node.high - node.low).squaredNorm();
    // Far enough that the node's own box bounds its edges' distances well: take it whole.
    if (node.left < 0 || distanceSquared > 4.0 * extentSquared) {
      if (node.left < 0 && distanceSquared <= 4.0 * extentSquared) {
        for (std::int32_t e = node.first; e < node.first + node.count; ++e) {
          const Edge& edge = edges_[std::size_t(e)];
          const double d2 = boxDistanceSquared(low, high, edge.low, edge.high);
          bound += d2 > 0 ? edge.weight / d2 : std::numeric_limits<double>::infinity();
        }
      } else {
        bound += distanceSquared > 0 ? node.weight / distanceSquared : std::numeric_limits<double>::infinity();
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = node.left;
  }
  return bound;
}

}  // namespace hexflesh
