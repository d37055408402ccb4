// The CUDA backend: one thread per element (pass 1) and one per node (pass 2), each calling the same
// HEXFLESH_HOST_DEVICE functions as the TBB backend. The model's arrays are copied to the device once;
// a step passes its loads by value as a kernel parameter, so steps need no host-to-device copies and
// launch back to back without waiting. A frame's diagnostics go to page-locked host memory on a copy
// stream of their own, so the steps after it run while they travel.
#include <cuda_runtime.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <climits>
#include <condition_variable>
#include <mutex>
#include <string>
#include <utility>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/BindSolverArrays.h"
#include "hexflesh/solver/StepKernels.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

void check(cudaError_t status, const char* call, const char* file, int line) {
  if (status != cudaSuccess)
    throw Error(std::string("CUDA: ") + call + " failed at " + file + ":" + std::to_string(line) + ": " +
                cudaGetErrorString(status));
}
#define HEXFLESH_CUDA_CHECK(call) check((call), #call, __FILE__, __LINE__)

/// Checks the launch, and in debug builds waits for the kernel so an error names the kernel that made it.
void checkLaunch(const char* kernel) {
  check(cudaGetLastError(), kernel, __FILE__, __LINE__);
#if !defined(NDEBUG)
  check(cudaDeviceSynchronize(), kernel, __FILE__, __LINE__);
#endif
}

template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(std::size_t count) { allocate(count); }
  explicit DeviceBuffer(const std::vector<T>& host) {
    allocate(host.size());
    if (!host.empty())
      HEXFLESH_CUDA_CHECK(cudaMemcpy(data_, host.data(), host.size() * sizeof(T), cudaMemcpyHostToDevice));
  }
  ~DeviceBuffer() {
    if (data_) cudaFree(data_);
  }
  DeviceBuffer(DeviceBuffer&& other) noexcept : data_(std::exchange(other.data_, nullptr)), count_(other.count_) {}
  DeviceBuffer& operator=(DeviceBuffer&& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(count_, other.count_);
    return *this;
  }
  T* data() const { return data_; }
  std::size_t size() const { return count_; }
  void upload(const std::vector<T>& host) {
    HEXFLESH_CUDA_CHECK(cudaMemcpy(data_, host.data(), host.size() * sizeof(T), cudaMemcpyHostToDevice));
  }
  void download(std::vector<T>& host) const {
    host.resize(count_);
    if (count_) HEXFLESH_CUDA_CHECK(cudaMemcpy(host.data(), data_, count_ * sizeof(T), cudaMemcpyDeviceToHost));
  }

 private:
  void allocate(std::size_t count) {
    count_ = count;
    // Never a zero-byte allocation: kernels may form (but not read) pointers into empty tables.
    HEXFLESH_CUDA_CHECK(cudaMalloc(reinterpret_cast<void**>(&data_), std::max<std::size_t>(count, 1) * sizeof(T)));
  }
  T* data_ = nullptr;
  std::size_t count_ = 0;
};

/// Page-locked host memory for `count` values of T, the target of asynchronous copies.
template <typename T>
class PinnedBuffer {
 public:
  explicit PinnedBuffer(std::size_t count) : count_(count) {
    HEXFLESH_CUDA_CHECK(cudaMallocHost(reinterpret_cast<void**>(&data_), std::max<std::size_t>(count, 1) * sizeof(T)));
  }
  ~PinnedBuffer() { cudaFreeHost(data_); }
  PinnedBuffer(const PinnedBuffer&) = delete;
  PinnedBuffer& operator=(const PinnedBuffer&) = delete;
  /// Queues the copy of `device` (count_ values) into this buffer on `stream`.
  void copyFrom(const DeviceBuffer<T>& device, cudaStream_t stream) {
    if (count_)
      HEXFLESH_CUDA_CHECK(cudaMemcpyAsync(data_, device.data(), count_ * sizeof(T), cudaMemcpyDeviceToHost, stream));
  }
  void copyTo(std::vector<T>& host) const { host.assign(data_, data_ + count_); }

 private:
  T* data_ = nullptr;
  std::size_t count_;
};

/// One frame's diagnostics in page-locked memory, and the event that marks their copy done.
struct PinnedDiagnostics {
  PinnedDiagnostics(std::size_t elements, std::size_t nodes)
      : strainEnergy(elements),
        hourglassEnergy(elements),
        vonMises(elements),
        kineticEnergy(nodes),
        internalForce(nodes),
        displacement(nodes) {
    HEXFLESH_CUDA_CHECK(cudaEventCreateWithFlags(&copied, cudaEventDisableTiming));
  }
  ~PinnedDiagnostics() { cudaEventDestroy(copied); }
  PinnedBuffer<float> strainEnergy, hourglassEnergy, vonMises, kineticEnergy;
  PinnedBuffer<Vec4> internalForce, displacement;
  cudaEvent_t copied = nullptr;
  bool inUse = false;
};

/// The model's arrays on the device, under SolverData's names (bindSolverArrays reads them by name).
struct DeviceModel {
  explicit DeviceModel(const SolverData& data)
      : elementNodes(data.elementNodes),
        elementMu(data.elementMu),
        elementKappa(data.elementKappa),
        fibreOffsets(data.fibreOffsets),
        fibreDirectionWeight(data.fibreDirectionWeight),
        fibreMuscle(data.fibreMuscle),
        nodeSlotOffsets(data.nodeSlotOffsets),
        nodeSlots(data.nodeSlots),
        nodeInverseMass(data.nodeInverseMass),
        nodeConstraint(data.nodeConstraint),
        elasticAnchorRate(data.elasticAnchorRate),
        slidingReference(data.slidingReference),
        slidingAnchor(data.slidingAnchor) {}
  DeviceBuffer<std::int32_t> elementNodes;
  DeviceBuffer<float> elementMu, elementKappa;
  DeviceBuffer<std::int32_t> fibreOffsets;
  DeviceBuffer<Vec4> fibreDirectionWeight;
  DeviceBuffer<std::int32_t> fibreMuscle, nodeSlotOffsets, nodeSlots;
  DeviceBuffer<float> nodeInverseMass;
  DeviceBuffer<std::int32_t> nodeConstraint;
  DeviceBuffer<float> elasticAnchorRate;
  DeviceBuffer<Vec4> slidingReference;
  DeviceBuffer<SlidingAnchor> slidingAnchor;
};

constexpr int kElementBlock = 128;
constexpr int kNodeBlock = 256;

__global__ void __launch_bounds__(kElementBlock) elementKernel(const SolverArrays a, const StepLoads loads) {
  const std::int32_t e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e < a.elementCount) elementPass(a, loads, e);
}

__global__ void __launch_bounds__(kNodeBlock) nodeKernel(const SolverArrays a, const StepLoads loads) {
  const std::int32_t n = blockIdx.x * blockDim.x + threadIdx.x;
  if (n < a.nodeCount) nodePass(a, loads, n);
}

/// Free and total device memory, bytes.
std::pair<std::size_t, std::size_t> deviceMemoryInfo() {
  std::size_t free = 0, total = 0;
  HEXFLESH_CUDA_CHECK(cudaMemGetInfo(&free, &total));
  return {free, total};
}

class CudaBackend final : public Backend {
 public:
  explicit CudaBackend(const SolverData& data)
      : freeBeforeArrays_(deviceMemoryInfo().first),
        model_(data),
        state_{DeviceBuffer<Vec4>(std::size_t(data.elementCount) * kCorners),
               DeviceBuffer<float>(std::size_t(data.elementCount)),
               DeviceBuffer<float>(std::size_t(data.elementCount)),
               DeviceBuffer<float>(std::size_t(data.elementCount)),
               DeviceBuffer<float>(std::size_t(data.nodeCount)),
               DeviceBuffer<Vec4>(std::size_t(data.nodeCount)),
               DeviceBuffer<Vec4>(std::size_t(data.nodeCount)),
               DeviceBuffer<Vec4>(std::size_t(data.nodeCount)),
               DeviceBuffer<Vec4>(std::size_t(data.nodeCount))},
        blowup_(std::vector<std::int32_t>{INT32_MAX}) {
    cudaDeviceProp properties{};
    int device = 0;
    HEXFLESH_CUDA_CHECK(cudaGetDevice(&device));
    HEXFLESH_CUDA_CHECK(cudaGetDeviceProperties(&properties, device));
    deviceName_ = properties.name;
    for (DeviceBuffer<Vec4>* buffer : {&state_.displacement, &state_.increment, &state_.frameDisplacement})
      HEXFLESH_CUDA_CHECK(cudaMemset(buffer->data(), 0, buffer->size() * sizeof(Vec4)));
    for (const auto& table : data.surfaceBrickTables) surfaceBrickTables_.emplace_back(table);
    for (const auto& values : data.surfaceValues) surfaceValues_.emplace_back(values);
    arrays_ = bindSolverArrays(data, model_, surfaceBrickTables_, surfaceValues_, state_, blowup_.data());
    const auto [free, total] = deviceMemoryInfo();
    memory_.arrays = freeBeforeArrays_ > free ? freeBeforeArrays_ - free : 0;
    memory_.inUse = total - free;
    memory_.total = total;
  }

  DeviceMemory deviceMemory() const override { return memory_; }

  std::string description() const override { return "cuda (" + deviceName_ + ")"; }

  void setState(const std::vector<Vec4>& displacement, const std::vector<Vec4>& increment) override {
    state_.displacement.upload(displacement);
    state_.increment.upload(increment);
  }

  void step(const StepLoads& loads) override {
    const SolverArrays& a = arrays_;
    const int elementBlocks = (a.elementCount + kElementBlock - 1) / kElementBlock;
    const int nodeBlocks = (a.nodeCount + kNodeBlock - 1) / kNodeBlock;
    // A diagnostic step overwrites the diagnostic arrays: the copies of the last frame must be done.
    if (loads.diagnostics && copiesQueued_) HEXFLESH_CUDA_CHECK(cudaStreamWaitEvent(0, copiesDone_, 0));
    elementKernel<<<elementBlocks, kElementBlock>>>(a, loads);
    checkLaunch("elementKernel");
    nodeKernel<<<nodeBlocks, kNodeBlock>>>(a, loads);
    checkLaunch("nodeKernel");
  }

  void getState(std::vector<Vec4>* displacement, std::vector<Vec4>* increment) override {
    if (displacement) state_.displacement.download(*displacement);
    if (increment) state_.increment.download(*increment);
  }

  std::unique_ptr<PendingDiagnostics> startDiagnostics() override {
    PinnedDiagnostics& slot = claimPinnedSlot();
    // The copies wait on the GPU for the diagnostic step just launched, not on the host.
    HEXFLESH_CUDA_CHECK(cudaEventRecord(stepped_, 0));
    HEXFLESH_CUDA_CHECK(cudaStreamWaitEvent(copyStream_, stepped_, 0));
    slot.strainEnergy.copyFrom(state_.strainEnergy, copyStream_);
    slot.hourglassEnergy.copyFrom(state_.hourglassEnergy, copyStream_);
    slot.vonMises.copyFrom(state_.vonMises, copyStream_);
    slot.kineticEnergy.copyFrom(state_.kineticEnergy, copyStream_);
    slot.internalForce.copyFrom(state_.internalForce, copyStream_);
    slot.displacement.copyFrom(state_.frameDisplacement, copyStream_);
    HEXFLESH_CUDA_CHECK(cudaEventRecord(slot.copied, copyStream_));
    HEXFLESH_CUDA_CHECK(cudaEventRecord(copiesDone_, copyStream_));
    copiesQueued_ = true;
    return std::make_unique<PendingCopy>(*this, slot);
  }

  std::int32_t blowupNode() override {
    std::vector<std::int32_t> value;
    blowup_.download(value);
    return value[0] == INT32_MAX ? -1 : value[0];
  }

  void synchronize() override { HEXFLESH_CUDA_CHECK(cudaDeviceSynchronize()); }

  ~CudaBackend() override {
    cudaStreamSynchronize(copyStream_);
    pinned_.clear();
    cudaEventDestroy(copiesDone_);
    cudaEventDestroy(stepped_);
    cudaStreamDestroy(copyStream_);
  }

 private:
  /// A frame's copy in flight: receive() waits for its event, then copies the values out of the
  /// page-locked slot and gives the slot back.
  class PendingCopy final : public PendingDiagnostics {
   public:
    PendingCopy(CudaBackend& backend, PinnedDiagnostics& slot) : backend_(backend), slot_(&slot) {}
    ~PendingCopy() override {
      if (slot_) backend_.releasePinnedSlot(*slot_);
    }
    void receive(DiagnosticArrays& out) override {
      HEXFLESH_CUDA_CHECK(cudaEventSynchronize(slot_->copied));
      // Side by side: the skin block's 7 MB took 1.5–2 ms on one core of the H200's host, a third of
      // the 4.9 ms in which the solver makes its next frame.
      tbb::parallel_invoke([&] { slot_->strainEnergy.copyTo(out.strainEnergy); },
                           [&] { slot_->hourglassEnergy.copyTo(out.hourglassEnergy); },
                           [&] { slot_->vonMises.copyTo(out.vonMises); },
                           [&] { slot_->kineticEnergy.copyTo(out.kineticEnergy); },
                           [&] { slot_->internalForce.copyTo(out.internalForce); },
                           [&] { slot_->displacement.copyTo(out.displacement); });
      backend_.releasePinnedSlot(*slot_);
      slot_ = nullptr;
    }

   private:
    CudaBackend& backend_;
    PinnedDiagnostics* slot_;
  };

  /// A free page-locked slot, allocated on first use; waits while kDiagnosticsInFlight are taken.
  PinnedDiagnostics& claimPinnedSlot() {
    std::unique_lock<std::mutex> lock(pinnedMutex_);
    if (pinned_.empty())
      for (std::size_t k = 0; k < kDiagnosticsInFlight; ++k)
        pinned_.push_back(std::make_unique<PinnedDiagnostics>(state_.strainEnergy.size(), state_.kineticEnergy.size()));
    PinnedDiagnostics* available = nullptr;
    pinnedReleased_.wait(lock, [&] {
      for (auto& slot : pinned_)
        if (!slot->inUse) return (available = slot.get()) != nullptr;
      return false;
    });
    available->inUse = true;
    return *available;
  }
  void releasePinnedSlot(PinnedDiagnostics& slot) {
    {
      std::lock_guard<std::mutex> lock(pinnedMutex_);
      slot.inUse = false;
    }
    pinnedReleased_.notify_all();
  }

  static cudaStream_t makeCopyStream() {
    cudaStream_t stream = nullptr;
    // Non-blocking: the legacy default stream, where the steps run, does not wait for it.
    HEXFLESH_CUDA_CHECK(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
    return stream;
  }
  static cudaEvent_t makeEvent() {
    cudaEvent_t event = nullptr;
    HEXFLESH_CUDA_CHECK(cudaEventCreateWithFlags(&event, cudaEventDisableTiming));
    return event;
  }

  std::size_t freeBeforeArrays_;  // first: measured before any member allocates
  DeviceMemory memory_;
  std::string deviceName_;
  DeviceModel model_;
  std::vector<DeviceBuffer<std::int32_t>> surfaceBrickTables_;
  std::vector<DeviceBuffer<float>> surfaceValues_;
  StepStorage<DeviceBuffer> state_;
  DeviceBuffer<std::int32_t> blowup_;
  SolverArrays arrays_;
  cudaStream_t copyStream_ = makeCopyStream();
  cudaEvent_t stepped_ = makeEvent();     ///< recorded after a diagnostic step, on the default stream
  cudaEvent_t copiesDone_ = makeEvent();  ///< recorded after the latest frame's copies, on the copy stream
  bool copiesQueued_ = false;
  std::mutex pinnedMutex_;
  std::condition_variable pinnedReleased_;
  std::vector<std::unique_ptr<PinnedDiagnostics>> pinned_;
};

}  // namespace

bool cudaBackendDeviceAvailable(std::string* name) {
  int count = 0;
  const cudaError_t status = cudaGetDeviceCount(&count);
  if (status != cudaSuccess || count == 0) {
    if (name) *name = status != cudaSuccess ? cudaGetErrorString(status) : "no devices";
    cudaGetLastError();  // clear the sticky error of a failed query
    return false;
  }
  cudaDeviceProp properties{};
  if (cudaGetDeviceProperties(&properties, 0) != cudaSuccess) return false;
  if (name) *name = properties.name;
  return true;
}

std::unique_ptr<Backend> makeCudaBackend(const SolverData& data) { return std::make_unique<CudaBackend>(data); }

}  // namespace hexflesh::solver
