#pragma once
// One interface over the two places a step can run: the CPU (TBB) and the GPU (CUDA). Both call the
// same elementPass/nodePass (StepKernels.h); they differ only in where the arrays live and how the
// loop over elements and nodes is spread.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hexflesh/solver/SolverArrays.h"
#include "hexflesh/solver/SolverData.h"

namespace hexflesh::solver {

enum class BackendKind { Cpu, Cuda, Auto };

/// Per-element and per-node results of a diagnostic (frame) step, for the state u_n of that step.
struct DiagnosticArrays {
  std::vector<float> strainEnergy, hourglassEnergy, vonMises;  ///< E
  std::vector<float> kineticEnergy;                            ///< N
  std::vector<Vec4> internalForce;                             ///< N, N
  std::vector<Vec4> displacement;                              ///< N, u_n of the frame, mm
};

/// The GPU memory a backend holds, in bytes; all zero for the CPU backend, whose arrays are host memory.
/// A backend allocates everything when it is built, so these are also the run's peaks.
struct DeviceMemory {
  std::uint64_t arrays = 0;  ///< what the model and step arrays took (free memory before less after)
  std::uint64_t inUse = 0;   ///< the device's memory in use once they are allocated, the CUDA context included
  std::uint64_t total = 0;   ///< the device's memory
};

/// The diagnostics of one frame on their way to host memory.
class PendingDiagnostics {
 public:
  virtual ~PendingDiagnostics() = default;
  /// Waits until they have arrived and moves them into `out`. May run on another thread than the steps.
  virtual void receive(DiagnosticArrays& out) = 0;
};

/// How many frames' diagnostics may be on their way at once: the frame writer's queue and the frame
/// the solver is starting.
inline constexpr std::size_t kDiagnosticsInFlight = 3;

class Backend {
 public:
  virtual ~Backend() = default;
  /// What runs the steps, e.g. "cpu (TBB, 2 threads)" or "cuda (NVIDIA H100 80GB HBM3)".
  virtual std::string description() const = 0;
  /// Sets u_n and the increment d_n = u_n − u_{n−1} (N values each).
  virtual void setState(const std::vector<Vec4>& displacement, const std::vector<Vec4>& increment) = 0;
  /// Advances the state to u_{n+1}, d_{n+1}. Returns without waiting on the GPU.
  virtual void step(const StepLoads& loads) = 0;
  virtual void getState(std::vector<Vec4>* displacement, std::vector<Vec4>* increment) = 0;
  /// Starts bringing the diagnostics of the last step run with loads.diagnostics set to the host and
  /// returns without waiting for them (CUDA: an asynchronous copy into page-locked memory, on a stream of
  /// its own, while the next steps run). While kDiagnosticsInFlight are on their way and neither
  /// received nor dropped, it waits.
  virtual std::unique_ptr<PendingDiagnostics> startDiagnostics() = 0;
  /// Lowest blown-up node index so far, or −1; waits for the steps in flight.
  virtual std::int32_t blowupNode() = 0;
  virtual void synchronize() = 0;
  virtual DeviceMemory deviceMemory() const = 0;
};

/// True when a CUDA device can be used; `name` receives its name.
bool cudaDeviceAvailable(std::string* name = nullptr);

/// Builds the backend; Auto picks CUDA when cudaDeviceAvailable(), else the CPU. Throws Error if CUDA is
/// asked for but not built in or no device is present.
std::unique_ptr<Backend> makeBackend(BackendKind kind, const SolverData& data);

std::unique_ptr<Backend> makeCpuBackend(const SolverData& data);
/// The threads the CPU backend steps on: the arena's concurrency, or a lower tbb::global_control limit
/// (hexflesh-bench-simulate --threads).
std::size_t cpuBackendThreads();
#if defined(HEXFLESH_WITH_CUDA)
std::unique_ptr<Backend> makeCudaBackend(const SolverData& data);
bool cudaBackendDeviceAvailable(std::string* name);
#endif

BackendKind parseBackendKind(const std::string& text);

}  // namespace hexflesh::solver
