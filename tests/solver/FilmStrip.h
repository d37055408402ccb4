#pragma once
// The film-on-substrate strip of FilmBucklingTest.cpp (the analytic wrinkling of a thin stiff film on a
// soft half-space), shared with the SIMD path tests.
#include <cmath>
#include <cstdint>

#include "SolverTestSupport.h"

namespace hexflesh::solver::testing::film {

constexpr double kVoxel = 0.5, kLength = 40.0, kDepth = 10.0;                  // mm
constexpr double kFilmYoung = 2.0, kSubstrateYoung = 0.0814, kPoisson = 0.49;  // the forehead's outer layer and dermis

inline double criticalStrain() { return 0.25 * std::pow(3.0 * kSubstrateYoung / kFilmYoung, 2.0 / 3.0); }
inline double wrinkleWavelength() { return 2.0 * M_PI * kVoxel * std::cbrt(kFilmYoung / (3.0 * kSubstrateYoung)); }

/// The strip: kLength along x, two voxels along y, the substrate and one top layer of film along z.
/// Every node keeps its y (it slides on the field d = y) but the top ones, which are free and carry the
/// imperfection: ±1e-4 N up or down in a fixed pseudo-random pattern. The bottom is fixed, the two
/// x-end faces are rigid groups "left" and "right" that the scenario moves towards each other.
inline SolverModel filmStrip() {
  const std::int32_t nx = std::int32_t(kLength / kVoxel), nz = std::int32_t(kDepth / kVoxel) + 1;
  BoxModelOptions options;
  options.voxels = {nx, 2, nz};
  options.voxelSize = {kVoxel, kVoxel, kVoxel};
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  const Moduli film = moduliFromYoung(kFilmYoung, kPoisson), substrate = moduliFromYoung(kSubstrateYoung, kPoisson);
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const bool top = model.elementIjk[e][2] == nz - 1;
    model.mu[e] = top ? film.mu : substrate.mu;
    model.kappa[e] = top ? film.kappa : substrate.kappa;
  }
  model.slidingSurfaces.push_back(sampleDistanceField("plane", {-1, -1, -1}, {kLength / 2 + 1, 0.5, kDepth / 2 + 1},
                                                      {3, 5, 3}, [](double, double y, double) { return y; }));
  model.rigidGroupNames = {"left", "right"};
  model.loadGroupNames = {"up", "down"};
  std::uint32_t pattern = 12345;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    if (ijk[0] == 0 || ijk[0] == nx || ijk[2] == 0) {
      model.nodeKind[n] = NodeKindCode::Rigid;
      model.rigidGroup[n] = ijk[0] == 0 ? 0 : ijk[0] == nx ? 1 : -1;
    } else if (ijk[2] == nz) {
      pattern = pattern * 1103515245u + 12345u;
      model.loadGroup[n] = (pattern >> 16) & 1;
    } else {
      model.nodeKind[n] = NodeKindCode::Sliding;
      model.slidingSurface[n] = 0;
      model.slidingDistance[n] = model.nodePosition(n)[1];
    }
  }
  validateModel(model, "film strip");
  return model;
}

/// Compresses the strip by `strain` over 10 ms (the x-end groups move towards each other), with the
/// top nodes' imperfection loads.
inline Scenario filmCompression(double strain) {
  Scenario scenario;
  scenario.damping = 0.5;
  const double shift = 0.5 * strain * kLength;
  scenario.prescribed["left"] = PiecewiseLinearCurve{{0.0, 10.0}, {{0, 0, 0}, {shift, 0, 0}}};
  scenario.prescribed["right"] = PiecewiseLinearCurve{{0.0, 10.0}, {{0, 0, 0}, {-shift, 0, 0}}};
  scenario.loads["up"] = PiecewiseLinearCurve{{0.0}, {{0, 0, 1e-4}}};
  scenario.loads["down"] = PiecewiseLinearCurve{{0.0}, {{0, 0, -1e-4}}};
  return scenario;
}

}  // namespace hexflesh::solver::testing::film
