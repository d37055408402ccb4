#include "hexflesh/nurbs/NurbsVolumeEvaluator.h"

#include <cmath>

#include "hexflesh/nurbs/NurbsBasis.h"

namespace hexflesh {
namespace {

// Point and Jacobian from the homogeneous point h and its derivatives (the rational quotient rule).
void projectHomogeneous(const Eigen::Vector4d& h, const Eigen::Vector4d& h0, const Eigen::Vector4d& h1,
                        const Eigen::Vector4d& h2, Eigen::Vector3d& point, Eigen::Matrix3d& jacobian) {
  const double inverseWeight = 1.0 / h[3];
  point = h.head<3>() * inverseWeight;
  jacobian.col(0) = (h0.head<3>() - h0[3] * point) * inverseWeight;
  jacobian.col(1) = (h1.head<3>() - h1[3] * point) * inverseWeight;
  jacobian.col(2) = (h2.head<3>() - h2[3] * point) * inverseWeight;
}

// The tube contraction, degrees as template parameters where known (-1: at run time).
template <int P, int Q>
void contractTube(int p, int q, int n0, const Eigen::Vector4d* surface, const Eigen::Vector4d* centre, int first0,
                  const double* values0, const double* derivatives0, int first1, const double* values1,
                  const double* derivatives1, double w, double depthScale, Eigen::Vector3d& point,
                  Eigen::Matrix3d& jacobian) {
  const int degree0 = P >= 0 ? P : p, degree1 = Q >= 0 ? Q : q;
  Eigen::Vector4d a = Eigen::Vector4d::Zero(), a0 = a, a1 = a, c = a, c1 = a;
  for (int b = 0; b <= degree1; ++b) {
    const Eigen::Vector4d* row = surface + first0 + n0 * (first1 + b);
    Eigen::Vector4d rowValue = values0[0] * row[0], rowDerivative = derivatives0[0] * row[0];
    for (int k = 1; k <= degree0; ++k) {
      rowValue += values0[k] * row[k];
      rowDerivative += derivatives0[k] * row[k];
    }
    a += values1[b] * rowValue;
    a0 += values1[b] * rowDerivative;
    a1 += derivatives1[b] * rowValue;
    c += values1[b] * centre[first1 + b];
    c1 += derivatives1[b] * centre[first1 + b];
  }
  const double surfaceShare = 1.0 - w;
  const Eigen::Vector4d h = surfaceShare * a + w * c;
  const Eigen::Vector4d h0 = surfaceShare * a0;
  const Eigen::Vector4d h1 = surfaceShare * a1 + w * c1;
  const Eigen::Vector4d h2 = (c - a) * depthScale;
  projectHomogeneous(h, h0, h1, h2, point, jacobian);
}

// The shell contraction: V_h = (1 − w) A_h(u0, u1) + w B_h(u0, u1), the back and front faces' nets
// interleaved (back, front) per control point so that one pass over the rows sums both.
template <int P, int Q>
void contractShell(int p, int q, int n0, const Eigen::Vector4d* faces, int first0, const double* values0,
                   const double* derivatives0, int first1, const double* values1, const double* derivatives1, double w,
                   double depthScale, Eigen::Vector3d& point, Eigen::Matrix3d& jacobian) {
  const int degree0 = P >= 0 ? P : p, degree1 = Q >= 0 ? Q : q;
  Eigen::Vector4d a = Eigen::Vector4d::Zero(), a0 = a, a1 = a, f = a, f0 = a, f1 = a;
  for (int b = 0; b <= degree1; ++b) {
    const Eigen::Vector4d* row = faces + 2 * (first0 + n0 * (first1 + b));
    Eigen::Vector4d backValue = values0[0] * row[0], backDerivative = derivatives0[0] * row[0];
    Eigen::Vector4d frontValue = values0[0] * row[1], frontDerivative = derivatives0[0] * row[1];
    for (int k = 1; k <= degree0; ++k) {
      backValue += values0[k] * row[2 * k];
      backDerivative += derivatives0[k] * row[2 * k];
      frontValue += values0[k] * row[2 * k + 1];
      frontDerivative += derivatives0[k] * row[2 * k + 1];
    }
    a += values1[b] * backValue;
    a0 += values1[b] * backDerivative;
    a1 += derivatives1[b] * backValue;
    f += values1[b] * frontValue;
    f0 += values1[b] * frontDerivative;
    f1 += derivatives1[b] * frontValue;
  }
  const double backShare = 1.0 - w;
  const Eigen::Vector4d h = backShare * a + w * f;
  const Eigen::Vector4d h0 = backShare * a0 + w * f0;
  const Eigen::Vector4d h1 = backShare * a1 + w * f1;
  const Eigen::Vector4d h2 = (f - a) * depthScale;
  projectHomogeneous(h, h0, h1, h2, point, jacobian);
}

}  // namespace

NurbsVolumeEvaluator::NurbsVolumeEvaluator(const NurbsVolume& volume) : volume_(volume) {
  checkNurbsVolume(volume, "muscle '" + volume.name + "'");
  for (int d = 0; d < 3; ++d) {
    Direction& direction = directions_[d];
    direction.degree = volume.degrees[d];
    direction.controlCount = volume.counts[d];
    direction.knots = volume.knots[d];
    direction.start = volume.domainStart(d);
    direction.end = volume.domainEnd(d);
    direction.wraps = d == volume.closedDirection;
    const int p = direction.degree, width = (p + 1) * (p + 1);
    direction.inverseSpanLength.assign(direction.controlCount, 0.0);
    direction.coefficients.assign(static_cast<std::size_t>(direction.controlCount) * width, 0.0);
    std::vector<double> derivatives((p + 1) * (p + 1));
    for (int span = p; span < direction.controlCount; ++span) {
      const double length = direction.knots[span + 1] - direction.knots[span];
      if (!(length > 0.0)) continue;  // empty span: findKnotSpan never returns it
      direction.inverseSpanLength[span] = 1.0 / length;
      basisFunctionDerivatives(span, direction.knots[span], p, direction.knots.data(), p, derivatives.data());
      // N_r(start + tau*length) = sum_m N_r^(m)(start) length^m / m! tau^m (exact: degree p on the span).
      double scale = 1.0;
      for (int m = 0; m <= p; ++m) {
        if (m > 0) scale *= length / m;
        for (int r = 0; r <= p; ++r)
          direction.coefficients[static_cast<std::size_t>(span) * width + r * (p + 1) + m] =
              derivatives[m * (p + 1) + r] * scale;
      }
    }
  }
  // The tube form: linear depth whose upper layer has one point per row.
  tube_ = volume.closedDirection == 0 && volume.alongDirection == 1 && volume.collapsedDirection == 2 &&
          volume.degrees[2] == 1 && volume.counts[2] == 2 && volume.degrees[0] <= 7 && volume.degrees[1] <= 7;
  if (tube_) {
    const int n0 = volume.counts[0], n1 = volume.counts[1];
    for (int j = 0; j < n1 && tube_; ++j)
      for (int i = 1; i < n0; ++i)
        if (volume.homogeneousControlPoints[volume.index(i, j, 1)] !=
            volume.homogeneousControlPoints[volume.index(0, j, 1)])
          tube_ = false;
  }
  // The shell form (sheets, rings, fans): linear depth between two full faces.
  shell_ = !tube_ && volume.collapsedDirection < 0 && volume.degrees[2] == 1 && volume.counts[2] == 2;
  if (shell_) {
    const int layer = volume.counts[0] * volume.counts[1];
    for (int c = 0; c < layer; ++c) {
      facePoints_.push_back(volume.homogeneousControlPoints[std::size_t(c)]);
      facePoints_.push_back(volume.homogeneousControlPoints[std::size_t(layer + c)]);
    }
  }
  if (tube_) {
    const int n0 = volume.counts[0], n1 = volume.counts[1];
    surfacePoints_.assign(volume.homogeneousControlPoints.begin(), volume.homogeneousControlPoints.begin() + n0 * n1);
    for (int j = 0; j < n1; ++j) centrePoints_.push_back(volume.homogeneousControlPoints[volume.index(0, j, 1)]);
  }
}

void NurbsVolumeEvaluator::basis(int d, double u, Basis& out) const {
  const Direction& direction = directions_[d];
  if (direction.wraps) {
    if (u < direction.start || u > direction.end) {
      const double period = direction.end - direction.start;
      u = direction.start + (u - direction.start - period * std::floor((u - direction.start) / period));
    }
  } else {
    u = u < direction.start ? direction.start : (u > direction.end ? direction.end : u);
  }
  const int p = direction.degree;
  const int span = findKnotSpan(p, direction.knots.data(), direction.controlCount, u);
  out.first = span - p;
  const double inverseLength = direction.inverseSpanLength[span];
  const double tau = (u - direction.knots[span]) * inverseLength;
  const double* c = direction.coefficients.data() + static_cast<std::size_t>(span) * (p + 1) * (p + 1);
  for (int r = 0; r <= p; ++r, c += p + 1) {
    double value = c[p], derivative = p * c[p];
    for (int m = p - 1; m >= 1; --m) {
      value = value * tau + c[m];
      derivative = derivative * tau + m * c[m];
    }
    out.values[r] = value * tau + c[0];
    out.derivatives[r] = (p >= 1 ? derivative : 0.0) * inverseLength;
  }
}

void NurbsVolumeEvaluator::evaluate(const Eigen::Vector3d& u, Eigen::Vector3d& point, Eigen::Matrix3d& jacobian) const {
  if (!tube_ && !shell_) {
    evaluateNurbsVolume(volume_, u, point, &jacobian);
    return;
  }
  Basis b0, b1;
  basis(0, u[0], b0);
  basis(1, u[1], b1);
  const Direction& depth = directions_[2];
  const double depthScale = 1.0 / (depth.end - depth.start);
  const double clamped = u[2] < depth.start ? depth.start : (u[2] > depth.end ? depth.end : u[2]);
  const double w = (clamped - depth.start) * depthScale;
  const int p = directions_[0].degree, q = directions_[1].degree, n0 = directions_[0].controlCount;
  if (shell_) {
    auto run = [&](auto contract) {
      contract(p, q, n0, facePoints_.data(), b0.first, b0.values, b0.derivatives, b1.first, b1.values, b1.derivatives,
               w, depthScale, point, jacobian);
    };
    if (p == 3 && q == 3)
      run(contractShell<3, 3>);
    else
      run(contractShell<-1, -1>);
    return;
  }
  auto run = [&](auto contract) {
    contract(p, q, n0, surfacePoints_.data(), centrePoints_.data(), b0.first, b0.values, b0.derivatives, b1.first,
             b1.values, b1.derivatives, w, depthScale, point, jacobian);
  };
  if (p == 3 && q == 3)
    run(contractTube<3, 3>);
  else if (p == 2 && q == 2)
    run(contractTube<2, 2>);
  else if (p == 2 && q == 3)
    run(contractTube<2, 3>);
  else if (p == 3 && q == 2)
    run(contractTube<3, 2>);
  else
    run(contractTube<-1, -1>);
}

}  // namespace hexflesh
