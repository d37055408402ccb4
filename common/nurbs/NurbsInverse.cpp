#include "hexflesh/nurbs/NurbsInverse.h"

#include <fmt/core.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr int kLeafSize = 8;
constexpr int kMaxBacktracks = 12;

// Wraps the closed direction, reflects through the collapsed end (the central curve: going past it
// means coming out on the other side, half a turn round), clamps every other direction.
Eigen::Vector3d normaliseParameter(const NurbsVolume& volume, Eigen::Vector3d u) {
  const int closed = volume.closedDirection, collapsed = volume.collapsedDirection;
  if (collapsed >= 0) {
    const double end = volume.domainEnd(collapsed);
    if (u[collapsed] > end) {
      u[collapsed] = 2.0 * end - u[collapsed];
      if (closed >= 0) u[closed] += 0.5 * (volume.domainEnd(closed) - volume.domainStart(closed));
    }
  }
  for (int d = 0; d < 3; ++d) {
    const double start = volume.domainStart(d), end = volume.domainEnd(d);
    if (d == closed)
      u[d] = wrapParameter(u[d], start, end);
    else
      u[d] = std::min(std::max(u[d], start), end);
  }
  return u;
}

// Solves J s = r; where J is near singular (next to the central curve, where dV/du_around vanishes)
// the damped least-squares step instead, which leaves the undetermined direction alone.
Eigen::Vector3d newtonStep(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& residual) {
  const Eigen::Vector3d c0 = jacobian.col(0), c1 = jacobian.col(1), c2 = jacobian.col(2);
  const Eigen::Vector3d r0 = c1.cross(c2), r1 = c2.cross(c0), r2 = c0.cross(c1);
  const double determinant = c0.dot(r0);
  const double scale = c0.norm() * c1.norm() * c2.norm();
  if (std::abs(determinant) > 1e-10 * scale)
    return Eigen::Vector3d(r0.dot(residual), r1.dot(residual), r2.dot(residual)) / determinant;
  Eigen::Matrix3d normal = jacobian.transpose() * jacobian;
  const double damping = 1e-10 * normal.trace() + std::numeric_limits<double>::min();
  normal.diagonal().array() += damping;
  return normal.ldlt().solve(jacobian.transpose() * residual);
}

// Least-squares step over the free directions only (fixed[d] true: the step keeps u_d).
Eigen::Vector3d reducedStep(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& residual, const bool fixed[3]) {
  Eigen::Matrix3d normal = jacobian.transpose() * jacobian;
  Eigen::Vector3d rhs = jacobian.transpose() * residual;
  const double damping = 1e-12 * normal.trace() + std::numeric_limits<double>::min();
  for (int d = 0; d < 3; ++d) {
    if (!fixed[d]) continue;
    normal.row(d).setZero();
    normal.col(d).setZero();
    normal(d, d) = 1.0;
    rhs[d] = 0.0;
  }
  normal.diagonal().array() += damping;
  return normal.ldlt().solve(rhs);
}

// Scales a step so that no direction moves more than half its domain (a quarter turn for the closed
// one) at once: Newton's linear model is not worth trusting further.
Eigen::Vector3d limitStep(const NurbsVolume& volume, Eigen::Vector3d step) {
  double scale = 1.0;
  for (int d = 0; d < 3; ++d) {
    const double width = volume.domainEnd(d) - volume.domainStart(d);
    const double limit = d == volume.closedDirection ? 0.25 * width : 0.5 * width;
    if (std::abs(step[d]) * scale > limit) scale = limit / std::abs(step[d]);
  }
  return step * scale;
}

void buildTree(std::vector<int>& order, const std::vector<Eigen::Vector3d>& points, std::vector<std::uint8_t>& axis,
               int begin, int end) {
  if (end - begin <= kLeafSize) return;
  Eigen::AlignedBox3d box;
  for (int i = begin; i < end; ++i) box.extend(points[order[i]]);
  int widest = 0;
  box.diagonal().maxCoeff(&widest);
  const int middle = (begin + end) / 2;
  std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                   [&](int a, int b) { return points[a][widest] < points[b][widest]; });
  axis[middle] = static_cast<std::uint8_t>(widest);
  buildTree(order, points, axis, begin, middle);
  buildTree(order, points, axis, middle + 1, end);
}

struct NearestList {
  int capacity;
  std::vector<std::pair<double, int>> entries;  // (squared distance, index), ascending
  double worst() const {
    return static_cast<int>(entries.size()) < capacity ? std::numeric_limits<double>::infinity() : entries.back().first;
  }
  void offer(double distance, int index) {
    if (distance >= worst()) return;
    auto at = std::upper_bound(entries.begin(), entries.end(), std::make_pair(distance, index));
    entries.insert(at, {distance, index});
    if (static_cast<int>(entries.size()) > capacity) entries.pop_back();
  }
};

void searchTree(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x, int begin, int end,
                NearestList& nearest) {
  if (end - begin <= kLeafSize) {
    for (int i = begin; i < end; ++i) nearest.offer((lattice.points[i] - x).squaredNorm(), i);
    return;
  }
  const int middle = (begin + end) / 2;
  const int axis = lattice.splitAxis[middle];
  const double difference = x[axis] - lattice.points[middle][axis];
  nearest.offer((lattice.points[middle] - x).squaredNorm(), middle);
  if (difference < 0.0) {
    searchTree(lattice, x, begin, middle, nearest);
    if (difference * difference < nearest.worst()) searchTree(lattice, x, middle + 1, end, nearest);
  } else {
    searchTree(lattice, x, middle + 1, end, nearest);
    if (difference * difference < nearest.worst()) searchTree(lattice, x, begin, middle, nearest);
  }
}

int knotSpanCount(const NurbsVolume& volume, int direction) {
  const auto& knots = volume.knots[direction];
  int spans = 0;
  for (int k = volume.degrees[direction]; k < volume.counts[direction]; ++k) spans += knots[k + 1] > knots[k];
  return spans;
}

// Newton in (around, depth) near the central curve is polar coordinates near their pole: with the
// angle far off, it crawls. This finds the angle directly instead: of `kRingSamples` directions round
// the central point C at the current along parameter, the one from C towards the surface that x - C
// follows best, and the depth that puts the point at x's distance from C along it (exact for a
// non-rational tube). Returns the number of evaluations spent.
constexpr int kRingSamples = 16;
int reseedAroundTheCentralCurve(const NurbsVolume& volume, const Eigen::Vector3d& x, Eigen::Vector3d& u) {
  const int around = volume.closedDirection, depth = volume.collapsedDirection;
  Eigen::Vector3d atCentre = u;
  atCentre[depth] = volume.domainEnd(depth);
  Eigen::Vector3d centre;
  evaluateNurbsVolume(volume, atCentre, centre);
  const Eigen::Vector3d offset = x - centre;
  double bestAlignment = -std::numeric_limits<double>::infinity(), bestRatio = 0.0, bestAngle = u[around];
  const double start = volume.domainStart(around), period = volume.domainEnd(around) - start;
  for (int k = 0; k < kRingSamples; ++k) {
    Eigen::Vector3d onSurface = u;
    onSurface[around] = start + period * k / kRingSamples;
    onSurface[depth] = volume.domainStart(depth);
    Eigen::Vector3d point;
    evaluateNurbsVolume(volume, onSurface, point);
    const Eigen::Vector3d spoke = point - centre;
    const double length = spoke.norm();
    if (!(length > 0.0)) continue;
    const double alignment = offset.dot(spoke) / length;
    if (alignment > bestAlignment) {
      bestAlignment = alignment;
      bestRatio = alignment / length;
      bestAngle = onSurface[around];
    }
  }
  u[around] = bestAngle;
  u[depth] = volume.domainEnd(depth) -
             std::min(std::max(bestRatio, 0.0), 1.0) * (volume.domainEnd(depth) - volume.domainStart(depth));
  return kRingSamples + 1;
}

// The boxes of NurbsInverseLattice::spanBoxes: the control points in Cartesian coordinates, per span
// (a closed direction's spans pick their control points modulo the count, as the evaluation does).
void buildSpanBoxes(const NurbsVolume& volume, NurbsInverseLattice& lattice) {
  std::array<std::vector<int>, 3> spans;
  for (int d = 0; d < 3; ++d)
    for (int k = volume.degrees[d]; k < volume.counts[d]; ++k)
      if (volume.knots[d][k + 1] > volume.knots[d][k]) spans[d].push_back(k);
  for (int c : spans[2])
    for (int b : spans[1])
      for (int a : spans[0]) {
        Eigen::AlignedBox3d box;
        for (int k = c - volume.degrees[2]; k <= c; ++k)
          for (int j = b - volume.degrees[1]; j <= b; ++j)
            for (int i = a - volume.degrees[0]; i <= a; ++i) {
              const Eigen::Vector4d& h = volume.homogeneousControlPoints[volume.index(i, j, k)];
              box.extend(Eigen::Vector3d(h.head<3>() / h[3]));
            }
        lattice.spanBoxes.push_back(box);
        lattice.bounds.extend(box);
      }
}

// What a point outside every span box gets: its nearest lattice point's parameter, point and Jacobian.
NurbsInverse nearestLatticeInverse(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x) {
  NurbsInverse result;
  const std::vector<int> nearest = nearestLatticePoints(lattice, x, 1);
  if (nearest.empty())
    throw Error(
        "NURBS inversion: no lattice point at a finite distance from the sample (a control point or the "
        "sample far beyond the coordinate range)");
  result.parameter = lattice.parameters[std::size_t(nearest.front())];
  lattice.evaluator.evaluate(result.parameter, result.point, result.jacobian);
  result.evaluations = 1;
  result.residual = (x - result.point).norm();
  result.status = NurbsInverseStatus::Outside;
  return result;
}

}  // namespace

bool mayLieInNurbsVolume(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x) {
  if (!lattice.bounds.contains(x)) return false;
  for (const auto& box : lattice.spanBoxes)
    if (box.contains(x)) return true;
  return false;
}

void NurbsInverseOptions::check() const {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    throw Error(fmt::format("NURBS inversion: tolerance {} mm must be positive", tolerance));
  if (maxIterations < 1)
    throw Error(fmt::format("NURBS inversion: maxIterations {} must be at least 1", maxIterations));
  if (coldStarts < 1) throw Error(fmt::format("NURBS inversion: coldStarts {} must be at least 1", coldStarts));
}

NurbsInverseLattice buildNurbsInverseLattice(const NurbsVolume& volume, std::array<int, 3> samples) {
  for (int d = 0; d < 3; ++d) {
    if (samples[d] == 0) samples[d] = d == volume.collapsedDirection ? 4 : std::max(8, 4 * knotSpanCount(volume, d));
    if (samples[d] < 1 || samples[d] > 4096)
      throw Error(
          fmt::format("muscle '{}': lattice size {} in direction {} is outside 1..4096", volume.name, samples[d], d));
  }
  NurbsInverseLattice lattice;
  lattice.evaluator = NurbsVolumeEvaluator(volume);
  lattice.samples = samples;
  std::vector<Eigen::Vector3d> parameters, points;
  for (int k = 0; k < samples[2]; ++k)
    for (int j = 0; j < samples[1]; ++j)
      for (int i = 0; i < samples[0]; ++i) {
        const int index[3] = {i, j, k};
        Eigen::Vector3d u;
        for (int d = 0; d < 3; ++d) {
          const double offset = d == volume.closedDirection ? 0.0 : 0.5;
          u[d] =
              volume.domainStart(d) + (index[d] + offset) / samples[d] * (volume.domainEnd(d) - volume.domainStart(d));
        }
        Eigen::Vector3d point;
        evaluateNurbsVolume(volume, u, point);
        parameters.push_back(u);
        points.push_back(point);
      }
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  lattice.splitAxis.assign(points.size(), 0);
  buildTree(order, points, lattice.splitAxis, 0, static_cast<int>(order.size()));
  for (int i : order) {
    lattice.parameters.push_back(parameters[i]);
    lattice.points.push_back(points[i]);
  }
  buildSpanBoxes(volume, lattice);
  return lattice;
}

std::vector<int> nearestLatticePoints(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x, int count) {
  NearestList nearest{count, {}};
  nearest.entries.reserve(count + 1);
  searchTree(lattice, x, 0, static_cast<int>(lattice.points.size()), nearest);
  std::vector<int> indices;
  for (const auto& entry : nearest.entries) indices.push_back(entry.second);
  return indices;
}

NurbsInverse newtonInvertNurbsVolume(const NurbsVolumeEvaluator& evaluator, const Eigen::Vector3d& x,
                                     const Eigen::Vector3d& start, const NurbsInverseOptions& options) {
  const NurbsVolume& volume = evaluator.volume();
  NurbsInverse result;
  result.parameter = normaliseParameter(volume, start);
  evaluator.evaluate(result.parameter, result.point, result.jacobian);
  result.evaluations = 1;
  Eigen::Vector3d residual = x - result.point;
  result.residual = residual.norm();
  const bool canReseed = volume.closedDirection >= 0 && volume.collapsedDirection >= 0;
  int reseeds = 0;
  double previousResidual = std::numeric_limits<double>::infinity();
  while (true) {
    if (result.residual <= options.tolerance) {
      result.status = NurbsInverseStatus::Converged;
      return result;
    }
    if (result.iterations >= options.maxIterations) {
      result.status = NurbsInverseStatus::NotConverged;
      return result;
    }
    if (canReseed && reseeds < 2 && result.residual > 0.5 * previousResidual) {
      const int depth = volume.collapsedDirection;
      const double nearCentre = volume.domainEnd(depth) - 0.1 * (volume.domainEnd(depth) - volume.domainStart(depth));
      if (result.parameter[depth] > nearCentre) {
        ++reseeds;
        Eigen::Vector3d reseeded = result.parameter;
        result.evaluations += reseedAroundTheCentralCurve(volume, x, reseeded);
        Eigen::Vector3d point;
        Eigen::Matrix3d jacobian;
        evaluator.evaluate(reseeded, point, jacobian);
        ++result.evaluations;
        if ((x - point).norm() < result.residual) {
          result.parameter = reseeded;
          result.point = point;
          result.jacobian = jacobian;
          residual = x - point;
          result.residual = residual.norm();
          previousResidual = std::numeric_limits<double>::infinity();
          continue;
        }
      }
    }
    previousResidual = result.residual;
    Eigen::Vector3d step = newtonStep(result.jacobian, residual);
    // Active set: bounded directions at a bound that the step would leave. The collapsed end is no
    // bound (normaliseParameter continues through it), the closed direction has none.
    bool fixed[3] = {false, false, false};
    bool anyFixed = false;
    for (int d = 0; d < 3; ++d) {
      if (d == volume.closedDirection) continue;
      const double u = result.parameter[d];
      const bool atStart = u <= volume.domainStart(d) && step[d] < 0.0;
      const bool atEnd = u >= volume.domainEnd(d) && step[d] > 0.0 && d != volume.collapsedDirection;
      fixed[d] = atStart || atEnd;
      anyFixed |= fixed[d];
    }
    if (anyFixed) {
      step = reducedStep(result.jacobian, residual, fixed);
      // Stationary on the boundary: x - V(u) points out through a face and is nearly normal to it (the
      // least-squares move along the face is below 5% of the distance, i.e. the residual is within
      // about 3 degrees of the face normal), so x lies outside and u is close to its nearest boundary
      // point. (Converging the projection further would cost iterations: Gauss-Newton on a curved face
      // converges only linearly when the residual is large.)
      if ((result.jacobian * step).norm() <= 0.05 * result.residual + options.tolerance) {
        result.status = NurbsInverseStatus::Outside;
        return result;
      }
    }
    step = limitStep(volume, step);
    bool decreased = false;
    double fraction = 1.0;
    for (int attempt = 0; attempt <= kMaxBacktracks; ++attempt, fraction *= 0.5) {
      const Eigen::Vector3d trial = normaliseParameter(volume, result.parameter + fraction * step);
      Eigen::Vector3d trialPoint;
      Eigen::Matrix3d trialJacobian;
      evaluator.evaluate(trial, trialPoint, trialJacobian);
      ++result.evaluations;
      const Eigen::Vector3d trialResidual = x - trialPoint;
      const double trialNorm = trialResidual.norm();
      if (trialNorm < result.residual) {
        result.parameter = trial;
        result.point = trialPoint;
        result.jacobian = trialJacobian;
        residual = trialResidual;
        result.residual = trialNorm;
        decreased = true;
        break;
      }
    }
    ++result.iterations;
    if (!decreased) {
      result.status = anyFixed ? NurbsInverseStatus::Outside : NurbsInverseStatus::NotConverged;
      return result;
    }
  }
}

NurbsInverse invertNurbsVolume(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x,
                               const NurbsInverseOptions& options) {
  if (!mayLieInNurbsVolume(lattice, x)) return nearestLatticeInverse(lattice, x);
  NurbsInverse best;
  best.residual = std::numeric_limits<double>::infinity();
  int iterations = 0, evaluations = 0;
  for (int index : nearestLatticePoints(lattice, x, options.coldStarts)) {
    NurbsInverse run = newtonInvertNurbsVolume(lattice.evaluator, x, lattice.parameters[index], options);
    iterations += run.iterations;
    evaluations += run.evaluations;
    const bool better = run.converged() ||
                        (run.status == NurbsInverseStatus::Outside &&
                         (best.status != NurbsInverseStatus::Outside || run.residual < best.residual)) ||
                        (best.status == NurbsInverseStatus::NotConverged &&
                         run.status == NurbsInverseStatus::NotConverged && run.residual < best.residual);
    if (better) best = run;
    if (run.converged()) break;
  }
  best.iterations = iterations;
  best.evaluations = evaluations;
  return best;
}

NurbsInverse invertNurbsVolumeFrom(const NurbsInverseLattice& lattice, const Eigen::Vector3d& x,
                                   const NurbsInverse& neighbour, const NurbsInverseOptions& options) {
  if (!mayLieInNurbsVolume(lattice, x)) return nearestLatticeInverse(lattice, x);
  const NurbsVolume& volume = lattice.evaluator.volume();
  Eigen::Vector3d start = neighbour.parameter;
  if (neighbour.jacobian.allFinite() && neighbour.jacobian.squaredNorm() > 0.0) {
    const Eigen::Vector3d step = newtonStep(neighbour.jacobian, x - neighbour.point);
    if (step.allFinite()) start += limitStep(volume, step);
  }
  NurbsInverse run = newtonInvertNurbsVolume(lattice.evaluator, x, start, options);
  if (run.converged()) return run;
  NurbsInverse cold = invertNurbsVolume(lattice, x, options);
  cold.iterations += run.iterations;
  cold.evaluations += run.evaluations;
  return cold;
}

}  // namespace hexflesh
