#pragma once
// Shapes with known exact geometry for the NURBS tests, built from textbook constructions (rational
// quadratic circle, surface of revolution, Piegl & Tiller A7.1 / A8.1) and not from the code under test.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/nurbs/NurbsCurve.h"
#include "hexflesh/nurbs/NurbsSurface.h"

namespace hexflesh::test {

constexpr double kPi = 3.14159265358979323846;

/// The full circle of radius `radius` in the xy-plane as a 9-point rational quadratic (clamped, closed).
inline NurbsCurve rationalCircle(double radius) {
  const double s = std::sqrt(0.5);
  NurbsCurve curve;
  curve.degree = 2;
  curve.knots = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
  const double corners[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  for (int i = 0; i < 9; ++i) {
    curve.controlPoints.emplace_back(radius * corners[i][0], radius * corners[i][1], 0.0);
    curve.weights.push_back(i % 2 ? s : 1.0);
  }
  return curve;
}

/// Exact point of rationalCircle at u by the closed Bernstein form of the quarter arc it falls in.
inline Eigen::Vector3d circleReference(double radius, double u) {
  const int quarter = std::min(3, static_cast<int>(std::floor(4.0 * u)));
  const double t = 4.0 * u - quarter;
  const double a0 = quarter * kPi / 2, a1 = a0 + kPi / 2, s = std::sqrt(0.5);
  const Eigen::Vector2d p0(std::cos(a0), std::sin(a0)), p2(std::cos(a1), std::sin(a1)), p1 = p0 + p2;
  const double b0 = (1 - t) * (1 - t), b1 = 2 * t * (1 - t) * s, b2 = t * t;
  const Eigen::Vector2d point = radius * (b0 * p0 + b1 * p1 + b2 * p2) / (b0 + b1 + b2);
  return {point.x(), point.y(), 0.0};
}

/// The weight function (Bernstein denominator) of rationalCircle at u.
inline double circleWeight(double u) {
  const int quarter = std::min(3, static_cast<int>(std::floor(4.0 * u)));
  const double t = 4.0 * u - quarter;
  return (1 - t) * (1 - t) + 2 * t * (1 - t) * std::sqrt(0.5) + t * t;
}

/// Cylinder of radius `radius` around the z-axis from z = 0 to z = height: closed u (the circle), along
/// v cubic with 5 rows at the Greville abscissae so that z = height * v exactly.
inline NurbsSurface nurbsCylinder(double radius, double height) {
  const NurbsCurve circle = rationalCircle(radius);
  NurbsSurface surface;
  surface.name = "cylinder";
  surface.degrees = {2, 3};
  surface.counts = {9, 5};
  surface.knots[0] = circle.knots;
  surface.knots[1] = {0, 0, 0, 0, 0.5, 1, 1, 1, 1};
  const double greville[5] = {0, 1.0 / 6, 0.5, 5.0 / 6, 1};
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 9; ++i) {
      surface.controlPoints.push_back(circle.controlPoints[i] + Eigen::Vector3d(0, 0, height * greville[j]));
      surface.weights.push_back(circle.weights[i]);
    }
  surface.closedDirection = 0;
  surface.alongDirection = 1;
  return surface;
}

/// Tube of radius `tubeRadius` bent along the arc of radius `bendRadius` round the z-axis, from the
/// +x axis over `angle` (< pi) radians: a surface of revolution (A8.1). Along v is one rational quadratic
/// arc; the cross-section (u, closed) is rationalCircle in the xz-plane centred at (bendRadius, 0, 0).
inline NurbsSurface bentTube(double bendRadius, double tubeRadius, double angle) {
  const NurbsCurve circle = rationalCircle(tubeRadius);
  NurbsSurface surface;
  surface.name = "bent-tube";
  surface.degrees = {2, 2};
  surface.counts = {9, 3};
  surface.knots[0] = circle.knots;
  surface.knots[1] = {0, 0, 0, 1, 1, 1};
  const double half = 0.5 * angle;
  for (int j = 0; j < 3; ++j) {
    const double rotation = j * half, scale = j == 1 ? 1.0 / std::cos(half) : 1.0,
                 weight = j == 1 ? std::cos(half) : 1.0;
    for (int i = 0; i < 9; ++i) {
      const Eigen::Vector3d generatrix(bendRadius + circle.controlPoints[i].x(), 0.0, circle.controlPoints[i].y());
      const Eigen::Vector3d point(scale * generatrix.x() * std::cos(rotation),
                                  scale * generatrix.x() * std::sin(rotation), generatrix.z());
      surface.controlPoints.push_back(point);
      surface.weights.push_back(circle.weights[i] * weight);
    }
  }
  return surface;
}

/// A generic closed surface: periodic cubic around (8 distinct points, wrapped), cubic along (6 rows)
/// on a wavy centre line with varying radii and random weights in [0.7, 1.3] (not separable).
inline NurbsSurface wavyPeriodicTube(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> weight(0.7, 1.3), jitter(-0.4, 0.4);
  const int distinct = 8, p = 3, rows = 6;
  NurbsSurface surface;
  surface.name = "wavy-tube";
  surface.degrees = {p, 3};
  surface.counts = {distinct + p, rows};
  for (int i = 0; i <= distinct + 2 * p; ++i) surface.knots[0].push_back((i - p) / static_cast<double>(distinct));
  surface.knots[1] = {0, 0, 0, 0, 0.3, 0.6, 1, 1, 1, 1};
  std::vector<Eigen::Vector3d> points(distinct * rows);
  std::vector<double> weights(distinct * rows);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < distinct; ++i) {
      const double angle = 2 * kPi * i / distinct, radius = 5.0 + 1.5 * std::sin(0.9 * j) + jitter(random);
      points[i + distinct * j] =
          Eigen::Vector3d(3.0 * std::sin(0.7 * j) + radius * std::cos(angle), radius * std::sin(angle), 8.0 * j);
      weights[i + distinct * j] = weight(random);
    }
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < distinct + p; ++i) {
      surface.controlPoints.push_back(points[i % distinct + distinct * j]);
      surface.weights.push_back(weights[i % distinct + distinct * j]);
    }
  return surface;
}

/// A closed, outward-oriented triangle mesh of a tube: `surfacePoint(s, phi)` for s in [0,1] along
/// the tube and phi in [0, 2pi) around, `rings` x `segments` vertices, closed by fans to the end
/// points `surfacePoint`'s axis gives (`axisPoint(0)`, `axisPoint(1)`).
inline SurfaceMesh tubeMesh(const std::function<Eigen::Vector3d(double, double)>& surfacePoint,
                            const std::function<Eigen::Vector3d(double)>& axisPoint, int rings, int segments) {
  SurfaceMesh mesh;
  mesh.name = "test-tube";
  mesh.file = "in-memory";
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < segments; ++k)
      mesh.vertices.push_back(surfacePoint(r / double(rings - 1), 2 * kPi * k / segments));
  const int start = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(axisPoint(0.0));
  mesh.vertices.push_back(axisPoint(1.0));
  auto at = [&](int r, int k) { return r * segments + (k % segments); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      mesh.triangles.push_back({at(r, k), at(r, k + 1), at(r + 1, k + 1)});
      mesh.triangles.push_back({at(r, k), at(r + 1, k + 1), at(r + 1, k)});
    }
  for (int k = 0; k < segments; ++k) {
    mesh.triangles.push_back({start, at(0, k + 1), at(0, k)});
    mesh.triangles.push_back({start + 1, at(rings - 1, k), at(rings - 1, k + 1)});
  }
  // Orient outwards: flip everything if the enclosed signed volume is negative.
  double volume = 0.0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  if (volume < 0.0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

}  // namespace hexflesh::test
