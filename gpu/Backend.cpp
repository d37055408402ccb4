#include "hexflesh/solver/Backend.h"

#include "hexflesh/util/Error.h"

namespace hexflesh::solver {

bool cudaDeviceAvailable(std::string* name) {
#if defined(HEXFLESH_WITH_CUDA)
  return cudaBackendDeviceAvailable(name);
#else
  (void)name;
  return false;
#endif
}

std::unique_ptr<Backend> makeBackend(BackendKind kind, const SolverData& data) {
  if (kind == BackendKind::Auto) kind = cudaDeviceAvailable() ? BackendKind::Cuda : BackendKind::Cpu;
  if (kind == BackendKind::Cpu) return makeCpuBackend(data);
#if defined(HEXFLESH_WITH_CUDA)
  std::string name;
  if (!cudaBackendDeviceAvailable(&name))
    throw Error("--backend cuda: no usable CUDA device (" + name + "); use --backend cpu or auto");
  return makeCudaBackend(data);
#else
  throw Error("--backend cuda: this build has no CUDA backend (nvcc was not found when it was configured)");
#endif
}

BackendKind parseBackendKind(const std::string& text) {
  if (text == "cpu") return BackendKind::Cpu;
  if (text == "cuda") return BackendKind::Cuda;
  if (text == "auto") return BackendKind::Auto;
  throw Error("backend '" + text + "' is not one of cpu, cuda, auto");
}

}  // namespace hexflesh::solver
