add_executable(hexflesh-bench-gltf main.cpp)
target_link_libraries(hexflesh-bench-gltf PRIVATE hexflesh_solver hexflesh_bench_scenes CLI11::CLI11)
