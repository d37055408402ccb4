// The CUDA backend: one thread per element (pass 1) and one per node (pass 2), each calling the same
// HEXFLESH_HOST_DEVICE functions as the TBB backend. The model's arrays are copied to the device once;
// a step passes its loads by value as a kernel parameter, so steps need no host-to-device copies and
// launch back to back without waiting.
#include <cuda_runtime.h>

#include <algorithm>
#include <climits>
#include <string>
#include <utility>

#include "hexflesh/solver/Backend.h"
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

class CudaBackend final : public Backend {
 public:
  explicit CudaBackend(const SolverData& data)
      : elementNodes_(data.elementNodes),
        elementMu_(data.elementMu),
        elementKappa_(data.elementKappa),
        fibreOffsets_(data.fibreOffsets),
        fibreDirectionWeight_(data.fibreDirectionWeight),
        fibreMuscle_(data.fibreMuscle),
        nodeSlotOffsets_(data.nodeSlotOffsets),
        nodeSlots_(data.nodeSlots),
        nodeInverseMass_(data.nodeInverseMass),
        nodeConstraint_(data.nodeConstraint),
        slidingReference_(data.slidingReference),
        slidingAnchor_(data.slidingAnchor),
        cornerForces_(std::size_t(data.elementCount) * kCorners),
        strainEnergy_(data.elementCount),
        hourglassEnergy_(data.elementCount),
        vonMises_(data.elementCount),
        kineticEnergy_(data.nodeCount),
        internalForce_(data.nodeCount),
        frameDisplacement_(data.nodeCount),
        displacement_(data.nodeCount),
        increment_(data.nodeCount),
        blowup_(std::vector<std::int32_t>{INT32_MAX}) {
    cudaDeviceProp properties{};
    int device = 0;
    HEXFLESH_CUDA_CHECK(cudaGetDevice(&device));
    HEXFLESH_CUDA_CHECK(cudaGetDeviceProperties(&properties, device));
    deviceName_ = properties.name;
    for (DeviceBuffer<Vec4>* buffer : {&displacement_, &increment_, &frameDisplacement_})
      HEXFLESH_CUDA_CHECK(cudaMemset(buffer->data(), 0, buffer->size() * sizeof(Vec4)));
    for (const auto& values : data.surfaceValues) surfaceValues_.emplace_back(values);

    arrays_.elementCount = data.elementCount;
    arrays_.nodeCount = data.nodeCount;
    arrays_.shape = data.shape;
    arrays_.elementNodes = elementNodes_.data();
    arrays_.elementMu = elementMu_.data();
    arrays_.elementKappa = elementKappa_.data();
    arrays_.fibreOffsets = fibreOffsets_.data();
    arrays_.fibreDirectionWeight = fibreDirectionWeight_.data();
    arrays_.fibreMuscle = fibreMuscle_.data();
    arrays_.nodeSlotOffsets = nodeSlotOffsets_.data();
    arrays_.nodeSlots = nodeSlots_.data();
    arrays_.nodeInverseMass = nodeInverseMass_.data();
    arrays_.nodeConstraint = nodeConstraint_.data();
    arrays_.slidingReference = slidingReference_.data();
    arrays_.slidingAnchor = slidingAnchor_.data();
    for (std::size_t s = 0; s < data.surfaceFrames.size(); ++s) {
      arrays_.surfaces[s] = data.surfaceFrames[s];
      arrays_.surfaces[s].values = surfaceValues_[s].data();
    }
    arrays_.cornerForces = cornerForces_.data();
    arrays_.elementStrainEnergy = strainEnergy_.data();
    arrays_.elementHourglassEnergy = hourglassEnergy_.data();
    arrays_.elementVonMises = vonMises_.data();
    arrays_.nodeKineticEnergy = kineticEnergy_.data();
    arrays_.nodeInternalForce = internalForce_.data();
    arrays_.frameDisplacement = frameDisplacement_.data();
    arrays_.displacement = displacement_.data();
    arrays_.increment = increment_.data();
    arrays_.blowupNode = blowup_.data();
  }

  std::string description() const override { return "cuda (" + deviceName_ + ")"; }

  void setState(const std::vector<Vec4>& displacement, const std::vector<Vec4>& increment) override {
    displacement_.upload(displacement);
    increment_.upload(increment);
  }

  void step(const StepLoads& loads) override {
    const SolverArrays& a = arrays_;
    const int elementBlocks = (a.elementCount + kElementBlock - 1) / kElementBlock;
    const int nodeBlocks = (a.nodeCount + kNodeBlock - 1) / kNodeBlock;
    elementKernel<<<elementBlocks, kElementBlock>>>(a, loads);
    checkLaunch("elementKernel");
    nodeKernel<<<nodeBlocks, kNodeBlock>>>(a, loads);
    checkLaunch("nodeKernel");
  }

  void getState(std::vector<Vec4>* displacement, std::vector<Vec4>* increment) override {
    if (displacement) displacement_.download(*displacement);
    if (increment) increment_.download(*increment);
  }

  void getDiagnostics(DiagnosticArrays& out) override {
    strainEnergy_.download(out.strainEnergy);
    hourglassEnergy_.download(out.hourglassEnergy);
    vonMises_.download(out.vonMises);
    kineticEnergy_.download(out.kineticEnergy);
    internalForce_.download(out.internalForce);
    frameDisplacement_.download(out.displacement);
  }

  std::int32_t blowupNode() override {
    std::vector<std::int32_t> value;
    blowup_.download(value);
    return value[0] == INT32_MAX ? -1 : value[0];
  }

  void synchronize() override { HEXFLESH_CUDA_CHECK(cudaDeviceSynchronize()); }

 private:
  std::string deviceName_;
  DeviceBuffer<std::int32_t> elementNodes_;
  DeviceBuffer<float> elementMu_, elementKappa_;
  DeviceBuffer<std::int32_t> fibreOffsets_;
  DeviceBuffer<Vec4> fibreDirectionWeight_;
  DeviceBuffer<std::int32_t> fibreMuscle_, nodeSlotOffsets_, nodeSlots_;
  DeviceBuffer<float> nodeInverseMass_;
  DeviceBuffer<std::int32_t> nodeConstraint_;
  DeviceBuffer<Vec4> slidingReference_;
  DeviceBuffer<SlidingAnchor> slidingAnchor_;
  std::vector<DeviceBuffer<float>> surfaceValues_;
  DeviceBuffer<Vec4> cornerForces_;
  DeviceBuffer<float> strainEnergy_, hourglassEnergy_, vonMises_, kineticEnergy_;
  DeviceBuffer<Vec4> internalForce_, frameDisplacement_, displacement_, increment_;
  DeviceBuffer<std::int32_t> blowup_;
  SolverArrays arrays_;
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
