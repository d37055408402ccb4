#include "hexflesh/nurbs/NurbsVolume.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

// Per-direction basis at one parameter: the first non-zero function's index and the degree+1 values
// and derivatives.
struct DirectionBasis {
  int first;
  double values[kMaxNurbsDegree + 1];
  double derivatives[kMaxNurbsDegree + 1];
};

void directionBasis(const NurbsVolume& volume, int direction, double u, DirectionBasis& basis) {
  const int p = volume.degrees[direction];
  const double* knots = volume.knots[direction].data();
  const double start = knots[p], end = knots[volume.counts[direction]];
  if (direction == volume.closedDirection) {
    if (u < start || u > end) {
      const double period = end - start;
      u = start + (u - start - period * std::floor((u - start) / period));
    }
  } else {
    u = u < start ? start : (u > end ? end : u);
  }
  const int span = findKnotSpan(p, knots, volume.counts[direction], u);
  basis.first = span - p;
  basisFunctionsWithDerivatives(span, u, p, knots, basis.values, basis.derivatives);
}

// Tensor contraction of the homogeneous control points. The innermost sum runs over direction 0 (the
// contiguous one); degrees are template parameters where known (-1: read at run time) so that the
// common cases unroll completely.
template <int P0, int P1, int P2>
void contract(const NurbsVolume& volume, const DirectionBasis (&basis)[3], Eigen::Vector3d& point,
              Eigen::Matrix3d* jacobian) {
  const int p0 = P0 >= 0 ? P0 : volume.degrees[0];
  const int p1 = P1 >= 0 ? P1 : volume.degrees[1];
  const int p2 = P2 >= 0 ? P2 : volume.degrees[2];
  const int n0 = volume.counts[0], n1 = volume.counts[1];
  const Eigen::Vector4d* control = volume.homogeneousControlPoints.data();
  Eigen::Vector4d sum = Eigen::Vector4d::Zero(), sum0 = sum, sum1 = sum, sum2 = sum;
  for (int c = 0; c <= p2; ++c) {
    Eigen::Vector4d layer = Eigen::Vector4d::Zero(), layer0 = layer, layer1 = layer;
    for (int b = 0; b <= p1; ++b) {
      const Eigen::Vector4d* row = control + basis[0].first + n0 * (basis[1].first + b + n1 * (basis[2].first + c));
      Eigen::Vector4d rowValue = Eigen::Vector4d::Zero(), rowDerivative = rowValue;
      for (int a = 0; a <= p0; ++a) {
        rowValue += basis[0].values[a] * row[a];
        rowDerivative += basis[0].derivatives[a] * row[a];
      }
      layer += basis[1].values[b] * rowValue;
      layer0 += basis[1].values[b] * rowDerivative;
      layer1 += basis[1].derivatives[b] * rowValue;
    }
    sum += basis[2].values[c] * layer;
    sum0 += basis[2].values[c] * layer0;
    sum1 += basis[2].values[c] * layer1;
    sum2 += basis[2].derivatives[c] * layer;
  }
  const double inverseWeight = 1.0 / sum[3];
  point = sum.head<3>() * inverseWeight;
  if (jacobian) {
    jacobian->col(0) = (sum0.head<3>() - sum0[3] * point) * inverseWeight;
    jacobian->col(1) = (sum1.head<3>() - sum1[3] * point) * inverseWeight;
    jacobian->col(2) = (sum2.head<3>() - sum2[3] * point) * inverseWeight;
  }
}

using ContractFunction = void (*)(const NurbsVolume&, const DirectionBasis (&)[3], Eigen::Vector3d&, Eigen::Matrix3d*);

template <int P0, int P1>
ContractFunction pickThird(int p2) {
  switch (p2) {
    case 1:
      return &contract<P0, P1, 1>;
    case 2:
      return &contract<P0, P1, 2>;
    case 3:
      return &contract<P0, P1, 3>;
    default:
      return &contract<P0, P1, -1>;
  }
}
template <int P0>
ContractFunction pickSecond(int p1, int p2) {
  switch (p1) {
    case 1:
      return pickThird<P0, 1>(p2);
    case 2:
      return pickThird<P0, 2>(p2);
    case 3:
      return pickThird<P0, 3>(p2);
    default:
      return pickThird<P0, -1>(p2);
  }
}
ContractFunction pickContraction(const std::array<int, 3>& degrees) {
  switch (degrees[0]) {
    case 1:
      return pickSecond<1>(degrees[1], degrees[2]);
    case 2:
      return pickSecond<2>(degrees[1], degrees[2]);
    case 3:
      return pickSecond<3>(degrees[1], degrees[2]);
    default:
      return pickSecond<-1>(degrees[1], degrees[2]);
  }
}

// The closed direction's slices (all control points with one index of it) must repeat as a closed
// surface's rows do (docs/nurbs-format.md, "Closed direction"): the last equal to the first with clamped
// knots, or the last p equal to the first p with periodic knots.
void checkClosure(const NurbsVolume& volume, const std::string& context) {
  const int d = volume.closedDirection, p = volume.degrees[d], n = volume.counts[d];
  const auto& knots = volume.knots[d];
  bool clamped = true;
  for (int k = 1; k <= p; ++k) clamped = clamped && knots[std::size_t(k)] == knots[0] && knots[std::size_t(n + k)] == knots[std::size_t(n)];
  const int repeats = clamped ? 1 : p;
  if (!clamped) {
    const double period = knots[std::size_t(n)] - knots[std::size_t(p)];
    for (int k = 0; k <= 2 * p && k + n - p < int(knots.size()); ++k)
      if (std::abs(knots[std::size_t(k + n - p)] - knots[std::size_t(k)] - period) > 1e-9 * std::max(1.0, std::abs(period)))
        throw Error(fmt::format("{}: closed direction {}: the knot vector is neither clamped at both ends nor periodic",
                                context, d));
  }
  if (n < repeats + 1) throw Error(fmt::format("{}: closed direction {} has too few control points", context, d));
  Eigen::AlignedBox3d box;
  for (const auto& h : volume.homogeneousControlPoints) box.extend(Eigen::Vector3d(h.head<3>() / h[3]));
  const double tolerance = 1e-9 * std::max(box.diagonal().norm(), 1e-300);
  const int others[2] = {(d + 1) % 3, (d + 2) % 3};
  for (int r = 0; r < repeats; ++r)
    for (int a = 0; a < volume.counts[others[0]]; ++a)
      for (int b = 0; b < volume.counts[others[1]]; ++b) {
        std::array<int, 3> first{}, last{};
        first[d] = r;
        last[d] = n - repeats + r;
        first[others[0]] = last[others[0]] = a;
        first[others[1]] = last[others[1]] = b;
        const Eigen::Vector4d &h0 = volume.homogeneousControlPoints[std::size_t(volume.index(first[0], first[1], first[2]))],
                              &h1 = volume.homogeneousControlPoints[std::size_t(volume.index(last[0], last[1], last[2]))];
        if ((h0.head<3>() / h0[3] - h1.head<3>() / h1[3]).norm() > tolerance ||
            std::abs(h0[3] - h1[3]) > 1e-9 * h0[3])
          throw Error(fmt::format("{}: the net is not closed along direction {}: control point {} differs from {}",
                                  context, d, volume.index(last[0], last[1], last[2]),
                                  volume.index(first[0], first[1], first[2])));
      }
}

}  // namespace

void evaluateNurbsVolume(const NurbsVolume& volume, const Eigen::Vector3d& u, Eigen::Vector3d& point,
                         Eigen::Matrix3d* jacobian) {
  DirectionBasis basis[3];
  for (int d = 0; d < 3; ++d) directionBasis(volume, d, u[d], basis[d]);
  const auto& p = volume.degrees;
  if (p[0] == 3 && p[1] == 3 && p[2] == 1)  // the fitted muscles: skip the dispatch
    contract<3, 3, 1>(volume, basis, point, jacobian);
  else
    pickContraction(p)(volume, basis, point, jacobian);
}

NurbsVolume makeNurbsVolumeFromSurface(const NurbsSurface& surface) {
  checkNurbsSurface(surface, fmt::format("muscle '{}'", surface.name));
  const int c = surface.closedDirection, a = surface.alongDirection;
  NurbsVolume volume;
  volume.name = surface.name;
  volume.degrees = {surface.degrees[c], surface.degrees[a], 1};
  volume.counts = {surface.counts[c], surface.counts[a], 2};
  volume.knots = {surface.knots[c], surface.knots[a], std::vector<double>{0.0, 0.0, 1.0, 1.0}};
  volume.closedDirection = 0;
  volume.alongDirection = 1;
  volume.collapsedDirection = 2;
  const int around = volume.counts[0], along = volume.counts[1];
  const int distinct = nurbsSurfaceClosure(surface) == NurbsClosure::Clamped ? around - 1 : around - surface.degrees[c];
  auto surfaceIndex = [&](int i, int j) { return c == 0 ? surface.index(i, j) : surface.index(j, i); };
  volume.homogeneousControlPoints.resize(static_cast<std::size_t>(around) * along * 2);
  for (int j = 0; j < along; ++j) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double centreWeight = 0.0;
    for (int i = 0; i < distinct; ++i) {
      centre += surface.controlPoints[surfaceIndex(i, j)];
      centreWeight += surface.weights[surfaceIndex(i, j)];
    }
    centre /= distinct;
    centreWeight /= distinct;
    for (int i = 0; i < around; ++i) {
      const int s = surfaceIndex(i, j);
      const double w = surface.weights[s];
      volume.homogeneousControlPoints[volume.index(i, j, 0)] << w * surface.controlPoints[s], w;
      volume.homogeneousControlPoints[volume.index(i, j, 1)] << centreWeight * centre, centreWeight;
    }
  }
  return volume;
}

void checkNurbsVolume(const NurbsVolume& volume, const std::string& context) {
  std::size_t total = 1;
  for (int d = 0; d < 3; ++d) {
    const int p = volume.degrees[d], n = volume.counts[d];
    const auto& knots = volume.knots[d];
    if (p < 1 || p > kMaxNurbsDegree)
      throw Error(fmt::format("{}: degree {} of direction {} is outside 1..{}", context, p, d, kMaxNurbsDegree));
    if (n < p + 1)
      throw Error(
          fmt::format("{}: {} control points in direction {}, degree {} needs at least {}", context, n, d, p, p + 1));
    if (static_cast<int>(knots.size()) != n + p + 1)
      throw Error(fmt::format("{}: knot vector {} has {} values but control count {} + degree {} + 1 = {}", context, d,
                              knots.size(), n, p, n + p + 1));
    for (std::size_t k = 1; k < knots.size(); ++k)
      if (!(knots[k] >= knots[k - 1]))
        throw Error(fmt::format("{}: knot vector {} decreases at position {}", context, d, k));
    if (!(knots[n] > knots[p])) throw Error(fmt::format("{}: knot vector {} has an empty domain", context, d));
    total *= static_cast<std::size_t>(n);
  }
  if (volume.homogeneousControlPoints.size() != total)
    throw Error(fmt::format("{}: {} control points but counts give {}", context, volume.homogeneousControlPoints.size(),
                            total));
  for (std::size_t i = 0; i < total; ++i) {
    const auto& h = volume.homogeneousControlPoints[i];
    if (!(h[3] > 0.0) || !h.allFinite())
      throw Error(fmt::format("{}: control point {} has weight {} (must be positive and finite)", context, i, h[3]));
  }
  if (volume.closedDirection >= 0 && volume.closedDirection < 3) checkClosure(volume, context);
  const bool rolesValid = volume.alongDirection >= 0 && volume.alongDirection < 3 && volume.closedDirection >= -1 &&
                          volume.closedDirection < 3 && volume.collapsedDirection >= -1 &&
                          volume.collapsedDirection < 3 && volume.collapsedDirection != volume.alongDirection &&
                          (volume.closedDirection < 0 || volume.closedDirection != volume.collapsedDirection);
  if (!rolesValid)
    throw Error(fmt::format("{}: direction roles closed {}, along {}, collapsed {} are inconsistent", context,
                            volume.closedDirection, volume.alongDirection, volume.collapsedDirection));
}

Eigen::Vector3d nurbsVolumeCentralPoint(const NurbsVolume& volume, double along) {
  Eigen::Vector3d u;
  for (int d = 0; d < 3; ++d) u[d] = volume.domainStart(d);
  u[volume.alongDirection] = along;
  if (volume.collapsedDirection >= 0) u[volume.collapsedDirection] = volume.domainEnd(volume.collapsedDirection);
  Eigen::Vector3d point;
  evaluateNurbsVolume(volume, u, point);
  return point;
}

}  // namespace hexflesh
