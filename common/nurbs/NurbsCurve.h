#pragma once
#include <Eigen/Core>

#include <string>
#include <vector>

namespace hexflesh {

/// A NURBS curve C(u) = sum_i N_{i,p}(u) w_i P_i / sum_i N_{i,p}(u) w_i, positions in mm.
struct NurbsCurve {
  int degree = 3;                              ///< p, 1..kMaxNurbsDegree
  std::vector<double> knots;                   ///< n + p + 1 non-decreasing knots
  std::vector<Eigen::Vector3d> controlPoints;  ///< n points P_i
  std::vector<double> weights;                 ///< n positive weights w_i

  int controlCount() const { return static_cast<int>(controlPoints.size()); }
  /// Parametric domain [knots[p], knots[n]].
  double domainStart() const { return knots[degree]; }
  double domainEnd() const { return knots[controlCount()]; }
};

/// Point and derivatives of a NURBS curve (A2.3 for the B-spline basis, A4.2 for the rational
/// quotient rule), analytic to any order.
/// @param[in]  curve        a curve that passes checkNurbsCurve
/// @param[in]  u            parameter, clamped to the domain
/// @param[in]  order        highest derivative wanted (0 = the point only)
/// @param[out] derivatives  order+1 vectors: derivatives[k] = d^k C / du^k (derivatives[0] = C(u))
void evaluateNurbsCurve(const NurbsCurve& curve, double u, int order, std::vector<Eigen::Vector3d>& derivatives);

/// The point C(u) alone.
Eigen::Vector3d nurbsCurvePoint(const NurbsCurve& curve, double u);

/// Throws Error, prefixed by `context`, if the curve's sizes, knots or weights are inconsistent
/// (knot count != n + p + 1, decreasing knots, empty domain, weight <= 0, degree out of range).
void checkNurbsCurve(const NurbsCurve& curve, const std::string& context);

}  // namespace hexflesh
