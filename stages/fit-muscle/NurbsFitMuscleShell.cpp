#include "hexflesh/fit-muscle/NurbsFitMuscleShell.h"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hexflesh/fit-muscle/BSplineLeastSquares.h"
#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The plane through the muscle: its centre, thickness normal and two in-plane axes, across and along.
struct ShellPlane {
  Eigen::Vector3d centre, normal, across, along;
  Eigen::Vector2d project(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - centre;
    return {d.dot(across), d.dot(along)};
  }
  double height(const Eigen::Vector3d& x) const { return (x - centre).dot(normal); }
  Eigen::Vector3d point(const Eigen::Vector2d& q, double h) const {
    return centre + q.x() * across + q.y() * along + h * normal;
  }
};

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Eigen::Vector3d areaCentroid(const SurfaceMesh& mesh, double* totalArea = nullptr) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[std::size_t(t[0])], &b = mesh.vertices[std::size_t(t[1])],
                          &c = mesh.vertices[std::size_t(t[2])];
    const double triangleArea = 0.5 * (b - a).cross(c - a).norm();
    sum += triangleArea * (a + b + c) / 3.0;
    area += triangleArea;
  }
  if (!(area > 0)) throw Error(fmt::format("muscle '{}': the mesh has no area", mesh.name));
  if (totalArea) *totalArea = area;
  return sum / area;
}

/// Largest-eigenvalue eigenvector of a symmetric matrix, signed so that its largest component is positive.
Eigen::Vector3d principalAxis(const Eigen::Matrix3d& matrix) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(matrix);
  Eigen::Vector3d axis = solver.eigenvectors().col(2);
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  return axis[largest] < 0 ? Eigen::Vector3d(-axis) : axis;
}

/// The principal axis of the surface's area in the plane across `normal`.
Eigen::Vector3d inPlanePrincipalAxis(const SurfaceMesh& mesh, const Eigen::Vector3d& centre,
                                     const Eigen::Vector3d& normal) {
  const Eigen::Matrix3d project = Eigen::Matrix3d::Identity() - normal * normal.transpose();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[std::size_t(t[0])], &b = mesh.vertices[std::size_t(t[1])],
                          &c = mesh.vertices[std::size_t(t[2])];
    const Eigen::Vector3d d = project * ((a + b + c) / 3.0 - centre);
    covariance += 0.5 * (b - a).cross(c - a).norm() * d * d.transpose();
  }
  return principalAxis(covariance);
}

ShellPlane makePlane(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, const Eigen::Vector3d& along) {
  ShellPlane plane{centre, normal, Eigen::Vector3d::Zero(), (along - along.dot(normal) * normal).normalized()};
  plane.across = plane.along.cross(normal);
  return plane;
}

/// The heights along the normal where lines through the plane cross the mesh: its triangles binned by
/// their outline in the plane, each line tested against its bin's triangles (closed barycentric test,
/// so a line through an edge finds it twice rather than never).
class ShellCrossings {
 public:
  ShellCrossings(const SurfaceMesh& mesh, const ShellPlane& plane) : mesh_(mesh) {
    projected_.reserve(mesh.vertices.size());
    heights_.reserve(mesh.vertices.size());
    for (const auto& v : mesh.vertices) {
      projected_.push_back(plane.project(v));
      heights_.push_back(plane.height(v));
      low_ = low_.cwiseMin(projected_.back());
      high_ = high_.cwiseMax(projected_.back());
    }
    cells_ = std::max(1, std::min(512, int(std::sqrt(double(mesh.triangles.size()) / 4.0))));
    cellSize_ = (high_ - low_).cwiseMax(1e-9) / cells_;
    bins_.resize(std::size_t(cells_) * std::size_t(cells_));
    for (std::int32_t f = 0; f < std::int32_t(mesh.triangles.size()); ++f) {
      Eigen::Vector2d a = projected_[std::size_t(mesh.triangles[std::size_t(f)][0])], b = a;
      for (int c = 1; c < 3; ++c) {
        a = a.cwiseMin(projected_[std::size_t(mesh.triangles[std::size_t(f)][c])]);
        b = b.cwiseMax(projected_[std::size_t(mesh.triangles[std::size_t(f)][c])]);
      }
      const auto [i0, j0] = cellOf(a);
      const auto [i1, j1] = cellOf(b);
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) bins_[std::size_t(i) + std::size_t(cells_) * std::size_t(j)].push_back(f);
    }
  }
  const std::vector<Eigen::Vector2d>& projected() const { return projected_; }

  /// The lowest and highest crossing of the line through q, or false (back and front untouched) for
  /// fewer than two distinct ones.
  bool faces(const Eigen::Vector2d& q, double& backFace, double& frontFace) const {
    if ((q.array() < low_.array()).any() || (q.array() > high_.array()).any()) return false;
    const auto [i, j] = cellOf(q);
    double back = std::numeric_limits<double>::infinity(), front = -back;
    int crossings = 0;
    for (const std::int32_t f : bins_[std::size_t(i) + std::size_t(cells_) * std::size_t(j)]) {
      const auto& t = mesh_.triangles[std::size_t(f)];
      const Eigen::Vector2d &a = projected_[std::size_t(t[0])], &b = projected_[std::size_t(t[1])],
                            &c = projected_[std::size_t(t[2])];
      const double area = cross2(b - a, c - a);
      if (area == 0) continue;
      const double wa = cross2(b - q, c - q) / area, wb = cross2(c - q, a - q) / area, wc = 1.0 - wa - wb;
      constexpr double kEdge = -1e-12;
      if (wa < kEdge || wb < kEdge || wc < kEdge) continue;
      const double h = wa * heights_[std::size_t(t[0])] + wb * heights_[std::size_t(t[1])] + wc * heights_[std::size_t(t[2])];
      back = std::min(back, h);
      front = std::max(front, h);
      ++crossings;
    }
    if (crossings < 2 || !(front > back)) return false;
    backFace = back;
    frontFace = front;
    return true;
  }

 private:
  std::pair<int, int> cellOf(const Eigen::Vector2d& q) const {
    const Eigen::Vector2d r = (q - low_).cwiseQuotient(cellSize_);
    return {std::clamp(int(std::floor(r.x())), 0, cells_ - 1), std::clamp(int(std::floor(r.y())), 0, cells_ - 1)};
  }
  const SurfaceMesh& mesh_;
  std::vector<Eigen::Vector2d> projected_;
  std::vector<double> heights_;
  Eigen::Vector2d low_{Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity())};
  Eigen::Vector2d high_{-low_};
  Eigen::Vector2d cellSize_;
  int cells_ = 1;
  std::vector<std::vector<std::int32_t>> bins_;
};

/// How a fan or ring's outline reaches round its centre: the inner and outer radius per angle bin,
/// from every triangle over the bins its angles span (so that a bin between vertices still sees the
/// rim), widened to its neighbours' extremes and padded, so that the band holds the whole outline.
class RadialOutline {
 public:
  RadialOutline(const SurfaceMesh& mesh, const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                const Eigen::Vector2d& reference, double startAngle, double endAngle, bool periodic, int bins)
      : start_(startAngle), end_(endAngle), periodic_(periodic), inner_(std::size_t(bins), kNaN),
        outer_(std::size_t(bins), kNaN) {
    for (const auto& t : mesh.triangles) {
      double angles[3], radii[3];
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector2d d = points[std::size_t(t[c])] - centre;
        radii[c] = d.norm();
        angles[c] = relativeAngle(reference, d);
      }
      // Unwrapped round the first corner: a triangle across the angle's cut spans a little, not a turn.
      for (int c = 1; c < 3; ++c) angles[c] = angles[0] + std::remainder(angles[c] - angles[0], 2 * kPi);
      const double low = std::min({angles[0], angles[1], angles[2]}), high = std::max({angles[0], angles[1], angles[2]});
      if (high - low > 0.5 * kPi) continue;  // a triangle round the centre itself: no radius to take
      const double nearest = std::min({radii[0], radii[1], radii[2]}), farthest = std::max({radii[0], radii[1], radii[2]});
      const int first = int(std::floor((low - start_) / binWidth())), last = int(std::floor((high - start_) / binWidth()));
      for (int k = first; k <= last; ++k) {
        if (!periodic_ && (k < 0 || k >= bins)) continue;
        const std::size_t b = std::size_t(neighbour(k, 0));
        inner_[b] = std::isnan(inner_[b]) ? nearest : std::min(inner_[b], nearest);
        outer_[b] = std::isnan(outer_[b]) ? farthest : std::max(outer_[b], farthest);
      }
    }
    fillEmptyBins(inner_);
    fillEmptyBins(outer_);
    const std::vector<double> inner = inner_, outer = outer_;
    double largest = 0;
    for (int b = 0; b < bins; ++b)
      for (int k = -1; k <= 1; ++k) {
        const int n = neighbour(b, k);
        inner_[std::size_t(b)] = std::min(inner_[std::size_t(b)], inner[std::size_t(n)]);
        outer_[std::size_t(b)] = std::max(outer_[std::size_t(b)], outer[std::size_t(n)]);
        largest = std::max(largest, outer_[std::size_t(b)]);
      }
    for (int b = 0; b < bins; ++b) {
      inner_[std::size_t(b)] = std::max(0.0, inner_[std::size_t(b)] - 0.02 * largest);
      outer_[std::size_t(b)] += 0.02 * largest;
    }
  }
  /// The signed angle from `reference` to d, in (−π, π].
  static double relativeAngle(const Eigen::Vector2d& reference, const Eigen::Vector2d& d) {
    return std::atan2(cross2(reference, d), reference.dot(d));
  }
  double inner(double angle) const { return interpolate(inner_, angle); }
  double outer(double angle) const { return interpolate(outer_, angle); }
  double smallestInner() const { return *std::min_element(inner_.begin(), inner_.end()); }
  double meanOuter() const {
    double sum = 0;
    for (double r : outer_) sum += r;
    return sum / double(outer_.size());
  }

 private:
  int bins() const { return int(inner_.size()); }
  double binWidth() const { return (end_ - start_) / bins(); }
  int neighbour(int b, int k) const {
    return periodic_ ? (((b + k) % bins()) + bins()) % bins() : std::clamp(b + k, 0, bins() - 1);
  }
  void fillEmptyBins(std::vector<double>& values) const {
    for (int gap = 1; gap < bins(); ++gap)
      for (int b = 0; b < bins(); ++b) {
        if (!std::isnan(values[std::size_t(b)])) continue;
        for (int k : {-gap, gap}) {
          const int n = neighbour(b, k);
          if (!std::isnan(values[std::size_t(n)])) {
            values[std::size_t(b)] = values[std::size_t(n)];
            break;
          }
        }
      }
  }
  double interpolate(const std::vector<double>& values, double angle) const {
    const double t = (angle - start_) / binWidth() - 0.5;
    const int b = int(std::floor(t));
    const double f = t - b;
    return (1 - f) * values[std::size_t(neighbour(b, 0))] + f * values[std::size_t(neighbour(b, 1))];
  }
  double start_, end_;
  bool periodic_;
  std::vector<double> inner_, outer_;
};

/// How the fan's outline narrows along `axis` (unit, in the plane): the widths of 20 slabs across it,
/// fitted by a line w(s) = α + β s, and the midline likewise. The three slabs at each end are left out:
/// there the rounded ends of a fan cut its straight sides.
struct Taper {
  double ratio = 1;                             ///< fitted width at the narrow end over that at the wide end
  Eigen::Vector2d apex = Eigen::Vector2d::Zero();  ///< where the fitted width reaches zero, in plane coordinates
  bool valid = false;                           ///< false if the width does not shrink towards an end
};

Taper measureTaper(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& axis) {
  constexpr int kSlabs = 20, kTrimmed = 3;
  const Eigen::Vector2d side(-axis.y(), axis.x());
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& p : points) {
    low = std::min(low, p.dot(axis));
    high = std::max(high, p.dot(axis));
  }
  std::vector<double> lowest(kSlabs, std::numeric_limits<double>::infinity()), highest(kSlabs, -lowest[0]);
  std::vector<int> count(kSlabs, 0);
  for (const auto& p : points) {
    const int slab = std::clamp(int((p.dot(axis) - low) / (high - low) * kSlabs), 0, kSlabs - 1);
    lowest[std::size_t(slab)] = std::min(lowest[std::size_t(slab)], p.dot(side));
    highest[std::size_t(slab)] = std::max(highest[std::size_t(slab)], p.dot(side));
    ++count[std::size_t(slab)];
  }
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d widthRhs = Eigen::Vector2d::Zero(), middleRhs = Eigen::Vector2d::Zero();
  for (int slab = kTrimmed; slab + kTrimmed < kSlabs; ++slab) {
    if (count[std::size_t(slab)] < 3) continue;
    const double s = low + (slab + 0.5) * (high - low) / kSlabs;
    const Eigen::Vector2d row(1.0, s);
    normal += row * row.transpose();
    widthRhs += row * (highest[std::size_t(slab)] - lowest[std::size_t(slab)]);
    middleRhs += row * 0.5 * (highest[std::size_t(slab)] + lowest[std::size_t(slab)]);
  }
  Taper taper;
  if (std::abs(normal.determinant()) < 1e-12 * normal.squaredNorm()) return taper;
  const Eigen::Vector2d width = normal.ldlt().solve(widthRhs), middle = normal.ldlt().solve(middleRhs);
  const double atLow = width[0] + width[1] * low, atHigh = width[0] + width[1] * high;
  if (!(std::max(atLow, atHigh) > 0) || width[1] == 0) return taper;
  taper.ratio = std::max(0.0, std::min(atLow, atHigh)) / std::max(atLow, atHigh);
  const double s = -width[0] / width[1];
  taper.apex = s * axis + (middle[0] + middle[1] * s) * side;
  taper.valid = !(s > low && s < high);
  return taper;
}

/// The lines of the chart: their positions in the plane and the parameters (u, v) they stand for.
struct ShellChart {
  int across = 0, along = 0;  ///< lines per direction (index i across or round, j along or radial)
  bool periodic = false;      ///< the across index wraps (rings)
  std::vector<double> u, v;   ///< their parameters in [0, 1]
  std::vector<Eigen::Vector2d> positions;  ///< i + across * j
};

ShellChart rectangleChart(const std::vector<Eigen::Vector2d>& points, int across, int along) {
  Eigen::Vector2d low = points.front(), high = low;
  for (const auto& p : points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const Eigen::Vector2d margin = 0.02 * (high - low);
  low -= margin;
  high += margin;
  ShellChart chart{across, along, false, {}, {}, {}};
  for (int i = 0; i < across; ++i) chart.u.push_back(double(i) / (across - 1));
  for (int j = 0; j < along; ++j) chart.v.push_back(double(j) / (along - 1));
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < across; ++i)
      chart.positions.emplace_back(low.x() + chart.u[std::size_t(i)] * (high.x() - low.x()),
                                   low.y() + chart.v[std::size_t(j)] * (high.y() - low.y()));
  return chart;
}

/// Angle and radius round `centre`: the angle from `reference` over [start, end] (a full turn for a
/// ring, periodic), the radius between the outline's inner and outer edge at that angle.
ShellChart polarChart(const SurfaceMesh& mesh, const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                      const Eigen::Vector2d& reference, double start, double end, bool periodic, int across,
                      int along) {
  const RadialOutline outline(mesh, points, centre, reference, start, end, periodic, across);
  ShellChart chart{across, along, periodic, {}, {}, {}};
  for (int i = 0; i < across; ++i) chart.u.push_back(periodic ? double(i) / across : double(i) / (across - 1));
  for (int j = 0; j < along; ++j) chart.v.push_back(double(j) / (along - 1));
  const Eigen::Rotation2Dd toReference(std::atan2(reference.y(), reference.x()));
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < across; ++i) {
      const double angle = start + chart.u[std::size_t(i)] * (end - start);
      const double r = outline.inner(angle) + chart.v[std::size_t(j)] * (outline.outer(angle) - outline.inner(angle));
      chart.positions.push_back(centre + toReference * Eigen::Vector2d(r * std::cos(angle), r * std::sin(angle)));
    }
  return chart;
}

/// Continues known values along each line of constant i (along the fibres of a sheet or fan, radially
/// in a ring) over the unknown (NaN) ones: linearly across a gap, constant past the last known value,
/// so that the faces change along the fibres only where the muscle does.
void fillAlongColumns(const ShellChart& chart, std::vector<double>& values) {
  for (int i = 0; i < chart.across; ++i) {
    auto at = [&](int j) -> double& { return values[std::size_t(i + chart.across * j)]; };
    int previous = -1;
    for (int j = 0; j <= chart.along; ++j) {
      if (j < chart.along && std::isnan(at(j))) continue;
      if (previous < 0 && j < chart.along)
        for (int g = 0; g < j; ++g) at(g) = at(j);
      else if (previous >= 0 && j == chart.along)
        for (int g = previous + 1; g < j; ++g) at(g) = at(previous);
      else if (previous >= 0)
        for (int g = previous + 1; g < j; ++g) at(g) = at(previous) + (at(j) - at(previous)) * (g - previous) / (j - previous);
      previous = j < chart.along ? j : previous;
    }
  }
}

/// Continues known values harmonically over the unknown (NaN) ones of the chart's grid: the discrete
/// Laplace equation over 4-neighbours (wrapping across a periodic chart), known values held.
void fillHarmonically(const ShellChart& chart, std::vector<double>& values, const std::string& where) {
  const int n0 = chart.across, n1 = chart.along;
  std::vector<int> unknown(values.size(), -1);
  int count = 0;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (std::isnan(values[k])) unknown[k] = count++;
  if (count == int(values.size())) throw Error(where + ": no line through the chart crosses the muscle");
  if (count == 0) return;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(count);
  for (int j = 0; j < n1; ++j)
    for (int i = 0; i < n0; ++i) {
      const int row = unknown[std::size_t(i + n0 * j)];
      if (row < 0) continue;
      const int neighbours[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      double diagonal = 0;
      for (const auto& nb : neighbours) {
        int a = nb[0];
        const int b = nb[1];
        if (chart.periodic) a = (a + n0) % n0;
        if (a < 0 || a >= n0 || b < 0 || b >= n1) continue;
        diagonal += 1;
        const std::size_t k = std::size_t(a + n0 * b);
        if (unknown[k] >= 0)
          entries.emplace_back(row, unknown[k], -1.0);
        else
          rhs[row] += values[k];
      }
      entries.emplace_back(row, row, diagonal);
    }
  Eigen::SparseMatrix<double> matrix(count, count);
  matrix.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(matrix);
  const Eigen::VectorXd solution = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !solution.allFinite())
    throw Error(where + ": the faces cannot be continued over the lines that miss the muscle (a part of the chart "
                        "is cut off from every crossing)");
  for (std::size_t k = 0; k < values.size(); ++k)
    if (unknown[k] >= 0) values[k] = solution[unknown[k]];
}

/// Control net (n_i × n_j, periodic across: the last `degree` columns repeat the first) of the
/// tensor-product least-squares surface through the chart's grid of points.
std::vector<Eigen::Vector3d> fitGridSurface(const ShellChart& chart, const std::vector<Eigen::Vector3d>& points,
                                            const NurbsVolume& volume) {
  const int p0 = volume.degrees[0], p1 = volume.degrees[1];
  const int n0 = volume.counts[0], n1 = volume.counts[1];
  const int columns0 = chart.periodic ? n0 - p0 : n0;
  const Eigen::MatrixXd design0 = designMatrix(volume.knots[0], p0, n0, chart.u, columns0);
  const Eigen::MatrixXd design1 = designMatrix(volume.knots[1], p1, n1, chart.v, n1);
  Eigen::MatrixXd data(chart.across, 3 * chart.along);  // row i, column 3j + xyz
  for (int j = 0; j < chart.along; ++j)
    for (int i = 0; i < chart.across; ++i)
      data.block(i, 3 * j, 1, 3) = points[std::size_t(i + chart.across * j)].transpose();
  const Eigen::MatrixXd acrossFit = leastSquares(design0, data);  // columns0 × 3 along
  Eigen::MatrixXd alongData(chart.along, 3 * columns0);
  for (int i = 0; i < columns0; ++i)
    for (int j = 0; j < chart.along; ++j) alongData.block(j, 3 * i, 1, 3) = acrossFit.block(i, 3 * j, 1, 3);
  const Eigen::MatrixXd net = leastSquares(design1, alongData);  // n1 × 3 columns0
  std::vector<Eigen::Vector3d> control(std::size_t(n0) * std::size_t(n1));
  for (int j = 0; j < n1; ++j)
    for (int i = 0; i < n0; ++i) control[std::size_t(i + n0 * j)] = net.block(j, 3 * (i % columns0), 1, 3).transpose();
  return control;
}

/// Everything the fit of one shape decided before the faces: the plane, the chart, the volume's form.
struct ShellLayout {
  ShellPlane plane;
  ShellChart chart;
  Eigen::Vector2d apex = Eigen::Vector2d::Zero();
};

/// The fibre axis the attachments give: from the origin's centroid towards the insertion's.
Eigen::Vector3d attachmentAxis(const SurfaceMesh& mesh, const MuscleAttachments& attachments,
                               const Eigen::Vector3d& normal, const std::string& where) {
  const Eigen::Vector3d span =
      vertexCentroid(mesh, attachments.insertion) - vertexCentroid(mesh, attachments.origin);
  const Eigen::Vector3d inPlane = span - span.dot(normal) * normal;
  if (!(inPlane.norm() > 0.2 * span.norm()) || !(span.norm() > 0))
    throw Error(where + ": the origin and insertion lie on either side of the muscle's thickness, not at its two "
                        "ends: give regions at the ends the fibres run between");
  return span.normalized();
}

ShellLayout layoutShell(const SurfaceMesh& mesh, MuscleShape shape, const MuscleAttachments& attachments,
                        const FitMuscleShellOptions& options, const std::string& where) {
  const Eigen::Vector3d centre = areaCentroid(mesh);
  Eigen::Vector3d normal = shellNormal(mesh);
  Eigen::Vector3d along = inPlanePrincipalAxis(mesh, centre, normal);
  if (attachments.given() && shape != MuscleShape::Ring) {
    // The lines through the sheet run across the attachment axis, not along the mean normal: then each
    // line of constant `across` lies in a plane that holds the axis, so that on a sheet that wraps round
    // (the frontalis round the forehead) the fibres keep to the axis rather than tilting with the wrap.
    along = attachmentAxis(mesh, attachments, normal, where);
    normal = (normal - normal.dot(along) * along).normalized();
  }
  const int spans0 = options.controlPointsAcross - options.degree, spans1 = options.controlPointsAlong - options.degree;
  ShellLayout layout{makePlane(centre, normal, along), {}, Eigen::Vector2d::Zero()};
  std::vector<Eigen::Vector2d> points;
  for (const auto& v : mesh.vertices) points.push_back(layout.plane.project(v));
  if (shape == MuscleShape::Sheet) {
    layout.chart = rectangleChart(points, options.linesPerSpan * spans0 + 1, options.linesPerSpan * spans1 + 1);
  } else if (shape == MuscleShape::Ring) {
    const RadialOutline outline(mesh, points, Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), -kPi, kPi, true, 64);
    if (!(outline.smallestInner() > 0.1 * outline.meanOuter()))
      throw Error(fmt::format("{}: no opening round its centre (the innermost vertex lies {:.2f} mm from it): fit it "
                              "as a sheet or fan, or give --origin and --insertion for a harmonic field",
                              where, outline.smallestInner()));
    layout.chart = polarChart(mesh, points, Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), 0.0, 2 * kPi, true,
                              options.linesPerSpan * options.controlPointsAlong, options.linesPerSpan * spans0 + 1);
  } else {
    Taper taper = measureTaper(points, Eigen::Vector2d::UnitY());
    if (!attachments.given()) {
      const Taper acrossTaper = measureTaper(points, Eigen::Vector2d::UnitX());
      if (acrossTaper.valid && (!taper.valid || acrossTaper.ratio < taper.ratio)) {
        layout.plane = makePlane(centre, normal, layout.plane.across);
        points.clear();
        for (const auto& v : mesh.vertices) points.push_back(layout.plane.project(v));
        taper = measureTaper(points, Eigen::Vector2d::UnitY());
      }
    }
    // A fan narrows clearly; a sheet of nearly even width would put its apex far away, its fibres parallel.
    if (!taper.valid || taper.ratio > 0.7)
      throw Error(fmt::format("{}: it does not narrow towards one end as a fan does (its narrow end is {:.2f} of its "
                              "wide end's width): fit it as a sheet",
                              where, taper.valid ? taper.ratio : 1.0));
    layout.apex = taper.apex;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) mean += p;
    const Eigen::Vector2d reference = (mean / double(points.size()) - taper.apex).normalized();
    double lowest = kPi, highest = -kPi;
    for (const auto& p : points) {
      const double angle = RadialOutline::relativeAngle(reference, p - taper.apex);
      lowest = std::min(lowest, angle);
      highest = std::max(highest, angle);
    }
    if (!(highest - lowest < 0.9 * kPi))
      throw Error(fmt::format("{}: its outline spans {:.0f} degrees round the apex its width points to, too wide for a "
                              "fan: fit it as a sheet",
                              where, (highest - lowest) * 180 / kPi));
    const double margin = 0.02 * (highest - lowest);
    // Angle across (index i), radius along (index j): the fibres are the radii.
    layout.chart = polarChart(mesh, points, taper.apex, reference, lowest - margin, highest + margin, false,
                              options.linesPerSpan * spans0 + 1, options.linesPerSpan * spans1 + 1);
  }
  return layout;
}

/// Measures the fitted faces against the crossings (the lines that crossed the muscle) and moves each
/// face out along n by 1.1 times the largest distance a crossing lay beyond it, plus 0.01 mm: between
/// the lines the mesh may reach a little further than at them.
FitMuscleShellReport padFacesToHoldTheCrossings(const ShellChart& chart, const Eigen::Vector3d& n,
                                                const std::vector<Eigen::Vector3d>& backPoints,
                                                const std::vector<Eigen::Vector3d>& frontPoints,
                                                const std::vector<double>& backData,
                                                const std::vector<double>& frontData, NurbsVolume& volume) {
  FitMuscleShellReport found;
  double sumSquares = 0, backExcess = 0, frontExcess = 0;
  int measured = 0;
  for (int j = 0; j < chart.along; ++j)
    for (int i = 0; i < chart.across; ++i) {
      const std::size_t k = std::size_t(i + chart.across * j);
      if (std::isnan(backData[k]) || std::isnan(frontData[k])) continue;
      for (int side = 0; side < 2; ++side) {
        Eigen::Vector3d fitted;
        evaluateNurbsVolume(volume, Eigen::Vector3d(chart.u[std::size_t(i)], chart.v[std::size_t(j)], side), fitted);
        const Eigen::Vector3d data = side ? frontPoints[k] : backPoints[k];
        const double deviation = (fitted - data).norm();
        found.maxFitDeviation = std::max(found.maxFitDeviation, deviation);
        sumSquares += deviation * deviation;
        ++measured;
        if (side)
          frontExcess = std::max(frontExcess, (data - fitted).dot(n));
        else
          backExcess = std::max(backExcess, (fitted - data).dot(n));
      }
    }
  found.rmsFitDeviation = measured ? std::sqrt(sumSquares / measured) : 0.0;
  const double backPad = 1.1 * backExcess + 0.01, frontPad = 1.1 * frontExcess + 0.01;
  const std::size_t layer = volume.homogeneousControlPoints.size() / 2;
  for (std::size_t c = 0; c < layer; ++c) {
    volume.homogeneousControlPoints[c].head<3>() -= backPad * n;
    volume.homogeneousControlPoints[layer + c].head<3>() += frontPad * n;
  }
  found.padding = std::max(backPad, frontPad);
  return found;
}

NurbsVolume emptyShellVolume(const std::string& name, MuscleShape shape, const FitMuscleShellOptions& options) {
  NurbsVolume volume;
  volume.name = name;
  const int p = options.degree;
  volume.degrees = {p, p, 1};
  volume.knots[2] = {0.0, 0.0, 1.0, 1.0};
  if (shape == MuscleShape::Ring) {
    volume.counts = {options.controlPointsAlong + p, options.controlPointsAcross, 2};
    volume.knots[0] = periodicUniformKnots(options.controlPointsAlong, p);
    volume.closedDirection = 0;
    volume.alongDirection = 0;
  } else {
    volume.counts = {options.controlPointsAcross, options.controlPointsAlong, 2};
    volume.knots[0] = clampedUniformKnots(volume.counts[0], p);
    volume.closedDirection = -1;
    volume.alongDirection = 1;
  }
  volume.knots[1] = clampedUniformKnots(volume.counts[1], p);
  volume.collapsedDirection = -1;
  return volume;
}

}  // namespace

const char* muscleShapeName(MuscleShape shape) {
  switch (shape) {
    case MuscleShape::Auto:
      return "auto";
    case MuscleShape::Tube:
      return "tube";
    case MuscleShape::Sheet:
      return "sheet";
    case MuscleShape::Ring:
      return "ring";
    case MuscleShape::Fan:
      return "fan";
  }
  return "?";
}

MuscleShape parseMuscleShape(const std::string& text, const std::string& where) {
  for (MuscleShape shape :
       {MuscleShape::Auto, MuscleShape::Tube, MuscleShape::Sheet, MuscleShape::Ring, MuscleShape::Fan})
    if (text == muscleShapeName(shape)) return shape;
  throw Error(fmt::format("{} '{}': expected auto, tube, sheet, ring or fan", where, text));
}

void FitMuscleShellOptions::check() const {
  if (degree < 1 || degree > kMaxNurbsDegree)
    throw Error(fmt::format("--degree {} must be in 1..{}", degree, kMaxNurbsDegree));
  if (controlPointsAcross < degree + 1 || controlPointsAcross > 200)
    throw Error(fmt::format("--across {} must be in {}..200 (at least --degree + 1)", controlPointsAcross, degree + 1));
  if (controlPointsAlong < degree + 1 || controlPointsAlong > 200)
    throw Error(fmt::format("--along {} must be in {}..200 (at least --degree + 1)", controlPointsAlong, degree + 1));
  if (linesPerSpan < 2 || linesPerSpan > 64) throw Error(fmt::format("--lines-per-span {} must be in 2..64", linesPerSpan));
}

Eigen::Vector3d shellNormal(const SurfaceMesh& mesh) {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[std::size_t(t[0])], &b = mesh.vertices[std::size_t(t[1])],
                          &c = mesh.vertices[std::size_t(t[2])];
    const Eigen::Vector3d areaNormal = 0.5 * (b - a).cross(c - a);
    const double area = areaNormal.norm();
    if (area > 0) covariance += areaNormal * areaNormal.transpose() / area;
  }
  return principalAxis(covariance);
}

MuscleShape classifyMuscleShape(const SurfaceMesh& mesh, std::string* reason) {
  double area = 0;
  const Eigen::Vector3d centre = areaCentroid(mesh, &area), normal = shellNormal(mesh);
  const ShellPlane plane = makePlane(centre, normal, inPlanePrincipalAxis(mesh, centre, normal));
  const ShellCrossings crossings(mesh, plane);
  const std::vector<Eigen::Vector2d>& points = crossings.projected();
  auto say = [&](MuscleShape shape, const std::string& why) {
    if (reason) *reason = why;
    return shape;
  };
  double back = 0, front = 0;
  if (!crossings.faces(Eigen::Vector2d::Zero(), back, front)) {
    const RadialOutline outline(mesh, points, Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), -kPi, kPi, true, 12);
    if (outline.smallestInner() > 0.25 * outline.meanOuter())
      return say(MuscleShape::Ring, fmt::format("its outline surrounds an opening of radius {:.2f} mm round its centre",
                                                outline.smallestInner()));
  }
  Eigen::Vector2d low = points.front(), high = low;
  for (const auto& p : points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const double thickness = 2.0 * std::abs(enclosedVolume(mesh)) / area, width = (high - low).minCoeff();
  if (thickness > 0.25 * width)
    return say(MuscleShape::Tube,
               fmt::format("it is thick: 2 volume / area {:.2f} mm against {:.2f} mm across", thickness, width));
  const Taper along = measureTaper(points, Eigen::Vector2d::UnitY()), across = measureTaper(points, Eigen::Vector2d::UnitX());
  const double ratio = std::min(along.valid ? along.ratio : 1.0, across.valid ? across.ratio : 1.0);
  if (ratio < 0.4)
    return say(MuscleShape::Fan, fmt::format("{:.2f} mm thick, it narrows to {:.2f} of its width at one end", thickness, ratio));
  return say(MuscleShape::Sheet, fmt::format("{:.2f} mm thick over {:.1f} x {:.1f} mm", thickness, high.x() - low.x(),
                                             high.y() - low.y()));
}

NurbsVolume fitNurbsMuscleShell(const SurfaceMesh& mesh, MuscleShape shape, const MuscleAttachments& attachments,
                                const FitMuscleShellOptions& options, FitMuscleShellReport* report) {
  options.check();
  const std::string where = fmt::format("muscle '{}' ({})", mesh.name, mesh.file.string());
  if (shape != MuscleShape::Sheet && shape != MuscleShape::Ring && shape != MuscleShape::Fan)
    throw Error(fmt::format("{}: fitNurbsMuscleShell fits sheets, rings and fans, not {}", where, muscleShapeName(shape)));
  if (mesh.triangles.empty()) throw Error(where + ": the mesh has no triangles");
  const ShellLayout layout = layoutShell(mesh, shape, attachments, options, where);
  const ShellChart& chart = layout.chart;
  const ShellCrossings crossings(mesh, layout.plane);
  const std::size_t lines = chart.positions.size();
  std::vector<double> back(lines, kNaN), front(lines, kNaN);
  int through = 0;
  for (std::size_t k = 0; k < lines; ++k) through += crossings.faces(chart.positions[k], back[k], front[k]);
  const std::vector<double> backData = back, frontData = front;  // NaN where the line misses the muscle
  for (std::vector<double>* face : {&back, &front}) {
    fillAlongColumns(chart, *face);
    fillHarmonically(chart, *face, where);
  }

  NurbsVolume volume = emptyShellVolume(mesh.name, shape, options);
  std::vector<Eigen::Vector3d> backPoints, frontPoints;
  for (std::size_t k = 0; k < lines; ++k) {
    backPoints.push_back(layout.plane.point(chart.positions[k], back[k]));
    frontPoints.push_back(layout.plane.point(chart.positions[k], std::max(front[k], back[k])));
  }
  const std::vector<Eigen::Vector3d> backNet = fitGridSurface(chart, backPoints, volume),
                                     frontNet = fitGridSurface(chart, frontPoints, volume);
  const std::size_t layer = backNet.size();
  volume.homogeneousControlPoints.resize(2 * layer);
  for (std::size_t c = 0; c < layer; ++c) {
    volume.homogeneousControlPoints[c] << backNet[c], 1.0;
    volume.homogeneousControlPoints[layer + c] << frontNet[c], 1.0;
  }
  checkNurbsVolume(volume, where + ": fitted volume");

  FitMuscleShellReport found = padFacesToHoldTheCrossings(chart, layout.plane.normal, backPoints, frontPoints,
                                                         backData, frontData, volume);
  found.shape = shape;
  found.centre = layout.plane.centre;
  found.normal = layout.plane.normal;
  found.along = layout.plane.along;
  found.apex = layout.plane.point(layout.apex, 0.0);
  found.lines = int(lines);
  found.linesThrough = through;
  if (report) *report = found;
  return volume;
}

}  // namespace hexflesh
