# Scenes the benchmarks run on, written as files a stage can read.
add_library(hexflesh_bench_scenes STATIC BenchScenes.cpp BenchRunner.cpp)
target_include_directories(hexflesh_bench_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexflesh_bench_scenes PUBLIC hexflesh_fit_muscle hexflesh_mesh hexflesh_nurbs CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(hexflesh_bench_scenes PUBLIC
  HEXFLESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HEXFLESH_REAL_DATA="${PROJECT_SOURCE_DIR}/../shared/data/real"
  HEXFLESH_BINARY_DIR="${PROJECT_BINARY_DIR}")
