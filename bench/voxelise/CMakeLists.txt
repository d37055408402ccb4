add_executable(bench_voxelise main.cpp)
target_link_libraries(bench_voxelise PRIVATE hexflesh_bench_scenes CLI11::CLI11)
add_dependencies(bench_voxelise hexflesh-voxelise)

add_executable(bench_voxelise_winding winding.cpp)
target_link_libraries(bench_voxelise_winding PRIVATE hexflesh_bench_scenes hexflesh_tables yaml-cpp CLI11::CLI11)
add_dependencies(bench_voxelise_winding hexflesh-voxelise)
