#include "hexflesh/report/ReportViews.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "hexflesh/util/Error.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh::report {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 scaled(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 sum(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 normalised(const Vec3& a) { return scaled(a, 1.0 / norm(a)); }
double radians(double degrees) { return degrees * M_PI / 180.0; }

/// `up` without its component along the unit vector `towards`, normalised; Error if nothing is left.
Vec3 orthogonalUp(const Vec3& towards, const Vec3& up) {
  const Vec3 rest = sum(up, scaled(towards, -dot(up, towards)));
  if (norm(rest) < 1e-6 * std::max(1.0, norm(up)))
    throw Error(fmt::format("--up {},{},{} is parallel to the view direction; give another --up", up[0], up[1], up[2]));
  return normalised(rest);
}

}  // namespace

Box boundingBox(const std::vector<Vec3>& points) {
  Box box{points.at(0), points.at(0)};
  for (const Vec3& p : points)
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min(box.lo[a], p[a]);
      box.hi[a] = std::max(box.hi[a], p[a]);
    }
  return box;
}

CutPlane chooseCut(const Box& box, std::optional<int> axis, std::optional<double> at, const Vec3& up) {
  CutPlane cut;
  if (axis) {
    cut.axis = *axis;
  } else {
    cut.axis = 0;
    for (int a = 1; a < 3; ++a)
      if (box.extent(a) > box.extent(cut.axis)) cut.axis = a;
  }
  cut.at = at ? *at : box.centre()[cut.axis];
  if (cut.at < box.lo[cut.axis] || cut.at > box.hi[cut.axis])
    throw Error(fmt::format("--cut-at {} mm lies outside the model, which spans {} to {} mm along {}", cut.at,
                            box.lo[cut.axis], box.hi[cut.axis], "xyz"[cut.axis]));
  const int first = (cut.axis + 1) % 3, second = (cut.axis + 2) % 3;
  const bool firstUp = std::abs(up[first]) > std::abs(up[second]);
  cut.vertical = firstUp ? first : second;
  cut.horizontal = firstUp ? second : first;
  return cut;
}

std::vector<std::int32_t> cutElements(const solver::SolverModel& model, const CutPlane& cut) {
  // Voxel k spans [origin + k·size, origin + (k+1)·size): the one holding the plane.
  const double position = (cut.at - model.frame.origin[cut.axis]) / model.frame.voxelSize[cut.axis];
  std::int32_t layer = static_cast<std::int32_t>(std::floor(position));
  // A plane on the grid's far face belongs to the last voxel layer.
  if (layer == model.frame.voxels[cut.axis]) --layer;
  std::vector<std::int32_t> elements;
  for (std::size_t e = 0; e < model.elementCount(); ++e)
    if (model.nodeIjk[model.elementNodes[e][0]][cut.axis] == layer) elements.push_back(static_cast<std::int32_t>(e));
  return elements;
}

std::optional<Vec3> facingDirection(const solver::SolverModel& model) {
  Vec3 total{0, 0, 0};
  double area = 0;
  for (const auto& surface : model.boundSurfaces) {
    std::vector<Vec3> p(surface.element.size());
    for (std::size_t v = 0; v < p.size(); ++v) p[v] = solver::boundVertexRestPosition(model, surface, v);
    for (const auto& t : surface.triangles) {
      const Vec3 n = cross(sum(p[t[1]], scaled(p[t[0]], -1)), sum(p[t[2]], scaled(p[t[0]], -1)));
      total = sum(total, n);
      area += norm(n);
    }
  }
  // A closed surface's normals cancel: it faces no side in particular.
  if (area == 0 || norm(total) < 0.1 * area) return std::nullopt;
  return normalised(total);
}

ViewDirection chooseView(const std::optional<Vec3>& facing, const std::optional<Vec3>& view, const Vec3& up) {
  ViewDirection result;
  if (norm(up) == 0) throw Error("--up must not be the zero vector");
  if (view) {
    if (norm(*view) == 0) throw Error("--view must not be the zero vector");
    result.towardsCamera = normalised(*view);
  } else if (facing && std::abs((*facing)[2]) > std::cos(radians(45))) {
    const double side = (*facing)[2] > 0 ? 1.0 : -1.0;
    const double elevation = radians(55), azimuth = radians(30);
    result.towardsCamera = {-std::sin(azimuth) * std::cos(elevation), -std::cos(azimuth) * std::cos(elevation),
                            side * std::sin(elevation)};
  } else {
    Vec3 horizontal = facing ? Vec3{(*facing)[0], (*facing)[1], 0} : Vec3{0, -1, 0};
    horizontal = normalised(horizontal);
    const double elevation = radians(20);
    result.towardsCamera = sum(scaled(horizontal, std::cos(elevation)), Vec3{0, 0, std::sin(elevation)});
  }
  result.up = orthogonalUp(result.towardsCamera, up);
  return result;
}

std::vector<FibreGlyph> chooseFibreGlyphs(const solver::SolverModel& model, double minWeight, int alongLongest,
                                          std::size_t maxGlyphs, int* stride) {
  std::vector<const solver::ElementFibre*> strong;
  for (const auto& fibre : model.fibres)
    if (fibre.weight > minWeight) strong.push_back(&fibre);
  if (strong.empty()) {
    *stride = 1;
    return {};
  }
  std::array<std::int32_t, 3> lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{INT32_MIN, INT32_MIN, INT32_MIN};
  for (const auto* fibre : strong) {
    const auto& ijk = model.nodeIjk[model.elementNodes[fibre->element][0]];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], ijk[a]);
      hi[a] = std::max(hi[a], ijk[a]);
    }
  }
  const std::int32_t longest = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) + 1;
  int s = std::max(1, static_cast<int>(std::ceil(double(longest) / alongLongest)));
  for (;; ++s) {
    // Cell → the heaviest pair in it; std::map keeps the choice independent of the input order.
    std::map<std::array<std::int32_t, 4>, const solver::ElementFibre*> cells;
    for (const auto* fibre : strong) {
      const auto& ijk = model.nodeIjk[model.elementNodes[fibre->element][0]];
      const std::array<std::int32_t, 4> cell{fibre->muscle, (ijk[0] - lo[0]) / s, (ijk[1] - lo[1]) / s,
                                             (ijk[2] - lo[2]) / s};
      auto [it, added] = cells.emplace(cell, fibre);
      if (!added && (fibre->weight > it->second->weight ||
                     (fibre->weight == it->second->weight && fibre->element < it->second->element)))
        it->second = fibre;
    }
    if (cells.size() > maxGlyphs) continue;
    std::vector<FibreGlyph> glyphs;
    for (const auto& [cell, fibre] : cells) {
      FibreGlyph glyph;
      glyph.element = fibre->element;
      glyph.muscle = fibre->muscle;
      const auto corner = model.nodePosition(model.elementNodes[fibre->element][0]);
      for (int a = 0; a < 3; ++a) glyph.centre[a] = corner[a] + 0.5 * model.frame.voxelSize[a];
      glyph.direction = fibre->direction;
      glyphs.push_back(glyph);
    }
    std::sort(glyphs.begin(), glyphs.end(), [](const FibreGlyph& a, const FibreGlyph& b) {
      return a.muscle != b.muscle ? a.muscle < b.muscle : a.element < b.element;
    });
    *stride = s;
    return glyphs;
  }
}

std::vector<double> surfaceStress(const solver::SolverModel& model, const solver::BoundSurface& surface,
                                  const std::vector<float>& vonMises) {
  std::vector<double> nodeSum(model.nodeCount(), 0.0);
  std::vector<std::int32_t> nodeCount(model.nodeCount(), 0);
  for (std::size_t e = 0; e < model.elementCount(); ++e)
    for (std::int32_t node : model.elementNodes[e]) {
      nodeSum[node] += vonMises[e];
      ++nodeCount[node];
    }
  std::vector<double> stress(surface.element.size());
  for (std::size_t v = 0; v < stress.size(); ++v) {
    const auto& nodes = model.elementNodes[surface.element[v]];
    const auto& w = surface.weights[v];
    double value = 0;
    for (int c = 0; c < 8; ++c) {
      // Corner c's trilinear weight: w_i on the first node's side of axis i, 1 − w_i on the other.
      double N = 1.0;
      for (int axis = 0; axis < 3; ++axis) N *= kHexCorners[c][axis] ? 1.0 - w[axis] : w[axis];
      value += N * nodeSum[nodes[c]] / nodeCount[nodes[c]];
    }
    // Extrapolated vertices (weights outside [0, 1]) must not show a negative stress.
    stress[v] = std::max(0.0, value);
  }
  return stress;
}

double stressScaleTop(const std::vector<double>& values) {
  if (values.empty()) return 1e-6;
  std::vector<double> sorted = values;
  const std::size_t rank = static_cast<std::size_t>(std::floor(0.99 * double(sorted.size() - 1)));
  std::nth_element(sorted.begin(), sorted.begin() + rank, sorted.end());
  const double top = sorted[rank];
  if (!(top > 0)) return 1e-6;
  const double unit = std::pow(10.0, std::floor(std::log10(top)) - 1);
  return std::ceil(top / unit - 1e-9) * unit;
}

}  // namespace hexflesh::report
