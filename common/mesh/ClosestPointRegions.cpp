#include "hexflesh/mesh/ClosestPointRegions.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace hexflesh {
namespace {

/// sin of the angle between unit vectors whose dot product is `cosine`, rounded up (its rounding
/// is far below 1e-9 even for the smallest angles).
double sineOf(double cosine) { return std::min(1.0, std::sqrt(std::max(0.0, 1 - cosine * cosine)) + 1e-9); }

/// The axis along which `direction` is longest.
int longestAxis(const Eigen::Vector3d& direction) {
  int axis = 2;
  direction.cwiseAbs().maxCoeff(&axis);
  return axis;
}

}  // namespace

ClosestPointRegions::ClosestPointRegions(const SurfaceMesh& mesh, double reach, double margin)
    : mesh_(mesh), reach_(reach), margin_(margin), triangles_(mesh.triangles.size()) {
  faceNormal_.resize(triangles_);
  tbb::parallel_for(std::size_t{0}, triangles_, [&](std::size_t t) {
    const Eigen::Vector3d& a = mesh.vertices[std::size_t(mesh.triangles[t][0])];
    const Eigen::Vector3d normal = (mesh.vertices[std::size_t(mesh.triangles[t][1])] - a)
                                       .cross(mesh.vertices[std::size_t(mesh.triangles[t][2])] - a);
    const double length = normal.norm();
    faceNormal_[t] = length > 0 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::Zero();
  });
  const double smoothCosine = std::cos(kSmoothAngleDegrees * M_PI / 180);
  const auto degenerate = [&](std::uint32_t t) { return faceNormal(std::int32_t(t)).isZero(); };

  // Every corner's triangles.
  cornerStart_.assign(mesh.vertices.size() + 1, 0);
  for (const auto& t : mesh.triangles)
    for (const std::int32_t v : t) ++cornerStart_[std::size_t(v) + 1];
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) cornerStart_[v + 1] += cornerStart_[v];
  cornerFaces_.resize(3 * triangles_);
  {
    std::vector<std::uint32_t> fill(cornerStart_.begin(), cornerStart_.end() - 1);
    for (std::size_t t = 0; t < triangles_; ++t)
      for (const std::int32_t v : mesh.triangles[t]) cornerFaces_[fill[std::size_t(v)]++] = std::uint32_t(t);
  }

  // Each edge's triangles, from its first corner's: smooth edges give their triangles' prisms
  // sin γ across them; the others become wedges.
  std::vector<double> acrossEdge(3 * triangles_, 0.0);
  std::vector<char> sharpCorner(mesh.vertices.size(), 0);
  // The triangles along edge k of triangle t, in triangle order, and whether exactly two traverse it
  // in opposite directions.
  const auto edgeFaces = [&](std::size_t t, int k, std::vector<std::uint32_t>& faces) {
    const std::int32_t from = mesh.triangles[t][std::size_t(k)], to = mesh.triangles[t][std::size_t((k + 1) % 3)];
    faces.clear();
    bool reversed = false;
    for (std::uint32_t i = cornerStart_[std::size_t(from)]; i < cornerStart_[std::size_t(from) + 1]; ++i) {
      const auto& corners = mesh.triangles[cornerFaces_[i]];
      for (int c = 0; c < 3; ++c)
        if (corners[std::size_t(c)] == to) {
          if (faces.empty() || faces.back() != cornerFaces_[i]) faces.push_back(cornerFaces_[i]);
          if (cornerFaces_[i] != t) reversed = corners[std::size_t((c + 1) % 3)] == from;
        }
    }
    return faces.size() == 2 && reversed;
  };
  // Per use of an edge: kSmooth (or no edge: a repeated corner), kSharp, or kWedge (sharp, and the
  // use its wedge is made from: its first triangle's first use of it); with kInconsistent where it is
  // not two triangles traversing it in opposite directions.
  enum : char { kSmooth = 0, kSharp = 1, kWedge = 2, kInconsistent = 4 };
  std::vector<char> use(3 * triangles_, kSmooth);
  tbb::parallel_for(std::size_t{0}, triangles_, [&](std::size_t t) {
    std::vector<std::uint32_t> faces;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t from = mesh.triangles[t][std::size_t(k)], to = mesh.triangles[t][std::size_t((k + 1) % 3)];
      if (from == to) continue;  // not an edge: the triangle is degenerate, its corners sharp
      // Two triangles wound consistently traverse their edge in opposite directions; a sheet folded
      // back onto itself does not, whatever its normals.
      const bool consistent = edgeFaces(t, k, faces);
      const std::uint32_t other = faces.size() == 2 ? faces[faces[0] == t ? 1 : 0] : std::uint32_t(t);
      const double cosine = faceNormal(std::int32_t(t)).dot(faceNormal(std::int32_t(other)));
      if (consistent && !degenerate(std::uint32_t(t)) && !degenerate(other) && cosine >= smoothCosine) {
        acrossEdge[3 * t + std::size_t(k)] = sineOf(cosine);
        continue;
      }
      bool first = faces.front() == t;
      for (int j = 0; j < k && first; ++j) {
        const std::int32_t a = mesh.triangles[t][std::size_t(j)], b = mesh.triangles[t][std::size_t((j + 1) % 3)];
        first = std::minmax(a, b) != std::minmax(from, to);
      }
      const bool proper = std::any_of(faces.begin(), faces.end(), [&](std::uint32_t f) { return !degenerate(f); });
      use[3 * t + std::size_t(k)] = char((first && proper ? kWedge : kSharp) | (consistent ? 0 : kInconsistent));
    }
  });
  // The wedges in triangle order; a corner with an edge of other than two consistently wound
  // triangles is sharp.
  std::vector<std::uint32_t> faces;
  for (std::size_t t = 0; t < triangles_; ++t)
    for (int k = 0; k < 3; ++k) {
      const char kind = use[3 * t + std::size_t(k)];
      const std::int32_t from = mesh.triangles[t][std::size_t(k)], to = mesh.triangles[t][std::size_t((k + 1) % 3)];
      if (kind & kInconsistent) sharpCorner[std::size_t(from)] = sharpCorner[std::size_t(to)] = 1;
      if (!(kind & kWedge)) continue;
      edgeFaces(t, k, faces);
      sharpEdges_.push_back({from, to, std::uint32_t(edgeFaces_.size()), std::uint32_t(faces.size())});
      edgeFaces_.insert(edgeFaces_.end(), faces.begin(), faces.end());
    }

  // Corners: smooth when every pair of their triangles' normals is less than kSmoothAngle apart
  // (and no edge or triangle at them is open or degenerate); each triangle's largest angle there
  // bounds how far its prism reaches past the corner.
  std::vector<double> pastCorner(3 * triangles_, 0.0);
  tbb::parallel_for(std::size_t{0}, mesh.vertices.size(), [&](std::size_t v) {
    const std::uint32_t* around = cornerFaces_.data() + cornerStart_[v];
    const std::uint32_t count = cornerStart_[v + 1] - cornerStart_[v];
    if (count == 0 || sharpCorner[v]) return;
    std::vector<double> smallest(count, 1.0);
    for (std::uint32_t i = 0; i < count; ++i) {
      if (degenerate(around[i])) {
        sharpCorner[v] = 1;
        return;
      }
      for (std::uint32_t j = i + 1; j < count; ++j) {
        const double cosine = faceNormal(std::int32_t(around[i])).dot(faceNormal(std::int32_t(around[j])));
        smallest[i] = std::min(smallest[i], cosine);
        smallest[j] = std::min(smallest[j], cosine);
      }
    }
    if (*std::min_element(smallest.begin(), smallest.end()) < smoothCosine) {
      sharpCorner[v] = 1;
      return;
    }
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto& corners = mesh.triangles[around[i]];
      const int k = corners[0] == std::int32_t(v) ? 0 : corners[1] == std::int32_t(v) ? 1 : 2;
      pastCorner[3 * around[i] + std::size_t(k)] = sineOf(smallest[i]);
    }
  });
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (sharpCorner[v] && cornerStart_[v + 1] > cornerStart_[v]) sharpCorners_.push_back(std::int32_t(v));
  edgeSpread_.resize(3 * triangles_);
  for (std::size_t t = 0; t < triangles_; ++t)
    for (std::size_t k = 0; k < 3; ++k)
      edgeSpread_[3 * t + k] =
          std::max({acrossEdge[3 * t + k], pastCorner[3 * t + k], pastCorner[3 * t + (k + 1) % 3]});
}

void ClosestPointRegions::box(std::size_t region, Eigen::Vector3d& low, Eigen::Vector3d& high) const {
  const SurfaceMesh& mesh = mesh_;
  const double ball = reach_ + margin_;
  if (region < triangles_) {
    const auto& corners = mesh.triangles[region];
    low = high = mesh.vertices[std::size_t(corners[0])];
    for (int c = 1; c < 3; ++c) {
      low = low.cwiseMin(mesh.vertices[std::size_t(corners[std::size_t(c)])]);
      high = high.cwiseMax(mesh.vertices[std::size_t(corners[std::size_t(c)])]);
    }
    const Eigen::Vector3d& n = faceNormal(std::int32_t(region));
    const double sideways =
        reach_ * std::max({edgeSpread_[3 * region], edgeSpread_[3 * region + 1], edgeSpread_[3 * region + 2]}) +
        margin_;
    const Eigen::Vector3d grow = n.isZero()
                                     ? Eigen::Vector3d::Constant(ball)
                                     : Eigen::Vector3d(Eigen::Vector3d::Constant(sideways) + reach_ * n.cwiseAbs());
    low -= grow;
    high += grow;
    return;
  }
  region -= triangles_;
  if (region < sharpEdges_.size()) {
    const Eigen::Vector3d &a = mesh.vertices[std::size_t(sharpEdges_[region].from)],
                          &b = mesh.vertices[std::size_t(sharpEdges_[region].to)];
    low = a.cwiseMin(b).array() - ball;
    high = a.cwiseMax(b).array() + ball;
    return;
  }
  const Eigen::Vector3d& v = mesh.vertices[std::size_t(sharpCorners_[region - sharpEdges_.size()])];
  low = v.array() - ball;
  high = v.array() + ball;
}

ClosestPointRegions::Region ClosestPointRegions::region(std::size_t index) const {
  const SurfaceMesh& mesh = mesh_;
  Region region;
  const auto add = [&](const Eigen::Vector3d& normal, double offset) {
    if (region.planeCount < kMaxPlanes) region.planes[std::size_t(region.planeCount++)] = {normal, offset};
  };
  if (index < triangles_) {
    region.triangle = std::uint32_t(index);
    const Eigen::Vector3d& n = faceNormal(std::int32_t(index));
    if (n.isZero()) return region;  // its box alone
    const auto& corners = mesh.triangles[index];
    const Eigen::Vector3d* p[3];
    for (int c = 0; c < 3; ++c) p[c] = &mesh.vertices[std::size_t(corners[std::size_t(c)])];
    add(n, n.dot(*p[0]) + reach_ + margin_);
    add(-n, -n.dot(*p[0]) + reach_ + margin_);
    for (int k = 0; k < 3; ++k) {
      // Counter-clockwise about n, edge × n points out of the triangle.
      const Eigen::Vector3d side = (*p[(k + 1) % 3] - *p[k]).cross(n);
      const double length = side.norm();
      if (!(length > 0)) continue;
      add(side / length, (side / length).dot(*p[k]) + reach_ * edgeSpread_[3 * index + std::size_t(k)] + margin_);
    }
    region.lineAxis = longestAxis(n);
    return region;
  }
  index -= triangles_;
  if (index < sharpEdges_.size()) {
    const SharpEdge& edge = sharpEdges_[index];
    region.triangles = edgeFaces_.data() + edge.firstFace;
    region.triangleCount = edge.faceCount;
    const Eigen::Vector3d &a = mesh.vertices[std::size_t(edge.from)], &b = mesh.vertices[std::size_t(edge.to)];
    const double length = (b - a).norm();
    if (!(length > 0)) return region;
    const Eigen::Vector3d along = (b - a) / length;
    add(along, along.dot(b) + margin_);
    add(-along, -along.dot(a) + margin_);
    for (std::uint32_t f = 0; f < edge.faceCount; ++f) {
      const std::uint32_t t = region.triangles[f];
      const Eigen::Vector3d& n = faceNormal(std::int32_t(t));
      if (n.isZero()) continue;
      // Into the triangle, across the edge: towards its third corner.
      Eigen::Vector3d inward = n.cross(along);
      for (const std::int32_t c : mesh.triangles[t])
        if (c != edge.from && c != edge.to && inward.dot(mesh.vertices[std::size_t(c)] - a) < 0) inward = -inward;
      add(inward, inward.dot(a) + margin_);
    }
    region.lineAxis = longestAxis(along);
    return region;
  }
  const std::int32_t v = sharpCorners_[index - sharpEdges_.size()];
  region.triangles = cornerFaces_.data() + cornerStart_[std::size_t(v)];
  region.triangleCount = cornerStart_[std::size_t(v) + 1] - cornerStart_[std::size_t(v)];
  const Eigen::Vector3d& p = mesh.vertices[std::size_t(v)];
  Eigen::Vector3d normals = Eigen::Vector3d::Zero();
  std::array<std::int32_t, kMaxPlanes> seen;
  for (std::uint32_t f = 0; f < region.triangleCount; ++f) {
    normals += faceNormal(std::int32_t(region.triangles[f]));
    for (const std::int32_t w : mesh.triangles[region.triangles[f]]) {
      const double length = (mesh.vertices[std::size_t(w)] - p).norm();
      if (w == v || !(length > 0) ||
          std::find(seen.begin(), seen.begin() + region.planeCount, w) != seen.begin() + region.planeCount)
        continue;
      // Beyond the plane across each edge lies a nearer point of that edge.
      if (region.planeCount < kMaxPlanes) seen[std::size_t(region.planeCount)] = w;
      const Eigen::Vector3d along = (mesh.vertices[std::size_t(w)] - p) / length;
      add(along, along.dot(p) + margin_);
    }
  }
  region.lineAxis = longestAxis(normals);
  return region;
}

}  // namespace hexflesh
