#pragma once
// The one place that points the step kernels' SolverArrays at a backend's copies of the model and of
// the step's state, for the TBB backend (host vectors) and the CUDA backend (device buffers) alike.
#include <cstddef>
#include <cstdint>

#include "hexflesh/solver/SolverArrays.h"
#include "hexflesh/solver/SolverData.h"

namespace hexflesh::solver {

/// The arrays a backend owns for the steps besides the model: the per-corner forces, the state and the
/// frame diagnostics. `Array` is std::vector on the CPU, a device buffer on the GPU; each has data().
template <template <typename> class Array>
struct StepStorage {
  Array<Vec4> cornerForces;                              ///< 8 × E, slot c · E + e
  Array<float> strainEnergy, hourglassEnergy, vonMises;  ///< E
  Array<float> kineticEnergy;                            ///< N
  Array<Vec4> internalForce;                             ///< N
  Array<Vec4> frameDisplacement;                         ///< N, u_n of the frame step
  Array<Vec4> displacement, increment;                   ///< N, u_n and d_n
};

/// SolverArrays over one backend's copies.
/// @param[in] data           the model: counts, element shape and the sliding surfaces' frames
/// @param[in] model          the model's arrays under SolverData's names (SolverData itself on the CPU)
/// @param[in] surfaceTables  #surfaces brick tables, one per data.surfaceFrames entry
/// @param[in] surfaceValues  #surfaces arrays of distance values, one per data.surfaceFrames entry
/// @param[in] state          the backend's StepStorage
/// @param[in] blowupNode     where the kernels record the lowest blown-up node
template <typename Model, typename SurfaceTables, typename SurfaceValues, typename State>
SolverArrays bindSolverArrays(const SolverData& data, const Model& model, const SurfaceTables& surfaceTables,
                              const SurfaceValues& surfaceValues, State& state, std::int32_t* blowupNode) {
  SolverArrays a;
  a.elementCount = data.elementCount;
  a.nodeCount = data.nodeCount;
  a.shape = data.shape;
  a.elementNodes = model.elementNodes.data();
  a.elementMu = model.elementMu.data();
  a.elementKappa = model.elementKappa.data();
  a.fibreOffsets = model.fibreOffsets.data();
  a.fibreDirectionWeight = model.fibreDirectionWeight.data();
  a.fibreMuscle = model.fibreMuscle.data();
  a.nodeSlotOffsets = model.nodeSlotOffsets.data();
  a.nodeSlots = model.nodeSlots.data();
  a.nodeInverseMass = model.nodeInverseMass.data();
  a.nodeConstraint = model.nodeConstraint.data();
  a.elasticAnchorRate = model.elasticAnchorRate.data();
  a.slidingReference = model.slidingReference.data();
  a.slidingAnchor = model.slidingAnchor.data();
  for (std::size_t s = 0; s < data.surfaceFrames.size(); ++s) {
    a.surfaces[s] = data.surfaceFrames[s];
    a.surfaces[s].brickTable = surfaceTables[s].data();
    a.surfaces[s].values = surfaceValues[s].data();
  }
  a.cornerForces = state.cornerForces.data();
  a.elementStrainEnergy = state.strainEnergy.data();
  a.elementHourglassEnergy = state.hourglassEnergy.data();
  a.elementVonMises = state.vonMises.data();
  a.nodeKineticEnergy = state.kineticEnergy.data();
  a.nodeInternalForce = state.internalForce.data();
  a.frameDisplacement = state.frameDisplacement.data();
  a.displacement = state.displacement.data();
  a.increment = state.increment.data();
  a.blowupNode = blowupNode;
  return a;
}

}  // namespace hexflesh::solver
