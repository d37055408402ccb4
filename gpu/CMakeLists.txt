# hexflesh_solver: the TLED solver. The element and node kernels are HEXFLESH_HOST_DEVICE functions in
# headers (hexflesh/solver/StepKernels.h), called by the TBB backend (CpuBackend.cpp) and, when nvcc is
# found, by the CUDA backend (CudaBackend.cu). It links only hexflesh_util, _grid and _hdf5, TBB, the CUDA runtime and
# header-only libraries (and Debian's tinygltf, for the .glb files), so hexflesh-simulate can be carried
# to a GPU machine without OpenVDB or Embree.

hexflesh_add_library(hexflesh_solver FOLDER solver
  SOURCES AnimatedSurfaceGlb.cpp Backend.cpp CpuBackend.cpp FrameWriter.cpp Scenario.cpp Simulation.cpp SimulationOutput.cpp
          SimdPasses.cpp SlidingFieldTable.cpp Solver.cpp SolverData.cpp SolverModel.cpp SyntheticModels.cpp
  PUBLIC hexflesh_util hexflesh_grid hexflesh_hdf5 TBB::tbb
  PRIVATE nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF hwy::hwy)
# The SIMD element pass is compiled for AVX2 and AVX-512 (Highway's per-function targets, which bring FMA):
# no contraction of a × b + c, so that each lane rounds as the scalar pass and the GPU do.
set_source_files_properties(SimdPasses.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

if(HEXFLESH_HAVE_CUDA)
  find_package(CUDAToolkit REQUIRED)
  target_sources(hexflesh_solver PRIVATE CudaBackend.cu)
  target_compile_definitions(hexflesh_solver PUBLIC HEXFLESH_WITH_CUDA)
  # The static runtime: the executable then needs only the driver on the GPU machine.
  target_link_libraries(hexflesh_solver PUBLIC CUDA::cudart_static)
  # GridFrame.h marks std::array accessors host-device; nvcc needs leave to call those constexpr functions.
  # --fmad=false: no fused multiply-adds, so the GPU does the same float operations as the CPU backend
  # (which the host compiler does not contract under -std=c++17). The step uses only +, −, ×, ÷ (no
  # libm, see inverseCubeRootSquared), so the two backends' states stay bitwise equal; the kernels are
  # bound by memory, not arithmetic, so the lost contractions cost little.
  target_compile_options(hexflesh_solver PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:-Xptxas=-warn-spills --expt-relaxed-constexpr --fmad=false>)
endif()
