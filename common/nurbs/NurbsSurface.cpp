#include "hexflesh/nurbs/NurbsSurface.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <cmath>

#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

const char* kDirectionName[2] = {"u", "v"};

bool clampedAtBothEnds(const std::vector<double>& knots, int degree) {
  const int last = static_cast<int>(knots.size()) - 1;
  for (int k = 1; k <= degree; ++k)
    if (knots[k] != knots[0] || knots[last - k] != knots[last]) return false;
  return true;
}

NurbsSurfaceDefect atHeader(std::string message) { return {std::move(message), NurbsSurfaceDefect::Where::Header}; }
NurbsSurfaceDefect atKnots(int direction, std::string message) {
  return {std::move(message), NurbsSurfaceDefect::Where::Knots, direction};
}
NurbsSurfaceDefect atPoint(int index, std::string message) {
  return {std::move(message), NurbsSurfaceDefect::Where::ControlPoint, -1, index};
}

}  // namespace

double wrapParameter(double u, double start, double end) {
  if (u >= start && u <= end) return u;
  const double period = end - start;
  double wrapped = std::fmod(u - start, period);
  if (wrapped < 0.0) wrapped += period;
  return start + wrapped;
}

std::optional<NurbsSurfaceDefect> findNurbsSurfaceDefect(const NurbsSurface& surface) {
  for (int d = 0; d < 2; ++d) {
    const int p = surface.degrees[d], n = surface.counts[d];
    if (p < 1 || p > kMaxNurbsDegree)
      return atHeader(fmt::format("degree {} along {} is outside 1..{}", p, kDirectionName[d], kMaxNurbsDegree));
    if (n < p + 1)
      return atHeader(fmt::format("{} control points along {}, a degree {} direction needs at least {}", n,
                                  kDirectionName[d], p, p + 1));
  }
  if (!((surface.closedDirection == 0 && surface.alongDirection == 1) ||
        (surface.closedDirection == 1 && surface.alongDirection == 0)))
    return atHeader(fmt::format("closed direction {} and along direction {} must be u and v, one each",
                                surface.closedDirection, surface.alongDirection));
  const int total = surface.counts[0] * surface.counts[1];
  if (static_cast<int>(surface.controlPoints.size()) != total || static_cast<int>(surface.weights.size()) != total)
    return atHeader(fmt::format("{} control points and {} weights, but count {} x {} = {}",
                                surface.controlPoints.size(), surface.weights.size(), surface.counts[0],
                                surface.counts[1], total));
  for (int d = 0; d < 2; ++d) {
    const auto& knots = surface.knots[d];
    const int p = surface.degrees[d], n = surface.counts[d];
    if (static_cast<int>(knots.size()) != n + p + 1)
      return atKnots(d, fmt::format("knot vector {} has {} values but control count {} + degree {} + 1 = {}",
                                    kDirectionName[d], knots.size(), n, p, n + p + 1));
    for (std::size_t k = 0; k < knots.size(); ++k) {
      if (!std::isfinite(knots[k])) return atKnots(d, fmt::format("knot {} of {} is not finite", k, kDirectionName[d]));
      if (k > 0 && knots[k] < knots[k - 1])
        return atKnots(d, fmt::format("knot vector {} decreases at position {} ({} after {})", kDirectionName[d], k,
                                      knots[k], knots[k - 1]));
    }
    if (!(knots[n] > knots[p]))
      return atKnots(d,
                     fmt::format("knot vector {} has an empty domain [{}, {}]", kDirectionName[d], knots[p], knots[n]));
    for (int k = p + 1; k < n;) {
      int multiplicity = 1;
      while (k + multiplicity < n && knots[k + multiplicity] == knots[k]) ++multiplicity;
      if (multiplicity > p)
        return atKnots(d, fmt::format("interior knot {} of {} is repeated {} times, more than degree {} "
                                      "(the surface would split there)",
                                      knots[k], kDirectionName[d], multiplicity, p));
      k += multiplicity;
    }
  }
  Eigen::AlignedBox3d box;
  for (int i = 0; i < total; ++i) {
    if (!surface.controlPoints[i].allFinite()) return atPoint(i, fmt::format("control point {} is not finite", i));
    if (!(surface.weights[i] > 0.0) || !std::isfinite(surface.weights[i]))
      return atPoint(i, fmt::format("weight {} of control point {} is not positive", surface.weights[i], i));
    box.extend(surface.controlPoints[i]);
  }
  // Closure along the closed direction.
  const int c = surface.closedDirection, a = surface.alongDirection;
  const int p = surface.degrees[c], n = surface.counts[c];
  const auto& knots = surface.knots[c];
  const double pointTolerance = 1e-9 * std::max(box.diagonal().norm(), 1e-300);
  auto indexOf = [&](int closedIndex, int alongIndex) {
    return c == 0 ? surface.index(closedIndex, alongIndex) : surface.index(alongIndex, closedIndex);
  };
  auto sameRow = [&](int first, int second, const char* form) -> std::optional<NurbsSurfaceDefect> {
    for (int j = 0; j < surface.counts[a]; ++j) {
      const int i0 = indexOf(first, j), i1 = indexOf(second, j);
      const double distance = (surface.controlPoints[i0] - surface.controlPoints[i1]).norm();
      const double weightDifference = std::abs(surface.weights[i0] - surface.weights[i1]);
      if (distance > pointTolerance || weightDifference > 1e-9 * surface.weights[i0])
        return atPoint(i1, fmt::format("net is not closed along {} ({}): control point {} (row {} of {}) "
                                       "differs from control point {} (row {}) by {:.3g} mm, weight {} vs {}",
                                       kDirectionName[c], form, i1, second, kDirectionName[c], i0, first, distance,
                                       surface.weights[i1], surface.weights[i0]));
    }
    return std::nullopt;
  };
  if (clampedAtBothEnds(knots, p)) {
    if (auto defect = sameRow(0, n - 1, "clamped form: the last row must equal the first")) return defect;
  } else {
    const int distinct = n - p;
    if (distinct < p + 1)
      return atHeader(
          fmt::format("periodic direction {} has {} distinct control rows (count {} - degree {}), "
                      "it needs at least degree + 1 = {}",
                      kDirectionName[c], distinct, n, p, p + 1));
    const double period = knots[n] - knots[p];
    for (int k = 0; k <= 2 * p; ++k)
      if (std::abs(knots[k + distinct] - knots[k] - period) > 1e-9 * period)
        return atKnots(c, fmt::format("net is not closed along {}: the knot vector is neither clamped at both "
                                      "ends nor periodic (knot {} - knot {} = {} but the period is {})",
                                      kDirectionName[c], k + distinct, k, knots[k + distinct] - knots[k], period));
    for (int k = 0; k < p; ++k)
      if (auto defect = sameRow(k, distinct + k, "periodic form: the last degree rows must repeat the first"))
        return defect;
  }
  return std::nullopt;
}

void checkNurbsSurface(const NurbsSurface& surface, const std::string& context) {
  if (auto defect = findNurbsSurfaceDefect(surface)) throw Error(context + ": " + defect->message);
}

NurbsClosure nurbsSurfaceClosure(const NurbsSurface& surface) {
  const int c = surface.closedDirection;
  return clampedAtBothEnds(surface.knots[c], surface.degrees[c]) ? NurbsClosure::Clamped : NurbsClosure::Periodic;
}

void evaluateNurbsSurface(const NurbsSurface& surface, const Eigen::Vector2d& parameter, Eigen::Vector3d& point,
                          Eigen::Matrix<double, 3, 2>* partials) {
  double values[2][kMaxNurbsDegree + 1], derivatives[2][kMaxNurbsDegree + 1];
  int spans[2];
  for (int d = 0; d < 2; ++d) {
    const double start = surface.domainStart(d), end = surface.domainEnd(d);
    double u = parameter[d];
    u = d == surface.closedDirection ? wrapParameter(u, start, end) : std::min(std::max(u, start), end);
    spans[d] = findKnotSpan(surface.degrees[d], surface.knots[d].data(), surface.counts[d], u);
    basisFunctionsWithDerivatives(spans[d], u, surface.degrees[d], surface.knots[d].data(), values[d], derivatives[d]);
  }
  // Homogeneous sums: A = sum N_i N_j w P, W = sum N_i N_j w, and their derivatives.
  Eigen::Vector4d sum = Eigen::Vector4d::Zero(), sumU = Eigen::Vector4d::Zero(), sumV = Eigen::Vector4d::Zero();
  const int p = surface.degrees[0], q = surface.degrees[1];
  for (int s = 0; s <= q; ++s) {
    const int j = spans[1] - q + s;
    Eigen::Vector4d rowValue = Eigen::Vector4d::Zero(), rowDerivative = Eigen::Vector4d::Zero();
    for (int r = 0; r <= p; ++r) {
      const int index = surface.index(spans[0] - p + r, j);
      const double w = surface.weights[index];
      Eigen::Vector4d homogeneous;
      homogeneous << w * surface.controlPoints[index], w;
      rowValue += values[0][r] * homogeneous;
      rowDerivative += derivatives[0][r] * homogeneous;
    }
    sum += values[1][s] * rowValue;
    sumU += values[1][s] * rowDerivative;
    sumV += derivatives[1][s] * rowValue;
  }
  point = sum.head<3>() / sum[3];
  if (partials) {
    partials->col(0) = (sumU.head<3>() - sumU[3] * point) / sum[3];
    partials->col(1) = (sumV.head<3>() - sumV[3] * point) / sum[3];
  }
}

}  // namespace hexflesh
