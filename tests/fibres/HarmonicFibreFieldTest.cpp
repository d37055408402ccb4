// The harmonic fibre field against analytic fields: linear along a box, the angle round a ring segment.
#include "hexflesh/fibres/HarmonicFibreField.h"

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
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
  return mappedBox(
      n, [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return low + p.cwiseProduct(cell); }, name);
}

/// Adds `part`'s vertices and triangles to `mesh`.
void append(SurfaceMesh& mesh, const SurfaceMesh& part) {
  const std::int32_t offset = std::int32_t(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

/// The centres of the field's cells (floor(min / s) × s − s is its corner) that `in` holds.
std::vector<Eigen::Vector3d> cellCentres(const SurfaceMesh& mesh, double spacing,
                                         const std::function<bool(const Eigen::Vector3d&)>& in) {
  Eigen::Vector3d low = mesh.vertices[0], high = low;
  for (const auto& v : mesh.vertices) low = low.cwiseMin(v), high = high.cwiseMax(v);
  Eigen::Vector3d corner;
  std::array<int, 3> size;
  for (int d = 0; d < 3; ++d) {
    corner[d] = std::floor(low[d] / spacing) * spacing - spacing;
    size[d] = int(std::floor((high[d] - corner[d]) / spacing)) + 2;
  }
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < size[2]; ++k)
    for (int j = 0; j < size[1]; ++j)
      for (int i = 0; i < size[0]; ++i) {
        const Eigen::Vector3d x = corner + spacing * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        if (in(x)) centres.push_back(x);
      }
  return centres;
}

double degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

/// Expects `make` to throw an Error whose message names the mesh and holds `phrase`.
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

/// Mean and largest angle, in degrees, between direction() and the analytic direction over some points.
struct AngleErrors {
  double sum = 0, largest = 0;
  std::int64_t count = 0, withoutDirection = 0;
  /// @return whether the field has a direction at x
  bool add(const HarmonicFibreField& field, const Eigen::Vector3d& x, const Eigen::Vector3d& expected) {
    Eigen::Vector3d direction;
    if (!field.direction(x, direction)) {
      ++withoutDirection;
      return false;
    }
    const double error = degrees(direction, expected);
    sum += error;
    largest = std::max(largest, error);
    ++count;
    return true;
  }
  double mean() const { return count > 0 ? sum / double(count) : 0.0; }
};

TEST(HarmonicFibreField, StraightBoxHasTheAxisAsDirectionAndALinearValue) {
  const double spacing = 0.5;
  HarmonicFieldOptions options;
  // The directions' error is about ten times the solve's residual (1.3e-9 at the default 1e-10).
  options.tolerance = 1e-12;
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(::testing::Message() << "box along axis " << axis);
    Eigen::Vector3d high;
    high[axis] = 20;
    high[(axis + 1) % 3] = 4;
    high[(axis + 2) % 3] = 3;
    const SurfaceMesh box = latticeBox(Eigen::Vector3d::Zero(), high, spacing / 2, "straight");
    ASSERT_GT(signedVolume(box), 0);
    const auto origin = verticesWhere(box, [&](const Eigen::Vector3d& p) { return p[axis] == 0; });
    const auto insertion = verticesWhere(box, [&](const Eigen::Vector3d& p) { return p[axis] == 20; });
    const HarmonicFibreField field(box, origin, insertion, options);
    const HarmonicFieldStatistics& stats = field.statistics();
    EXPECT_EQ(stats.cells, 40 * 8 * 6);
    EXPECT_EQ(stats.originCells, 8 * 6);
    EXPECT_EQ(stats.insertionCells, 8 * 6);
    EXPECT_EQ(stats.unreachedCells, 0);
    EXPECT_LE(stats.residual, 1e-12);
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
    std::printf("box along axis %d: %d CG iterations, |direction - axis| <= %.2e, |value - linear| <= %.2e\n", axis,
                stats.iterations, worstDirection, worstValue);
    EXPECT_LE(worstDirection, 1e-9);
    EXPECT_LE(worstValue, 1e-9);
  }
}

// Slanted walls and ends are staircases of cells: no flux crosses a step, and an axis without an inside
// neighbour has no gradient, so the cells along the surface are off by tens of degrees while the
// error falls to a few degrees two cells in.
TEST(HarmonicFibreField, RotatedBoxFollowsItsAxisInsideItsSurfaceLayer) {
  constexpr double kWidth = 6, kDepth = 5, kLength = 20;
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())).matrix();
  const Eigen::Vector3d shift(1.3, -2.1, 0.7), size(kWidth, kDepth, kLength);
  const std::array<int, 3> n{24, 20, 80};
  const SurfaceMesh box = mappedBox(
      n,
      [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
        return shift + rotation * p.cwiseProduct(size).cwiseQuotient(Eigen::Vector3d(n[0], n[1], n[2]));
      },
      "rotated");
  ASSERT_GT(signedVolume(box), 0);
  const Eigen::Vector3d along = rotation.col(2);
  const auto local = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return rotation.transpose() * (p - shift); };
  const auto origin = verticesWhere(box, [&](const Eigen::Vector3d& p) { return std::abs(local(p).z()) < 1e-9; });
  const auto insertion =
      verticesWhere(box, [&](const Eigen::Vector3d& p) { return std::abs(local(p).z() - kLength) < 1e-9; });
  ASSERT_EQ(origin.size(), std::size_t(25 * 21));
  const HarmonicFibreField field(box, origin, insertion, HarmonicFieldOptions{});
  AngleErrors all, core;
  for (const Eigen::Vector3d& x : cellCentres(box, 0.5, [&](const Eigen::Vector3d& p) {
         const Eigen::Vector3d q = local(p);
         return q.x() > 0 && q.x() < kWidth && q.y() > 0 && q.y() < kDepth && q.z() > 0 && q.z() < kLength;
       })) {
    const Eigen::Vector3d q = local(x);
    const double wall = std::min({q.x(), kWidth - q.x(), q.y(), kDepth - q.y()});
    if (!all.add(field, x, along)) {
      EXPECT_TRUE(q.z() < 0.5 || q.z() > kLength - 0.5) << "only held cells amid their region lack a gradient";
    }
    if (wall >= 1 && q.z() >= 2 && q.z() <= kLength - 2) core.add(field, x, along);
  }
  std::printf(
      "rotated box, %ld cell centres: mean %.3f, max %.3f degrees (%ld without a direction); %ld of them 1 mm "
      "from its walls and 2 mm from its ends: mean %.3f, max %.3f degrees\n",
      all.count, all.mean(), all.largest, all.withoutDirection, core.count, core.mean(), core.largest);
  EXPECT_EQ(field.statistics().unreachedCells, 0);
  EXPECT_EQ(core.withoutDirection, 0);
  ASSERT_GT(core.count, 500);
  EXPECT_LE(core.mean(), 2.0);
  EXPECT_LE(core.largest, 10.0);
  // The surface layer: measured 6.39 and 65.8 degrees.
  EXPECT_LE(all.mean(), 7.0);
  EXPECT_LE(all.largest, 70.0);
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
  const auto origin =
      verticesWhere(ring, [&](const Eigen::Vector3d& p) { return std::abs(angleOf(p) - kFirst) < 1e-9; });
  const auto insertion =
      verticesWhere(ring, [&](const Eigen::Vector3d& p) { return std::abs(angleOf(p) - kLast) < 1e-9; });
  ASSERT_EQ(origin.size(), std::size_t(17 * 13));
  const HarmonicFibreField field(ring, origin, insertion, HarmonicFieldOptions{});
  AngleErrors all, core;
  double worstValue = 0;
  for (const Eigen::Vector3d& x : cellCentres(ring, 0.5, [&](const Eigen::Vector3d& p) {
         const double r = std::hypot(p.x(), p.y()), theta = angleOf(p);
         return r > kInner && r < kOuter && theta > kFirst && theta < kLast && p.z() > 0 && p.z() < kHeight;
       })) {
    const double r = std::hypot(x.x(), x.y()), theta = angleOf(x);
    const Eigen::Vector3d tangent(-x.y() / r, x.x() / r, 0);
    all.add(field, x, tangent);
    if (std::min(r - kInner, kOuter - r) >= 1 && r * std::min(theta - kFirst, kLast - theta) >= 1)
      core.add(field, x, tangent);
    worstValue = std::max(worstValue, std::abs(field.value(x) - (theta - kFirst) / (kLast - kFirst)));
  }
  std::printf(
      "ring segment, %ld cell centres: mean %.3f, max %.3f degrees; %ld of them 1 mm from its curved walls "
      "and its ends: mean %.3f, max %.3f degrees; |value - normalised angle| <= %.4f\n",
      all.count, all.mean(), all.largest, core.count, core.mean(), core.largest, worstValue);
  ::testing::Test::RecordProperty("mean_angle_error_degrees", std::to_string(all.mean()));
  ::testing::Test::RecordProperty("max_angle_error_degrees", std::to_string(all.largest));
  ::testing::Test::RecordProperty("core_mean_angle_error_degrees", std::to_string(core.mean()));
  ::testing::Test::RecordProperty("core_max_angle_error_degrees", std::to_string(core.largest));
  EXPECT_EQ(all.withoutDirection, 0);
  ASSERT_GT(core.count, 800);
  EXPECT_LE(core.mean(), 2.0);
  EXPECT_LE(core.largest, 10.0);
  // The surface layer (see the rotated box): 3.71 and 48.5 degrees at 0.5 mm, 2.05 and 41.3 at 0.25 mm.
  EXPECT_LE(all.mean(), 4.0);
  EXPECT_LE(all.largest, 50.0);
  EXPECT_LE(worstValue, 0.03);
}

TEST(HarmonicFibreField, PartWithNeitherRegionIsUnreached) {
  SurfaceMesh twoBoxes = latticeBox({0, 0, 0}, {3, 3, 10}, 0.25, "pair");
  append(twoBoxes, latticeBox({6, 0, 0}, {8, 2, 4}, 0.25));
  const auto origin = verticesWhere(twoBoxes, [](const Eigen::Vector3d& p) { return p.x() < 4 && p.z() == 0; });
  const auto insertion = verticesWhere(twoBoxes, [](const Eigen::Vector3d& p) { return p.x() < 4 && p.z() == 10; });
  const HarmonicFibreField field(twoBoxes, origin, insertion, HarmonicFieldOptions{});
  EXPECT_EQ(field.statistics().cells, 6 * 6 * 20 + 4 * 4 * 8);
  EXPECT_EQ(field.statistics().unreachedCells, 4 * 4 * 8);
  Eigen::Vector3d direction;
  EXPECT_FALSE(field.direction({7, 1, 2}, direction));
  EXPECT_TRUE(std::isnan(field.value({7, 1, 2})));
  ASSERT_TRUE(field.direction({1.5, 1.5, 5}, direction));
  EXPECT_NEAR(direction.z(), 1.0, 1e-9);
  EXPECT_NEAR(field.value({1.5, 1.5, 5}), (5 - 0.25) / 9.5, 1e-8);
  ASSERT_TRUE(field.direction({1.5, 1.5, 10.2}, direction)) << "within a cell of the last centres";
  EXPECT_NEAR(direction.z(), 1.0, 1e-9);
  EXPECT_FALSE(field.direction({1.5, 1.5, 10.3}, direction)) << "more than a cell from every centre";
  EXPECT_FALSE(field.direction({1e300, 0, 0}, direction));
}

TEST(HarmonicFibreField, RefusesRegionsAndMeshesItCannotUse) {
  const SurfaceMesh box = latticeBox({0, 0, 0}, {4, 3, 10}, 0.25, "muscle");
  const auto low = verticesWhere(box, [](const Eigen::Vector3d& p) { return p.z() == 0; });
  const auto high = verticesWhere(box, [](const Eigen::Vector3d& p) { return p.z() == 10; });
  const HarmonicFieldOptions options;
  expectError([&] { HarmonicFibreField(box, low, low, options); }, "muscle", "origin and insertion regions touch");
  expectError([&] { HarmonicFibreField(box, {}, high, options); }, "muscle", "the origin region is empty");
  expectError([&] { HarmonicFibreField(box, low, {}, options); }, "muscle", "the insertion region is empty");
  expectError([&] { HarmonicFibreField(box, low, {std::int32_t(box.vertices.size())}, options); }, "muscle",
              fmt::format("insertion vertex {} (entry 0 of the region) is out of range", box.vertices.size()));
  expectError([&] { HarmonicFibreField(box, {-1}, high, options); }, "muscle", "origin vertex -1");

  SurfaceMesh apart = box;
  apart.name = "apart";
  const std::int32_t second = std::int32_t(apart.vertices.size());
  append(apart, latticeBox({6, 0, 0}, {10, 3, 10}, 0.25));
  const auto secondHigh = verticesWhere(
      apart, [](const Eigen::Vector3d& p) { return p.z() == 10; }, second);
  expectError([&] { HarmonicFibreField(apart, low, secondHigh, options); }, "apart",
              "the origin and insertion regions are not connected through the muscle");
  // A fragment that holds one region only, beside a part that holds both, is left without a value.
  std::vector<std::int32_t> bothEnds = high;
  const auto secondLow = verticesWhere(
      apart, [](const Eigen::Vector3d& p) { return p.z() == 0; }, second);
  std::vector<std::int32_t> origins = low;
  origins.insert(origins.end(), secondLow.begin(), secondLow.end());
  const HarmonicFibreField withFragment(apart, origins, bothEnds, options);
  EXPECT_GT(withFragment.statistics().unreachedCells, 0);
  Eigen::Vector3d direction;
  EXPECT_TRUE(withFragment.direction({2, 1.5, 5}, direction));
  EXPECT_FALSE(withFragment.direction({8, 1.5, 5}, direction));

  const SurfaceMesh sheet = latticeBox({0, 0, 0}, {4, 0.2, 10}, 0.1, "sheet");
  const auto sheetLow = verticesWhere(sheet, [](const Eigen::Vector3d& p) { return p.z() == 0; });
  const auto sheetHigh = verticesWhere(sheet, [](const Eigen::Vector3d& p) { return p.z() == 10; });
  expectError([&] { HarmonicFibreField(sheet, sheetLow, sheetHigh, options); }, "sheet", "give a smaller spacing");

  HarmonicFieldOptions bad;
  bad.spacing = 0;
  EXPECT_THROW(bad.check(), Error);
  bad = HarmonicFieldOptions{};
  bad.tolerance = 0;
  EXPECT_THROW(bad.check(), Error);
  bad = HarmonicFieldOptions{};
  bad.maxIterations = 2;
  expectError([&] { HarmonicFibreField(box, low, high, bad); }, "muscle", "give a larger maxIterations");
}

TEST(HarmonicFibreField, SameBitsForAnyThreadCount) {
  const std::array<int, 3> n{8, 64, 6};
  const SurfaceMesh ring = mappedBox(
      n,
      [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
        const double r = 8 + 4 * p[0] / n[0], theta = 2.0 * p[1] / n[1];
        return {r * std::cos(theta), r * std::sin(theta), 3.0 * p[2] / n[2]};
      },
      "ring");
  const auto origin = verticesWhere(ring, [](const Eigen::Vector3d& p) { return p.y() == 0 && p.x() > 0; });
  const auto insertion =
      verticesWhere(ring, [](const Eigen::Vector3d& p) { return std::abs(std::atan2(p.y(), p.x()) - 2.0) < 1e-9; });
  const auto sample = [&] {
    const HarmonicFibreField field(ring, origin, insertion, HarmonicFieldOptions{});
    std::vector<double> out;
    for (const Eigen::Vector3d& x : cellCentres(ring, 0.5, [](const Eigen::Vector3d&) { return true; })) {
      const Eigen::Vector3d between = x + Eigen::Vector3d(0.1, 0.2, 0.05);
      Eigen::Vector3d direction = Eigen::Vector3d::Zero();
      field.direction(between, direction);
      out.insert(out.end(), {field.value(x), field.value(between), direction.x(), direction.y(), direction.z()});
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
