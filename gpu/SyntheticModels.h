#pragma once
// Models built in code rather than by the generation stages: boxes of voxels for the tests and the
// skin block of the paper's Figure 2 for the benchmark and the GPU check.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::solver {

/// Shear and bulk modulus from Young's modulus (MPa) and Poisson's ratio.
struct Moduli {
  double mu = 0, kappa = 0;
};
Moduli moduliFromYoung(double youngsModulus, double poissonRatio);

struct BoxModelOptions {
  std::array<std::int32_t, 3> voxels{4, 4, 4};
  std::array<double, 3> voxelSize{1, 1, 1};      ///< mm
  std::array<double, 3> origin{0, 0, 0};         ///< mm
  double mu = 0.1, kappa = 1.0, density = 1e-3;  ///< MPa, MPa, g/mm³
};

/// A full box of voxels, all nodes free, no muscles. Elements and nodes are numbered in the
/// documented storage order (tileOrderKey), like the assemble stage's output.
SolverModel makeBoxModel(const BoxModelOptions& options);

/// Index of the node at grid position ijk of a model, or −1.
std::int32_t findNode(const SolverModel& model, std::int32_t i, std::int32_t j, std::int32_t k);

/// Samples `distance(x, y, z)` (mm) into a sparse field (SlidingSurfaceField): sample (i, j, k) at
/// origin + (i, j, k) ∘ spacing, over the bricks that cover at least `counts` samples from (0, 0, 0)
/// (so up to 7 more per axis), keeping only the bricks with some sample within `band` of the surface;
/// samples outside them read `band` (every brick kept, background 0, when `band` is infinite).
SlidingSurfaceField sampleDistanceField(const std::string& name, const std::array<double, 3>& origin,
                                        const std::array<double, 3>& spacing, const std::array<std::int32_t, 3>& counts,
                                        const std::function<double(double, double, double)>& distance,
                                        double band = std::numeric_limits<double>::infinity());

/// The skin block: `voxels` (default 120 x 120 x 9 = 129,600) voxels of `voxelSize` mm in three layers
/// from the bottom (muscle, hypodermis, dermis; paper Table 1, ν = 0.49), one muscle "muscle" filling
/// the bottom layer with fibres along x, bottom nodes sliding on the plane z = 0 (the skull), the nodes
/// of the two x-end faces rigid (fixed), and the top face bound as visual surface "skin".
SolverModel makeSkinBlockModel(const std::array<std::int32_t, 3>& voxels = {120, 120, 9}, double voxelSize = 0.5);

/// The scenario text of the skin block's muscle contraction: activation ramped 0 → 1 over `rampTime`
/// ms and held, damping, gravity, frames every `frameInterval` ms for `duration` ms.
std::string skinBlockScenarioJson(double duration, double rampTime, double frameInterval);

}  // namespace hexflesh::solver
