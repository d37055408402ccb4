#pragma once
// Precomputation, done once per run: the one element shape every voxel shares, lumped masses, the
// node→element map for the race-free force gather, node constraint codes, and the critical time step.
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/solver/SolverArrays.h"
#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::solver {

/// ∇N at the centre, volume and hourglass vectors of an axis-aligned voxel of `voxelSize` (mm).
ElementShape computeElementShape(const std::array<double, 3>& voxelSize);

/// L_e = 1 / sqrt(Σ_i 1/h_i²): the length that, divided by the dilatational wave speed, gives the stable
/// step 2/ω_max of the one-point hexahedron (ω_max = 2 c sqrt(Σ_i 1/h_i²); h/√3 for a cube of side h).
double characteristicLength(const std::array<double, 3>& voxelSize);

/// Dilatational wave speed sqrt((λ + 2μ)/ρ) = sqrt((κ + 4μ/3)/ρ), mm/ms.
double dilatationalWaveSpeed(double mu, double kappa, double density);

struct TimeStepEstimate {
  double criticalStep = 0;            ///< min over elements of L_e / c_e, lowered for the anchors' springs, ms
  std::int32_t stiffestElement = -1;  ///< the element that sets it
  double waveSpeed = 0;               ///< its dilatational wave speed, mm/ms
  double largestAnchorRate = 0;       ///< max over anchored nodes of k/m, 1/ms² (0 without anchors)
};
/// The elements' step Δt_e = min L_e / c_e, and with elastic anchors Δt_e / sqrt(1 + r Δt_e²/4), r the
/// largest k/m of an anchored node: the springs add a positive semi-definite K_s to K, so the largest
/// ω² of M⁻¹(K + K_s) is at most (2/Δt_e)² + r (Weyl), and Δt = 2/ω stays stable.
/// `densityFactor` (E values, or empty for none) scales each element's density (mass scaling).
TimeStepEstimate estimateCriticalTimeStep(const SolverModel& model, const std::vector<double>& densityFactor = {});
/// estimateCriticalTimeStep's last step, for a model estimated in parts (a model joined from chunks):
/// the critical step of the elements' step Δt_e (the parts' smallest) and the anchors' largest k/m r
/// (the parts' largest; 0 without anchors), Δt_e / sqrt(1 + r Δt_e²/4).
double anchoredCriticalStep(double elementStep, double largestAnchorRate);
/// Each node's lumped mass, g: an eighth of each element around it (density × volume, times its
/// `densityFactor` if given), summed in element order.
std::vector<double> lumpedNodeMasses(const SolverModel& model, const std::vector<double>& densityFactor = {});

/// Density factors ≥ 1 that make every element's critical step at least timeStep / safetyFactor.
std::vector<double> massScalingFactors(const SolverModel& model, double timeStep, double safetyFactor);

/// The model in the solver's own arrays (host memory), ready for a backend to copy or point into.
struct SolverData {
  std::int32_t elementCount = 0, nodeCount = 0;
  ElementShape shape;
  std::vector<std::int32_t> elementNodes;  ///< E x 8
  std::vector<float> elementMu, elementKappa;
  std::vector<std::int32_t> fibreOffsets;  ///< E + 1
  std::vector<Vec4> fibreDirectionWeight;
  std::vector<std::int32_t> fibreMuscle;
  std::vector<std::int32_t> nodeSlotOffsets;  ///< N + 1
  std::vector<std::int32_t> nodeSlots;
  std::vector<double> nodeMass;  ///< g
  std::vector<float> nodeInverseMass;
  std::vector<std::int32_t> nodeConstraint;
  std::vector<float>
      elasticAnchorRate;               ///< N k/m of each node's elastic anchor (0: none), 1/ms²; empty without anchors
  std::vector<Vec4> slidingReference;  ///< offset of the reference position in its anchor cell, target distance
  std::vector<SlidingAnchor> slidingAnchor;
  std::vector<std::int32_t> slidingNodes;  ///< node id of each sliding record
  /// per sliding surface: its view with the pointers left null, and the brick table and samples
  /// that a backend copies and points the view at
  std::vector<DistanceFieldView> surfaceFrames;
  std::vector<std::vector<std::int32_t>> surfaceBrickTables;
  std::vector<std::vector<float>> surfaceValues;
};

/// Builds the solver arrays. `densityFactor` as for estimateCriticalTimeStep. Throws Error if the
/// model exceeds the step-load limits (muscles, rigid groups, load groups, sliding surfaces).
SolverData buildSolverData(const SolverModel& model, const std::vector<double>& densityFactor = {});

}  // namespace hexflesh::solver
