// A stiff film one element thick on a soft substrate, compressed in plane strain, against the analytic
// wrinkling of a thin film on a half-space (Allen 1969; Chen & Hutchinson 2004): it stays flat below
// the critical strain ε_c = ¼ (3 E_s / E_f)^(2/3) and wrinkles above it with wavelength
// λ = 2π h (E_f / (3 E_s))^(1/3). This is what the forehead's furrows rest on (the paper's stratum
// corneum blended into the outer layer of elements), and what an over-stiff hourglass control prevents:
// the bending of a layer one element thick is resisted only by the hourglass forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "FilmStrip.h"
#include "SolverTestSupport.h"

namespace hexflesh::solver {
namespace {

using namespace testing::film;

struct Wrinkles {
  double rms = 0;      ///< of the top's height over the middle 60% after removing a parabola, mm
  int crests = 0;      ///< local maxima standing at least 0.02 mm above the lower of their two sides
  double spacing = 0;  ///< mean distance between successive crests, mm (0 with fewer than two)
};

/// Compresses the strip by `strain` over 10 ms, holds it for 10 ms and measures the top surface.
Wrinkles compress(BackendKind backend, double strain) {
  const SolverModel model = filmStrip();
  Solver solver(model, filmCompression(strain), backend);
  solver.advance(static_cast<std::int64_t>(20.0 / solver.timeStep()));
  const auto u = solver.displacements();

  std::vector<double> x, w;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    const double X = model.nodePosition(n)[0];
    if (ijk[2] == model.frame.voxels[2] && ijk[1] == 0 && X >= 0.2 * kLength && X <= 0.8 * kLength) {
      x.push_back(X);
      w.push_back(u[n][2]);
    }
  }
  // Sort by x (storage order is the assemble stage's tile order, not x).
  std::vector<std::size_t> order(x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> xs, r;
  for (std::size_t i : order) xs.push_back(x[i]), r.push_back(w[i]);
  // Least-squares parabola (the compression's smooth bulge between the clamped ends), removed.
  double A[3][4] = {};
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double t = (xs[i] - kLength / 2) / kLength, p[3] = {1, t, t * t};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) A[a][b] += p[a] * p[b];
      A[a][3] += p[a] * r[i];
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      const double f = A[b][a] / A[a][a];
      for (int c = a; c < 4; ++c) A[b][c] -= f * A[a][c];
    }
  double coefficient[3];
  for (int a = 2; a >= 0; --a) {
    coefficient[a] = A[a][3];
    for (int b = a + 1; b < 3; ++b) coefficient[a] -= A[a][b] * coefficient[b];
    coefficient[a] /= A[a][a];
  }
  Wrinkles result;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double t = (xs[i] - kLength / 2) / kLength;
    r[i] -= coefficient[0] + coefficient[1] * t + coefficient[2] * t * t;
    result.rms += r[i] * r[i];
  }
  result.rms = std::sqrt(result.rms / double(xs.size()));
  std::vector<double> crestAt;
  for (std::size_t i = 1; i + 1 < r.size(); ++i) {
    if (!(r[i] > r[i - 1] && r[i] >= r[i + 1])) continue;
    const double left = *std::min_element(r.begin(), r.begin() + i),
                 right = *std::min_element(r.begin() + i + 1, r.end());
    if (r[i] - std::max(left, right) >= 0.02) crestAt.push_back(xs[i]);
  }
  result.crests = int(crestAt.size());
  if (crestAt.size() > 1) result.spacing = (crestAt.back() - crestAt.front()) / double(crestAt.size() - 1);
  return result;
}

class FilmOnSubstrate : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override { HEXFLESH_SKIP_WITHOUT_DEVICE(GetParam()); }
};

TEST_P(FilmOnSubstrate, StaysFlatBelowTheCriticalStrainAndWrinklesAboveItAtTheAnalyticWavelength) {
  // ε_c = 6.15%, λ = 6.33 mm for these moduli and a 0.5 mm film. The film's bending stiffness is the
  // hourglass coefficient's, and ε_c grows with it as coefficient^(2/3), λ as coefficient^(1/3): at 0.9
  // and 1.3 ε_c and ±12% on λ, a coefficient of 0.5 wrinkles below ε_c (3 crests) and one of 1.5 stays
  // flat above it (0.02 mm rms, 1 crest); even 0.8 and 1.2 fail (2 crests each). The calibrated one: 0.007 mm rms and
  // no crest at 0.9 ε_c; 0.10 mm rms and 4 crests 6.83 mm apart (+7.9%) at 1.3 ε_c, near the onset (1.1–1.3 ε_c for
  // this strip, docs/solver.md), where the amplitude is still growing as sqrt(ε / ε_onset − 1).
  const Wrinkles below = compress(GetParam(), 0.9 * criticalStrain());
  EXPECT_LT(below.rms, 0.02) << "flat below the critical strain";
  EXPECT_EQ(below.crests, 0) << "rms " << below.rms << " mm";
  const Wrinkles above = compress(GetParam(), 1.3 * criticalStrain());
  EXPECT_GT(above.rms, 0.05) << "wrinkled above it";
  EXPECT_GE(above.crests, 3) << "spacing " << above.spacing << " mm, rms " << above.rms << " mm";
  EXPECT_NEAR(above.spacing, wrinkleWavelength(), 0.12 * wrinkleWavelength())
      << above.crests << " crests, rms " << above.rms << " mm";
}

INSTANTIATE_TEST_SUITE_P(Backends, FilmOnSubstrate, ::testing::ValuesIn(testing::testedBackends()),
                         testing::backendName);

}  // namespace
}  // namespace hexflesh::solver
