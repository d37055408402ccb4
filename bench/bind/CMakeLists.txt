add_executable(bench_bind main.cpp)
target_link_libraries(bench_bind PRIVATE hexflesh_bench_scenes CLI11::CLI11)
add_dependencies(bench_bind hexflesh-voxelise hexflesh-bind)
