// The nearest element by centre distance against a brute-force search over every element centre, on
// cuboid voxels, a model with holes and a gap between two parts, points on lattice corners, edges and
// faces (exact ties) and points far outside.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "hexflesh/bind/NearestElement.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// The documented answer, by testing every element: the smallest Σ_a (c_a − p_a)², ties to the lowest id.
std::int32_t bruteForceNearest(const GridFrame& frame, const std::vector<std::array<std::int32_t, 3>>& index,
                               const Eigen::Vector3d& p) {
  std::int32_t best = -1;
  double bestD2 = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < index.size(); ++e) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = frame.origin[a] + (index[e][a] + 0.5) * frame.voxelSize[a] - p[a];
      d2 += d * d;
    }
    if (d2 < bestD2) {  // ids ascend, so the first of equal distances is the lowest id
      bestD2 = d2;
      best = std::int32_t(e);
    }
  }
  return best;
}

/// Two slabs of elements with spherical holes and a gap between them, in a 37 × 29 × 26 grid of
/// cuboid voxels (dyadic sizes, so that equal distances are computed equal); ids in shuffled order,
/// so that the lowest id of a tie is not the first voxel in any scan order.
struct HoleyModel {
  GridFrame frame;
  std::vector<std::array<std::int32_t, 3>> index;
  std::vector<std::int32_t> flat() const {
    std::vector<std::int32_t> rows;
    for (const auto& v : index) rows.insert(rows.end(), v.begin(), v.end());
    return rows;
  }
  HoleyModel() {
    frame.origin = {-3.0, 1.5, 0.25};
    frame.voxelSize = {0.5, 0.75, 0.25};
    frame.voxels = {37, 29, 26};
    for (std::int32_t i = 2; i < 35; ++i)
      for (std::int32_t j = 0; j < 29; ++j)
        for (std::int32_t k = 0; k < 26; ++k) {
          if (k >= 11 && k < 15) continue;  // the gap between the slabs
          const Eigen::Vector3d c((i + 0.5) * 0.5, (j + 0.5) * 0.75, (k + 0.5) * 0.25);
          if ((c - Eigen::Vector3d(6, 9, 1.5)).norm() < 3.2 || (c - Eigen::Vector3d(12, 15, 5)).norm() < 2.5 ||
              (c - Eigen::Vector3d(3, 20, 4)).norm() < 1.1)
            continue;
          if ((i * 7 + j * 3 + k * 5) % 23 == 0) continue;  // scattered single-voxel holes
          index.push_back({i, j, k});
        }
    std::mt19937 random(7);
    std::shuffle(index.begin(), index.end(), random);
  }
};

TEST(NearestElement, EqualsBruteForceInHolesInGapsAndFarOutside) {
  const HoleyModel model;
  const NearestElement nearest(model.frame, model.flat());
  std::mt19937 random(11);
  std::vector<Eigen::Vector3d> points;
  // Uniform over the grid and a margin of a few voxels.
  std::uniform_real_distribution<double> x(-6, 18), y(-1, 25), z(-2, 9);
  for (int n = 0; n < 3000; ++n) points.emplace_back(x(random), y(random), z(random));
  // Lattice points: voxel corners, edge midpoints and face centres, where several centres tie.
  std::uniform_int_distribution<int> i(-4, 40), j(-4, 32), k(-4, 29), half(0, 1);
  for (int n = 0; n < 3000; ++n)
    points.emplace_back(model.frame.origin[0] + (i(random) + 0.5 * half(random)) * 0.5,
                        model.frame.origin[1] + (j(random) + 0.5 * half(random)) * 0.75,
                        model.frame.origin[2] + (k(random) + 0.5 * half(random)) * 0.25);
  // Far outside, in every direction, up to 500 mm away.
  std::normal_distribution<double> direction(0, 1);
  std::uniform_real_distribution<double> distance(20, 500);
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d d = Eigen::Vector3d(direction(random), direction(random), direction(random)).normalized();
    points.push_back(Eigen::Vector3d(6, 11, 3) + distance(random) * d);
  }
  // Along an axis through the middle of the gap, where whole planes of centres tie.
  for (int n = -40; n < 80; ++n) points.emplace_back(n * 0.25, 10.5 + 0.375, 0.25 + 13 * 0.25);
  int ties = 0;
  for (const auto& p : points) {
    const std::int32_t expected = bruteForceNearest(model.frame, model.index, p);
    const NearestElement::Found found = nearest.find(p);
    ASSERT_EQ(found.element, expected) << "point " << p.transpose();
    ASSERT_EQ(found.voxel, model.index[std::size_t(expected)]);
    // Count the queries whose best distance more than one element shares.
    double best = std::numeric_limits<double>::infinity();
    int sharing = 0;
    for (const auto& v : model.index) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = model.frame.origin[a] + (v[a] + 0.5) * model.frame.voxelSize[a] - p[a];
        d2 += d * d;
      }
      if (d2 < best)
        best = d2, sharing = 1;
      else if (d2 == best)
        ++sharing;
    }
    ties += sharing > 1;
  }
  EXPECT_GT(ties, 1000) << "the lattice points should exercise the tie rule";
}

TEST(NearestElement, APointInsideAnElementFindsThatElement) {
  const HoleyModel model;
  const NearestElement nearest(model.frame, model.flat());
  for (std::size_t e = 0; e < model.index.size(); e += 97) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a)
      p[a] = model.frame.origin[a] + (model.index[e][a] + 0.3 + 0.1 * a) * model.frame.voxelSize[a];
    EXPECT_EQ(nearest.find(p).element, std::int32_t(e));
  }
}

TEST(NearestElement, OneElementIsFoundFromAnywhere) {
  GridFrame frame;
  frame.voxels = {100, 90, 80};
  frame.voxelSize = {1, 2, 0.5};
  const NearestElement nearest(frame, {99, 0, 40});
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(-1e4, 3e4, -2e4), Eigen::Vector3d(50, 90, 20), Eigen::Vector3d(1e6, 0, 0)})
    EXPECT_EQ(nearest.find(p).element, 0);
  EXPECT_EQ(NearestElement(frame, {}).find(Eigen::Vector3d(1, 2, 3)).element, -1);
}

TEST(NearestElement, RefusesElementsOutsideTheGridSharingAVoxelOrNotInRows) {
  GridFrame frame;
  frame.voxels = {10, 10, 10};
  try {
    NearestElement(frame, {1, 2, 3, 10, 0, 0});
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("element 1 at voxel (10, 0, 0) lies outside the grid"), std::string::npos)
        << error.what();
  }
  try {
    NearestElement(frame, {1, 2, 3, 4, 4, 4, 1, 2, 3});
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("elements 0 and 2 share voxel (1, 2, 3)"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(NearestElement(frame, {1, 2, 3, 4}), Error);
}

}  // namespace
}  // namespace hexflesh
