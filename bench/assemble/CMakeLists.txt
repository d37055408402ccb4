add_executable(bench_assemble main.cpp)
target_link_libraries(bench_assemble PRIVATE hexflesh_bench_scenes hexflesh_model CLI11::CLI11)
add_dependencies(bench_assemble hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-bind hexflesh-assemble)
