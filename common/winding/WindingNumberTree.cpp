#include "hexflesh/winding/WindingNumberTree.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hexflesh {
namespace {

constexpr double kFourPi = 4.0 * 3.14159265358979323846;

}  // namespace

double triangleWindingNumber(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(numerator, denominator) / kFourPi;
}

double exactWindingNumber(const SurfaceMesh& mesh, const Eigen::Vector3d& p) {
  double w = 0;
  for (const auto& t : mesh.triangles)
    w += triangleWindingNumber(mesh.vertices[t[0]] - p, mesh.vertices[t[1]] - p, mesh.vertices[t[2]] - p);
  return w;
}

WindingNumberTree::WindingNumberTree(const SurfaceMesh& mesh, double beta) : mesh_(mesh), beta_(beta) {
  const std::int32_t triangles = static_cast<std::int32_t>(mesh.triangles.size());
  order_.resize(mesh.triangles.size());
  centroids_.resize(mesh.triangles.size());
  for (std::int32_t t = 0; t < triangles; ++t) {
    order_[t] = t;
    const auto& v = mesh.triangles[t];
    centroids_[t] = (mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]]) / 3.0;
  }
  nodes_.reserve(2 * (mesh.triangles.size() / kWindingLeafSize + 1));
  if (triangles > 0) build(0, triangles);
}

std::int32_t WindingNumberTree::build(std::int32_t first, std::int32_t count) {
  const std::int32_t index = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_[index].first = first;
  nodes_[index].count = count;
  computeExpansion(nodes_[index]);
  if (count <= kWindingLeafSize) {
    nodes_[index].leafCorners = std::int32_t(leafCorners_.size());
    leafCorners_.resize(leafCorners_.size() + 9 * kWindingLeafSize, 0.0);
    double* lanes = &leafCorners_[std::size_t(nodes_[index].leafCorners)];
    for (std::int32_t k = 0; k < count; ++k) {
      const auto& v = mesh_.triangles[order_[first + k]];
      for (int corner = 0; corner < 3; ++corner)
        for (int axis = 0; axis < 3; ++axis)
          lanes[(3 * corner + axis) * kWindingLeafSize + k] = mesh_.vertices[v[corner]][axis];
    }
    return index;
  }
  Eigen::Vector3d low = centroids_[order_[first]], high = low;
  for (std::int32_t i = first; i < first + count; ++i) {
    low = low.cwiseMin(centroids_[order_[i]]);
    high = high.cwiseMax(centroids_[order_[i]]);
  }
  Eigen::Index axis = 0;
  (high - low).maxCoeff(&axis);
  // A total order (ties by index), so the split, and with it every sum, depends only on the mesh.
  const auto before = [&](std::int32_t a, std::int32_t b) {
    const double ca = centroids_[a][axis], cb = centroids_[b][axis];
    return ca != cb ? ca < cb : a < b;
  };
  const std::int32_t half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count, before);
  std::sort(order_.begin() + first, order_.begin() + first + half);
  std::sort(order_.begin() + first + half, order_.begin() + first + count);
  const std::int32_t left = build(first, half);
  const std::int32_t right = build(first + half, count - half);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

void WindingNumberTree::computeExpansion(Node& node) const {
  double area = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (std::int32_t i = node.first; i < node.first + node.count; ++i) {
    const auto& v = mesh_.triangles[order_[i]];
    const Eigen::Vector3d& a = mesh_.vertices[v[0]];
    const double triangleArea = 0.5 * (mesh_.vertices[v[1]] - a).cross(mesh_.vertices[v[2]] - a).norm();
    area += triangleArea;
    centre += triangleArea * centroids_[order_[i]];
  }
  if (area > 0) {
    centre /= area;
  } else {
    centre = Eigen::Vector3d::Zero();
    for (std::int32_t i = node.first; i < node.first + node.count; ++i) centre += centroids_[order_[i]];
    centre /= node.count;
  }
  node.centre = centre;
  node.normalSum.setZero();
  node.firstMoment.setZero();
  for (auto& plane : node.secondMoment)
    for (auto& row : plane)
      for (double& value : row) value = 0;
  double radius = 0;
  for (std::int32_t i = node.first; i < node.first + node.count; ++i) {
    const auto& v = mesh_.triangles[order_[i]];
    const Eigen::Vector3d d[3] = {mesh_.vertices[v[0]] - centre, mesh_.vertices[v[1]] - centre,
                                  mesh_.vertices[v[2]] - centre};
    for (const auto& corner : d) radius = std::max(radius, corner.norm());
    // a_t n_t: half the cross product (its length is twice the area).
    const Eigen::Vector3d areaNormal = 0.5 * (d[1] - d[0]).cross(d[2] - d[0]);
    const double triangleArea = areaNormal.norm();
    node.normalSum += areaNormal;
    node.firstMoment += ((d[0] + d[1] + d[2]) / 3.0) * areaNormal.transpose();
    // ∫_t δ δᵀ dA = a_t / 12 (s sᵀ + Σ d dᵀ), s = Σ d, times the unit normal: a_t n_t / 12 (…).
    if (triangleArea == 0) continue;
    const Eigen::Vector3d sum = d[0] + d[1] + d[2];
    Eigen::Matrix3d moment = sum * sum.transpose();
    for (const auto& corner : d) moment += corner * corner.transpose();
    const Eigen::Vector3d weightedNormal = areaNormal / 12.0;
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) node.secondMoment[a][k][j] += moment(a, k) * weightedNormal[j];
  }
  node.radiusSquared = beta_ * beta_ * radius * radius;
  node.firstTrace = node.firstMoment.trace();
  node.secondTrace.setZero();
  for (int m = 0; m < 3; ++m)
    for (int i = 0; i < 3; ++i)
      node.secondTrace[m] += node.secondMoment[i][m][i] + node.secondMoment[i][i][m] + node.secondMoment[m][i][i];
}

double WindingNumberTree::operator()(const Eigen::Vector3d& p) const {
  if (nodes_.empty()) return 0.0;
  double w = 0;
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const Eigen::Vector3d r = node.centre - p;
    const double distanceSquared = r.squaredNorm();
    if (distanceSquared > node.radiusSquared) {
      // K(R + δ) · n with K(x) = x / |x|³, expanded about R = c − p to second order in δ = x − c.
      const double inverse = 1.0 / std::sqrt(distanceSquared);
      const double inverse2 = inverse * inverse, inverse3 = inverse2 * inverse;
      const double inverse5 = inverse3 * inverse2, inverse7 = inverse5 * inverse2;
      // First order: Σ_ij F_ij (δ_ij / |R|³ − 3 R_i R_j / |R|⁵). Second: Σ_ikj S_ikj ∂_i∂_k K_j, whose
      // δ terms contract to secondTrace · R (computeExpansion).
      const double rFr = r.dot(node.firstMoment * r);
      double cubic = 0;
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
          const double rk = r[i] * r[k];
          cubic += rk * (node.secondMoment[i][k][0] * r[0] + node.secondMoment[i][k][1] * r[1] +
                         node.secondMoment[i][k][2] * r[2]);
        }
      const double sum = (r.dot(node.normalSum) + node.firstTrace) * inverse3 - 3.0 * rFr * inverse5;
      const double second = -3.0 * node.secondTrace.dot(r) * inverse5 + 15.0 * cubic * inverse7;
      w += (sum + 0.5 * second) / kFourPi;
    } else if (node.left < 0) {
      // triangleWindingNumber's arithmetic, lane by lane over the leaf, then its atan2s in order.
      const double* c = &leafCorners_[std::size_t(node.leafCorners)];
      constexpr int n = kWindingLeafSize;
      double numerator[n], denominator[n];
      for (int k = 0; k < n; ++k) {
        const double ax = c[0 * n + k] - p.x(), ay = c[1 * n + k] - p.y(), az = c[2 * n + k] - p.z();
        const double bx = c[3 * n + k] - p.x(), by = c[4 * n + k] - p.y(), bz = c[5 * n + k] - p.z();
        const double cx = c[6 * n + k] - p.x(), cy = c[7 * n + k] - p.y(), cz = c[8 * n + k] - p.z();
        const double la = std::sqrt(ax * ax + ay * ay + az * az), lb = std::sqrt(bx * bx + by * by + bz * bz),
                     lc = std::sqrt(cx * cx + cy * cy + cz * cz);
        numerator[k] = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
        denominator[k] = la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (bx * cx + by * cy + bz * cz) * la +
                         (cx * ax + cy * ay + cz * az) * lb;
      }
      for (int k = 0; k < node.count; ++k) w += 2.0 * std::atan2(numerator[k], denominator[k]) / kFourPi;
    } else {
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
  }
  return w;
}

}  // namespace hexflesh
