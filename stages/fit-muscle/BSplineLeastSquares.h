#pragma once
#include <Eigen/Core>

#include <vector>

namespace hexflesh {

/// Clamped uniform knots on [0, 1] for `count` control points of degree `degree`.
std::vector<double> clampedUniformKnots(int count, int degree);

/// Uniform periodic knots t_k = (k − degree) / distinct, k = 0 … distinct + 2 degree: domain [0, 1],
/// `distinct` + `degree` control points of which the last `degree` repeat the first.
std::vector<double> periodicUniformKnots(int distinct, int degree);

/// Least-squares design matrix: row m holds the basis functions at parameters[m], columns folded
/// modulo `columns` (for a periodic curve the wrapped repeats share their distinct control point;
/// columns = controlCount otherwise).
Eigen::MatrixXd designMatrix(const std::vector<double>& knots, int degree, int controlCount,
                             const std::vector<double>& parameters, int columns);

/// The coefficients c minimising |design c − data|² (one column of c per column of data).
Eigen::MatrixXd leastSquares(const Eigen::MatrixXd& design, const Eigen::MatrixXd& data);

}  // namespace hexflesh
