// The TBB backend: elementPass and nodePass over blocked ranges. Every element writes only its own
// corner slots and every node only its own displacement, so the result does not depend on the thread
// count or the scheduling.
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <fmt/core.h>
#include <algorithm>
#include <climits>
#include <utility>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/StepKernels.h"

namespace hexflesh::solver {
namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(const SolverData& data) : data_(data) {
    arrays_.elementCount = data_.elementCount;
    arrays_.nodeCount = data_.nodeCount;
    arrays_.shape = data_.shape;
    arrays_.elementNodes = data_.elementNodes.data();
    arrays_.elementMu = data_.elementMu.data();
    arrays_.elementKappa = data_.elementKappa.data();
    arrays_.fibreOffsets = data_.fibreOffsets.data();
    arrays_.fibreDirectionWeight = data_.fibreDirectionWeight.data();
    arrays_.fibreMuscle = data_.fibreMuscle.data();
    arrays_.nodeSlotOffsets = data_.nodeSlotOffsets.data();
    arrays_.nodeSlots = data_.nodeSlots.data();
    arrays_.nodeInverseMass = data_.nodeInverseMass.data();
    arrays_.nodeConstraint = data_.nodeConstraint.data();
    arrays_.slidingReference = data_.slidingReference.data();
    arrays_.slidingAnchor = data_.slidingAnchor.data();
    for (std::size_t s = 0; s < data_.surfaceFrames.size(); ++s) {
      arrays_.surfaces[s] = data_.surfaceFrames[s];
      arrays_.surfaces[s].values = data_.surfaceValues[s].data();
    }
    const std::size_t E = data_.elementCount, N = data_.nodeCount;
    cornerForces_.resize(E * kCorners);
    displacement_.assign(N, Vec4{});
    increment_.assign(N, Vec4{});
    diagnostics_.strainEnergy.assign(E, 0);
    diagnostics_.hourglassEnergy.assign(E, 0);
    diagnostics_.vonMises.assign(E, 0);
    diagnostics_.kineticEnergy.assign(N, 0);
    diagnostics_.internalForce.assign(N, Vec4{});
    diagnostics_.displacement.assign(N, Vec4{});
    arrays_.cornerForces = cornerForces_.data();
    arrays_.elementStrainEnergy = diagnostics_.strainEnergy.data();
    arrays_.elementHourglassEnergy = diagnostics_.hourglassEnergy.data();
    arrays_.elementVonMises = diagnostics_.vonMises.data();
    arrays_.nodeKineticEnergy = diagnostics_.kineticEnergy.data();
    arrays_.nodeInternalForce = diagnostics_.internalForce.data();
    arrays_.frameDisplacement = diagnostics_.displacement.data();
    arrays_.displacement = displacement_.data();
    arrays_.increment = increment_.data();
    arrays_.blowupNode = &blowupNode_;
  }

  std::string description() const override {
    // A tbb::global_control limit (hexflesh-bench-simulate --threads) is below the arena's concurrency.
    const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    const auto threads =
        std::min<std::size_t>(limit, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
    return fmt::format("cpu (TBB, {} threads)", threads);
  }

  void setState(const std::vector<Vec4>& displacement, const std::vector<Vec4>& increment) override {
    std::copy(displacement.begin(), displacement.end(), displacement_.begin());
    std::copy(increment.begin(), increment.end(), increment_.begin());
  }

  void step(const StepLoads& loads) override {
    const SolverArrays& a = arrays_;
    tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, a.elementCount, 512),
                      [&](const tbb::blocked_range<std::int32_t>& range) {
                        for (std::int32_t e = range.begin(); e != range.end(); ++e) elementPass(a, loads, e);
                      });
    tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, a.nodeCount, 1024),
                      [&](const tbb::blocked_range<std::int32_t>& range) {
                        for (std::int32_t n = range.begin(); n != range.end(); ++n) nodePass(a, loads, n);
                      });
  }

  void getState(std::vector<Vec4>* displacement, std::vector<Vec4>* increment) override {
    if (displacement) *displacement = displacement_;
    if (increment) *increment = increment_;
  }
  void getDiagnostics(DiagnosticArrays& out) override { out = diagnostics_; }
  std::int32_t blowupNode() override { return blowupNode_ == INT32_MAX ? -1 : blowupNode_; }
  void synchronize() override {}

 private:
  const SolverData& data_;
  SolverArrays arrays_;
  std::vector<Vec4> cornerForces_;
  std::vector<Vec4> displacement_, increment_;
  DiagnosticArrays diagnostics_;
  std::int32_t blowupNode_ = INT32_MAX;
};

}  // namespace

std::unique_ptr<Backend> makeCpuBackend(const SolverData& data) { return std::make_unique<CpuBackend>(data); }

}  // namespace hexflesh::solver
