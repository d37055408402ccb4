#include "hexflesh/fit-muscle/BSplineLeastSquares.h"

#include <Eigen/Cholesky>

#include "hexflesh/nurbs/NurbsBasis.h"

namespace hexflesh {

std::vector<double> clampedUniformKnots(int count, int degree) {
  std::vector<double> knots;
  const int spans = count - degree;
  for (int i = 0; i <= degree; ++i) knots.push_back(0.0);
  for (int i = 1; i < spans; ++i) knots.push_back(static_cast<double>(i) / spans);
  for (int i = 0; i <= degree; ++i) knots.push_back(1.0);
  return knots;
}

std::vector<double> periodicUniformKnots(int distinct, int degree) {
  std::vector<double> knots;
  for (int i = 0; i <= distinct + 2 * degree; ++i) knots.push_back(static_cast<double>(i - degree) / distinct);
  return knots;
}

Eigen::MatrixXd designMatrix(const std::vector<double>& knots, int degree, int controlCount,
                             const std::vector<double>& parameters, int columns) {
  Eigen::MatrixXd matrix = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(parameters.size()), columns);
  double values[kMaxNurbsDegree + 1];
  for (std::size_t m = 0; m < parameters.size(); ++m) {
    const int span = findKnotSpan(degree, knots.data(), controlCount, parameters[m]);
    basisFunctions(span, parameters[m], degree, knots.data(), values);
    for (int r = 0; r <= degree; ++r) matrix(static_cast<Eigen::Index>(m), (span - degree + r) % columns) += values[r];
  }
  return matrix;
}

Eigen::MatrixXd leastSquares(const Eigen::MatrixXd& design, const Eigen::MatrixXd& data) {
  const Eigen::MatrixXd normal = design.transpose() * design;
  Eigen::LDLT<Eigen::MatrixXd> factor(normal);
  return factor.solve(design.transpose() * data);
}

}  // namespace hexflesh
