#pragma once
#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "hexflesh/fibres/HarmonicFibreField.h"
#include "hexflesh/nurbs/NurbsInverse.h"
#include "hexflesh/sampling/VoxeliseVolumes.h"
#include "hexflesh/tables/FibresTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// A muscle as the fibres stage sees it: its volume and where its directions come from, its NURBS
/// volume ready for inversion or its harmonic field.
struct MuscleVolume : FibreMuscle {
  NurbsVolume nurbs;
  NurbsInverseLattice lattice;
  std::shared_ptr<const HarmonicFibreField> harmonic;  ///< set: the directions are this field's, not the NURBS's
};

/// Counters of one fibres computation, per muscle.
struct FibreStatistics {
  std::int64_t inversions = 0, converged = 0, outside = 0, notConverged = 0, newtonIterations = 0, coldStarts = 0,
               elementsWithoutDirection = 0, elementsFromBoundary = 0;
  std::int64_t rejected = 0;         ///< samples outside every span box: no Newton step (mayLieInNurbsVolume)
  int maxNewtonIterations = 0;       ///< most Newton steps one sample took (at most maxIterations × (1 + coldStarts))
};

/// Muscle weights and fibre directions per element (paper section 4.3, equations 2–5).
///
/// Walks the same sample lines as voxelisation; every sample of an element that a muscle owns gets the
/// direction of the muscle's harmonic field there, if it has one, or else is
/// mapped to the muscle's NURBS volume by Newton–Raphson (V⁻¹(x)), warm-started from the previous
/// sample on its line within the same tile along the rays (cold, from the nearest lattice point, at
/// each tile's first sample, so that chunks give the same bits), and its fibre direction
/// dV/d(along) / |dV/d(along)| is averaged per element with consistent signs. Thread count and
/// chunking do not change any bit.
/// @param[in] model    the voxelise stage's output for setup.box
/// @param[in] muscles  the muscles; their volume indices refer to model.volumeNames
/// @param[out] stats   per muscle, same order as `muscles`
/// @return per muscle, same order as `muscles`
std::vector<MuscleFibres> computeMuscleFibres(const RayScene& scene, const LevelRules& rules,
                                              const VoxeliseSetup& setup, const VoxelModel& model,
                                              const std::vector<MuscleVolume>& muscles,
                                              const NurbsInverseOptions& options, std::vector<FibreStatistics>* stats);

}  // namespace hexflesh
