// The harmonic fibre field against analytic fields: linear along a box, the angle round a ring segment.
#include "hexflesh/fibres/HarmonicFibreField.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

using Map = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

/// The surface of the parameter box [0, n0] × [0, n1] × [0, n2] mapped through `map` (orientation
/// preserving), each face a lattice of quads split into two triangles, counter-clockwise from outside.
SurfaceMesh mappedBox(const std::array<int, 3>& n, const Map& map, const std::string& name) {
  SurfaceMesh mesh;
  mesh.name = name;
  std::map<std::array<int, 3>, std::int32_t> index;
  const auto vertex = [&](std::array<int, 3> p) {
    const auto [it, added] = index.emplace(p, std::int32_t(mesh.vertices.size()));
    if (added) mesh.vertices.push_back(map(Eigen::Vector3d(p[0], p[1], p[2])));
    return it->second;
  };
  for (int d = 0; d < 3; ++d) {
    const int u = (d + 1) % 3, v = (d + 2) % 3;
    for (const int side : {0, n[d]})
      for (int a = 0; a < n[u]; ++a)
        for (int b = 0; b < n[v]; ++b) {
          std::array<std::int32_t, 4> quad;
          const int corners[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
          for (int c = 0; c < 4; ++c) {
            std::array<int, 3> p;
            p[d] = side;
            p[u] = corners[c][0];
            p[v] = corners[c][1];
            quad[c] = vertex(p);
          }
          // e_u × e_v = e_d: counter-clockwise in (u, v) faces +d, outward on the high side.
          if (side == 0) std::swap(quad[1], quad[3]);
          mesh.triangles.push_back({quad[0], quad[1], quad[2]});
          mesh.triangles.push_back({quad[0], quad[2], quad[3]});
        }
  }
  return mesh;
}

double signedVolume(const SurfaceMesh& mesh) {
  double volume = 0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6.0;
  return volume;
}

std::vector<std::int32_t> verticesWhere(const SurfaceMesh& mesh, const std::function<bool(const Eigen::Vector3d&)>& in,
                                        std::int32_t first = 0) {
  std::vector<std::int32_t> selected;
  for (std::int32_t v = first; v < std::int32_t(mesh.vertices.size()); ++v)
    if (in(mesh.vertices[std::size_t(v)])) selected.push_back(v);
  return selected;
}

/// An axis-aligned box from low to high, its faces a lattice of at most `step` mm.
SurfaceMesh latticeBox(const Eigen::Vector3d& low, const Eigen::Vector3d& high, double step,
                       const std::string& name = "box") {
  std::array<int, 3> n;
  for (int d = 0; d < 3; ++d) n[d] = int(std::ceil((high[d] - low[d]) / step));
  const Eigen::Vector3d cell = (high - low).cwiseQuotient(Eigen::Vector3d(n[0], n[1], n[2]));
  return mappedBox(n, [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return low + p.cwiseProduct(cell); }, name);
}

/// The centres of the field's cells (floor(min / s) × s − s is its corner) that `in` holds.
std::vector<Eigen::Vector3d> cellCentres(const SurfaceMesh& mesh, double spacing,
                                         const std::function<bool(const Eigen::Vector3d&)>& in) {
  Eigen::Vector3d low = mesh.vertices[0], high = low;
  for (const auto& v : mesh.vertices) low = low.cwiseMin(v), high = high.cwiseMax(v);
  Eigen::Vector3d corner;
  for (int d = 0; d < 3; ++d) corner[d] = std::floor(low[d] / spacing) * spacing - spacing;
  std::vector<Eigen::Vector3d> centres;
  for (double z = corner.z() + spacing / 2; z < high.z() + spacing; z += spacing)
    for (double y = corner.y() + spacing / 2; y < high.y() + spacing; y += spacing)
      for (double x = corner.x() + spacing / 2; x < high.x() + spacing; x += spacing)
        if (in({x, y, z})) centres.emplace_back(x, y, z);
  return centres;
}

double degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

/// Throws Error whose message names the mesh and holds `phrase`.
void expectError(const std::function<void()>& make, const std::string& mesh, const std::string& phrase) {
  try {
    make();
    ADD_FAILURE() << "no Error; expected one saying '" << phrase << "'";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'" + mesh + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(phrase), std::string::npos) << message;
  }
}

TEST(HarmonicFibreField, StraightBoxHasTheAxisAsDirectionAndALinearValue) {
  const double spacing = 0.5;
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(::testing::Message() << "box along axis " << axis);
    const int across = (axis + 1) % 3, third = (axis + 2) % 3;
    Eigen::Vector3d high;
    high[axis] = 20;
    high[across] = 4;
    high[third] = 3;
    const SurfaceMesh box = latticeBox(Eigen::Vector3d::Zero(), high, spacing / 2, "straight");
    ASSERT_GT(signedVolume(box), 0);
    const auto origin = verticesWhere(box, [&](const Eigen::Vector3d& p) { return p[axis] == 0; });
    const auto insertion = verticesWhere(box, [&](const Eigen::Vector3d& p) { return p[axis] == 20; });
    const HarmonicFibreField field(box, origin, insertion, HarmonicFieldOptions{});
    const HarmonicFieldStatistics& stats = field.statistics();
    EXPECT_EQ(stats.cells, 40 * 8 * 6);
    EXPECT_EQ(stats.originCells, 8 * 6);
    EXPECT_EQ(stats.insertionCells, 8 * 6);
    EXPECT_EQ(stats.unreachedCells, 0);
    const Eigen::Vector3d along = Eigen::Vector3d::Unit(axis);
    const auto centres = cellCentres(box, spacing, [&](const Eigen::Vector3d& p) {
      return (p.array() > 0).all() && (p.array() < high.array()).all();
    });
    ASSERT_EQ(std::int64_t(centres.size()), stats.cells);
    double worstDirection = 0, worstValue = 0;
    for (const Eigen::Vector3d& x : centres) {
      Eigen::Vector3d direction;
      ASSERT_TRUE(field.direction(x, direction)) << x.transpose();
      worstDirection = std::max(worstDirection, (direction - along).norm());
      // The held layers' centres are a quarter cell in from the end faces.
      worstValue = std::max(worstValue, std::abs(field.value(x) - (x[axis] - 0.25) / 19.5));
    }
    EXPECT_LE(worstDirection, 1e-9);
    EXPECT_LE(worstValue, 1e-9);
    std::printf("box along axis %d: %d CG iterations, |direction - axis| <= %.2e, |value - linear| <= %.2e\n", axis,
                stats.iterations, worstDirection, worstValue);
  }
}

TEST(HarmonicFibreField, RotatedBoxFollowsItsAxisAwayFromTheStaircaseEnds) {
  const double length = 20;
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())).matrix();
  const Eigen::Vector3d shift(1.3, -2.1, 0.7), size(4, 3, length);
  const std::array<int, 3> n{16, 12, 80};
  const SurfaceMesh box = mappedBox(
      n,
      [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
        return shift + rotation * p.cwiseProduct(size).cwiseQuotient(Eigen::Vector3d(n[0], n[1], n[2]));
      },
      "rotated");
  ASSERT_GT(signedVolume(box), 0);
  const Eigen::Vector3d along = rotation.col(2);
  const auto alongOf = [&](const Eigen::Vector3d& p) { return (p - shift).dot(along); };
  const auto origin = verticesWhere(box, [&](const Eigen::Vector3d& p) { return std::abs(alongOf(p)) < 1e-9; });
  const auto insertion =
      verticesWhere(box, [&](const Eigen::Vector3d& p) { return std::abs(alongOf(p) - length) < 1e-9; });
  ASSERT_EQ(origin.size(), std::size_t(17 * 13));
  const HarmonicFibreField field(box, origin, insertion, HarmonicFieldOptions{});
  const auto centres = cellCentres(box, 0.5, [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = rotation.transpose() * (p - shift);
    return q.x() > 0 && q.x() < 4 && q.y() > 0 && q.y() < 3 && q.z() > 0 && q.z() < length;
  });
  ASSERT_GT(centres.size(), 500u);
  double worst = 0;
  for (const Eigen::Vector3d& x : centres) {
    Eigen::Vector3d direction;
    ASSERT_TRUE(field.direction(x, direction)) << x.transpose();
    worst = std::max(worst, degrees(direction, along));
    if (std::getenv("HF_DIAG")) { const Eigen::Vector3d q = rotation.transpose() * (x - shift); std::printf("DIAG %.4f %.4f %.4f %.4f 0\n", std::min({q.x(), 4 - q.x(), q.y(), 3 - q.y()}), std::min(q.z(), length - q.z()), q.z(), degrees(direction, along)); }
  }
  std::printf("rotated box, 3 mm from its ends: worst angle %.3f degrees\n", worst);
  EXPECT_LE(worst, 2.0);
}

TEST(HarmonicFibreField, RingSegmentHasTheNormalisedAngleAndTangentialDirections) {
  constexpr double kInner = 8, kOuter = 12, kHeight = 3, kFirst = -50 * M_PI / 180, kLast = 70 * M_PI / 180;
  const std::array<int, 3> n{16, 160, 12};
  const SurfaceMesh ring = mappedBox(
      n,
      [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
        const double r = kInner + (kOuter - kInner) * p[0] / n[0], theta = kFirst + (kLast - kFirst) * p[1] / n[1];
        return {r * std::cos(theta), r * std::sin(theta), kHeight * p[2] / n[2]};
      },
      "ring");
  ASSERT_GT(signedVolume(ring), 0);
  const auto angleOf = [](const Eigen::Vector3d& p) { return std::atan2(p.y(), p.x()); };
  const auto origin = verticesWhere(ring, [&](const Eigen::Vector3d& p) { return std::abs(angleOf(p) - kFirst) < 1e-9; });
  const auto insertion =
      verticesWhere(ring, [&](const Eigen::Vector3d& p) { return std::abs(angleOf(p) - kLast) < 1e-9; });
  ASSERT_EQ(origin.size(), std::size_t(17 * 13));
  const HarmonicFibreField field(ring, origin, insertion, HarmonicFieldOptions{});
  const auto centres = cellCentres(ring, 0.5, [&](const Eigen::Vector3d& p) {
    const double r = std::hypot(p.x(), p.y()), theta = angleOf(p);
    return r > kInner && r < kOuter && theta > kFirst && theta < kLast && p.z() > 0 && p.z() < kHeight;
  });
  ASSERT_GT(centres.size(), 1000u);
  double sum = 0, worst = 0, worstValue = 0;
  for (const Eigen::Vector3d& x : centres) {
    Eigen::Vector3d direction;
    ASSERT_TRUE(field.direction(x, direction)) << x.transpose();
    const Eigen::Vector3d tangent = Eigen::Vector3d(-x.y(), x.x(), 0).normalized();
    const double error = degrees(direction, tangent);
    if (std::getenv("HF_DIAG")) { const double r = std::hypot(x.x(), x.y()); std::printf("DIAG %.4f %.4f %.4f %.4f %.4f\n", std::min(r - kInner, kOuter - r), std::min(angleOf(x) - kFirst, kLast - angleOf(x)) * r, x.z(), error, field.value(x) - (angleOf(x) - kFirst) / (kLast - kFirst)); }
    sum += error;
    worst = std::max(worst, error);
    worstValue = std::max(worstValue, std::abs(field.value(x) - (angleOf(x) - kFirst) / (kLast - kFirst)));
  }
  const double mean = sum / double(centres.size());
  std::printf("ring segment, %zu cell centres: angle error mean %.3f, max %.3f degrees; |value - angle| <= %.4f\n",
              centres.size(), mean, worst, worstValue);
  ::testing::Test::RecordProperty("mean_angle_error_degrees", std::to_string(mean));
  ::testing::Test::RecordProperty("max_angle_error_degrees", std::to_string(worst));
  EXPECT_LE(mean, 2.0);
  EXPECT_LE(worst, 10.0);
  EXPECT_LE(worstValue, 0.05);
}

TEST(HarmonicFibreField, PartWithNeitherRegionIsUnreached) {
  SurfaceMesh twoBoxes = latticeBox({0, 0, 0}, {3, 3, 10}, 0.25, "pair");
  const SurfaceMesh other = latticeBox({6, 0, 0}, {8, 2, 4}, 0.25);
  const std::int32_t offset = std::int32_t(twoBoxes.vertices.size());
  twoBoxes.vertices.insert(twoBoxes.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto t : other.triangles) twoBoxes.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const auto origin = verticesWhere(twoBoxes, [](const Eigen::Vector3d& p) { return p.x() < 4 && p.z() == 0; });
  const auto insertion = verticesWhere(twoBoxes, [](const Eigen::Vector3d& p) { return p.x() < 4 && p.z() == 10; });
  const HarmonicFibreField field(twoBoxes, origin, insertion, HarmonicFieldOptions{});
  EXPECT_EQ(field.statistics().cells, 6 * 6 * 20 + 4 * 4 * 8);
  EXPECT_EQ(field.statistics().unreachedCells, 4 * 4 * 8);
  Eigen::Vector3d direction;
  EXPECT_FALSE(field.direction({7, 1, 2}, direction));
  EXPECT_TRUE(std::isnan(field.value({7, 1, 2})));
  EXPECT_TRUE(field.direction({1.5, 1.5, 5}, direction));
  EXPECT_NEAR(direction.z(), 1.0, 1e-9);
  EXPECT_FALSE(field.direction({1.5, 1.5, 12}, direction)) << "more than a cell beyond the box";
  EXPECT_TRUE(field.direction({1.5, 1.5, 10.2}, direction)) << "within a cell of the last centre";
}

TEST(HarmonicFibreField, RefusesRegionsAndMeshesItCannotUse) {
  const SurfaceMesh box = latticeBox({0, 0, 0}, {4, 3, 10}, 0.25, "muscle");
  const auto low = verticesWhere(box, [](const Eigen::Vector3d& p) { return p.z() == 0; });
  const auto high = verticesWhere(box, [](const Eigen::Vector3d& p) { return p.z() == 10; });
  const HarmonicFieldOptions options;
  expectError([&] { HarmonicFibreField(box, low, low, options); }, "muscle", "origin and insertion regions touch");
  expectError([&] { HarmonicFibreField(box, {}, high, options); }, "muscle", "origin region is empty");
  expectError([&] { HarmonicFibreField(box, low, {}, options); }, "muscle", "insertion region is empty");
  expectError([&] { HarmonicFibreField(box, low, {std::int32_t(box.vertices.size())}, options); }, "muscle",
              "insertion vertex");
  expectError([&] { HarmonicFibreField(box, {-1}, high, options); }, "muscle", "origin vertex -1");

  SurfaceMesh apart = box;
  apart.name = "apart";
  const SurfaceMesh other = latticeBox({6, 0, 0}, {10, 3, 10}, 0.25);
  const std::int32_t offset = std::int32_t(apart.vertices.size());
  apart.vertices.insert(apart.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto t : other.triangles) apart.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const auto otherHigh = verticesWhere(apart, [](const Eigen::Vector3d& p) { return p.z() == 10; }, offset);
  expectError([&] { HarmonicFibreField(apart, low, otherHigh, options); }, "apart",
              "not connected through the muscle");

  const SurfaceMesh sheet = latticeBox({0, 0, 0}, {4, 0.2, 10}, 0.1, "sheet");
  expectError(
      [&] {
        HarmonicFibreField(sheet, verticesWhere(sheet, [](const Eigen::Vector3d& p) { return p.z() == 0; }),
                           verticesWhere(sheet, [](const Eigen::Vector3d& p) { return p.z() == 10; }), options);
      },
      "sheet", "smaller spacing");

  HarmonicFieldOptions coarse;
  coarse.spacing = 0;
  EXPECT_THROW(coarse.check(), Error);
  HarmonicFieldOptions few;
  few.maxIterations = 2;
  expectError([&] { HarmonicFibreField(box, low, high, few); }, "muscle", "maxIterations");
}

TEST(HarmonicFibreField, SameFieldForAnyThreadCount) {
  constexpr double kInner = 8, kOuter = 12;
  const std::array<int, 3> n{8, 64, 6};
  const SurfaceMesh ring = mappedBox(
      n,
      [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
        const double r = kInner + (kOuter - kInner) * p[0] / n[0], theta = 2.0 * p[1] / n[1];
        return {r * std::cos(theta), r * std::sin(theta), 3.0 * p[2] / n[2]};
      },
      "ring");
  const auto origin = verticesWhere(ring, [](const Eigen::Vector3d& p) { return std::abs(p.y()) < 1e-12; });
  const auto insertion = verticesWhere(ring, [](const Eigen::Vector3d& p) {
    return std::abs(std::atan2(p.y(), p.x()) - 2.0) < 1e-9;
  });
  const auto sample = [&] {
    const HarmonicFibreField field(ring, origin, insertion, HarmonicFieldOptions{});
    std::vector<double> out;
    for (const Eigen::Vector3d& x : cellCentres(ring, 0.5, [](const Eigen::Vector3d&) { return true; })) {
      Eigen::Vector3d direction = Eigen::Vector3d::Zero();
      field.direction(x + Eigen::Vector3d(0.1, 0.2, 0.05), direction);
      out.insert(out.end(), {field.value(x), direction.x(), direction.y(), direction.z()});
    }
    return out;
  };
  const std::vector<double> many = sample(), again = sample();
  std::vector<double> one;
  {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = sample();
  }
  ASSERT_EQ(many.size(), one.size());
  EXPECT_EQ(std::memcmp(many.data(), again.data(), many.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(many.data(), one.data(), many.size() * sizeof(double)), 0);
}

}  // namespace
}  // namespace hexflesh
