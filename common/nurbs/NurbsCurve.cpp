#include "hexflesh/nurbs/NurbsCurve.h"

#include <fmt/core.h>

#include <cmath>

#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {

void evaluateNurbsCurve(const NurbsCurve& curve, double u, int order, std::vector<Eigen::Vector3d>& derivatives) {
  const int p = curve.degree;
  const int n = curve.controlCount();
  u = std::min(std::max(u, curve.domainStart()), curve.domainEnd());
  const int span = findKnotSpan(p, curve.knots.data(), n, u);
  std::vector<double> basis((order + 1) * (p + 1));
  basisFunctionDerivatives(span, u, p, curve.knots.data(), order, basis.data());
  // Derivatives of the homogeneous curve: A^(k) (weighted positions) and w^(k) (weights).
  std::vector<Eigen::Vector3d> weightedDerivatives(order + 1, Eigen::Vector3d::Zero());
  std::vector<double> weightDerivatives(order + 1, 0.0);
  for (int k = 0; k <= order; ++k)
    for (int r = 0; r <= p; ++r) {
      const int i = span - p + r;
      const double b = basis[k * (p + 1) + r] * curve.weights[i];
      weightedDerivatives[k] += b * curve.controlPoints[i];
      weightDerivatives[k] += b;
    }
  // A4.2: C^(k) = (A^(k) - sum_{i=1..k} binom(k,i) w^(i) C^(k-i)) / w.
  derivatives.assign(order + 1, Eigen::Vector3d::Zero());
  for (int k = 0; k <= order; ++k) {
    Eigen::Vector3d v = weightedDerivatives[k];
    double binomial = 1.0;
    for (int i = 1; i <= k; ++i) {
      binomial = binomial * (k - i + 1) / i;
      v -= binomial * weightDerivatives[i] * derivatives[k - i];
    }
    derivatives[k] = v / weightDerivatives[0];
  }
}

Eigen::Vector3d nurbsCurvePoint(const NurbsCurve& curve, double u) {
  std::vector<Eigen::Vector3d> derivatives;
  evaluateNurbsCurve(curve, u, 0, derivatives);
  return derivatives[0];
}

void checkNurbsCurve(const NurbsCurve& curve, const std::string& context) {
  const int p = curve.degree, n = curve.controlCount();
  if (p < 1 || p > kMaxNurbsDegree)
    throw Error(fmt::format("{}: degree {} is outside 1..{}", context, p, kMaxNurbsDegree));
  if (n < p + 1)
    throw Error(fmt::format("{}: {} control points, a degree {} curve needs at least {}", context, n, p, p + 1));
  if (static_cast<int>(curve.weights.size()) != n)
    throw Error(fmt::format("{}: {} weights for {} control points", context, curve.weights.size(), n));
  if (static_cast<int>(curve.knots.size()) != n + p + 1)
    throw Error(fmt::format("{}: knot vector has {} values but control count {} + degree {} + 1 = {}", context,
                            curve.knots.size(), n, p, n + p + 1));
  for (std::size_t i = 1; i < curve.knots.size(); ++i)
    if (!(curve.knots[i] >= curve.knots[i - 1]))
      throw Error(
          fmt::format("{}: knots decrease at index {} ({} after {})", context, i, curve.knots[i], curve.knots[i - 1]));
  if (!(curve.domainEnd() > curve.domainStart()))
    throw Error(fmt::format("{}: empty parametric domain [{}, {}]", context, curve.domainStart(), curve.domainEnd()));
  for (int i = 0; i < n; ++i) {
    if (!(curve.weights[i] > 0.0) || !std::isfinite(curve.weights[i]))
      throw Error(fmt::format("{}: weight {} of control point {} is not positive", context, curve.weights[i], i));
    if (!curve.controlPoints[i].allFinite()) throw Error(fmt::format("{}: control point {} is not finite", context, i));
  }
}

}  // namespace hexflesh
