add_executable(bench_boundary main.cpp)
target_link_libraries(bench_boundary PRIVATE hexflesh_bench_scenes CLI11::CLI11)
add_dependencies(bench_boundary hexflesh-voxelise hexflesh-boundary)
