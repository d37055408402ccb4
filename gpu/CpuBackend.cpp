// The TBB backend: elementPass and nodePass over blocked ranges. Every element writes only its own
// corner slots and every node only its own displacement, so the result does not depend on the thread
// count or the scheduling. Both passes run in SIMD batches (SimdPasses.h) on the widest instruction set
// the CPU has, or the one HEXFLESH_SIMD names; the state is bitwise the same on each.
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <fmt/core.h>
#include <algorithm>
#include <climits>
#include <utility>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/BindSolverArrays.h"
#include "hexflesh/solver/SimdPasses.h"
#include "hexflesh/solver/StepKernels.h"

namespace hexflesh::solver {
namespace {

struct CopiedDiagnostics final : PendingDiagnostics {
  DiagnosticArrays arrays;
  void receive(DiagnosticArrays& out) override { out = std::move(arrays); }
};

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(const SolverData& data)
      : data_(data),
        state_{std::vector<Vec4>(std::size_t(data.elementCount) * kCorners),
               std::vector<float>(std::size_t(data.elementCount)),
               std::vector<float>(std::size_t(data.elementCount)),
               std::vector<float>(std::size_t(data.elementCount)),
               std::vector<float>(std::size_t(data.nodeCount)),
               std::vector<Vec4>(std::size_t(data.nodeCount)),
               std::vector<Vec4>(std::size_t(data.nodeCount)),
               std::vector<Vec4>(std::size_t(data.nodeCount)),
               std::vector<Vec4>(std::size_t(data.nodeCount))},
        arrays_(bindSolverArrays(data_, data_, data_.surfaceBrickTables, data_.surfaceValues, state_, &blowupNode_)),
        simd_(simdPathFromEnvironment()),
        lanes_(simdLanes(simd_)) {}

  DeviceMemory deviceMemory() const override { return {}; }

  std::string description() const override {
    const std::size_t threads = cpuBackendThreads();
    return simd_ == SimdPath::Scalar ? fmt::format("cpu (TBB, {} threads)", threads)
                                     : fmt::format("cpu (TBB, {} threads, {})", threads, simdPathName(simd_));
  }

  void setState(const std::vector<Vec4>& displacement, const std::vector<Vec4>& increment) override {
    std::copy(displacement.begin(), displacement.end(), state_.displacement.begin());
    std::copy(increment.begin(), increment.end(), state_.increment.begin());
  }

  void step(const StepLoads& loads) override {
    const SolverArrays& a = arrays_;
    // Batches of lanes_ (one for the scalar passes and on diagnostic steps); a batch past the last
    // element or node is cut short and runs one at a time.
    const std::int32_t lanes = loads.diagnostics ? 1 : lanes_;
    inBatches(
        a.elementCount, lanes, kElementsPerTask,
        [&](std::int32_t first, std::int32_t batches) { simdElementPass(simd_, a, loads, first, batches); },
        [&](std::int32_t e) { elementPass(a, loads, e); });
    inBatches(
        a.nodeCount, lanes, kNodesPerTask,
        [&](std::int32_t first, std::int32_t batches) { simdNodePass(simd_, a, loads, first, batches); },
        [&](std::int32_t n) { nodePass(a, loads, n); });
  }

  void getState(std::vector<Vec4>* displacement, std::vector<Vec4>* increment) override {
    if (displacement) *displacement = state_.displacement;
    if (increment) *increment = state_.increment;
  }
  std::unique_ptr<PendingDiagnostics> startDiagnostics() override {
    // Host arrays: the copy is made now, since the next diagnostic step overwrites them.
    auto copy = std::make_unique<CopiedDiagnostics>();
    copy->arrays = {state_.strainEnergy,  state_.hourglassEnergy, state_.vonMises,
                    state_.kineticEnergy, state_.internalForce,   state_.frameDisplacement};
    return copy;
  }
  std::int32_t blowupNode() override { return blowupNode_ == INT32_MAX ? -1 : blowupNode_; }
  void synchronize() override {}

 private:
  template <typename T>
  using HostArray = std::vector<T>;

  static constexpr std::int32_t kElementsPerTask = 512, kNodesPerTask = 1024;

  /// Items [0, count) spread over the threads, in batches of `lanes`: whole batches go to `batched`
  /// (first item, batch count), the items of a last, partial batch, or all with one lane, to `single`.
  template <typename Batched, typename Single>
  static void inBatches(std::int32_t count, std::int32_t lanes, std::int32_t perTask, Batched batched, Single single) {
    const std::int32_t batches = (count + lanes - 1) / lanes;
    tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, batches, std::max(1, perTask / lanes)),
                      [&](const tbb::blocked_range<std::int32_t>& range) {
                        std::int32_t whole = range.end();
                        if (std::int64_t(whole) * lanes > count) --whole;
                        std::int32_t item = range.begin() * lanes;
                        if (lanes > 1 && whole > range.begin()) {
                          batched(item, whole - range.begin());
                          item = whole * lanes;
                        }
                        for (; item < std::min(range.end() * lanes, count); ++item) single(item);
                      });
  }

  const SolverData& data_;
  std::int32_t blowupNode_ = INT32_MAX;
  StepStorage<HostArray> state_;
  SolverArrays arrays_;
  SimdPath simd_;
  std::int32_t lanes_;
};

}  // namespace

std::size_t cpuBackendThreads() {
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::min<std::size_t>(limit, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
}

std::unique_ptr<Backend> makeCpuBackend(const SolverData& data) { return std::make_unique<CpuBackend>(data); }

}  // namespace hexflesh::solver
