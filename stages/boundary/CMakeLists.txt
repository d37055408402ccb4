add_executable(hexflesh-boundary main.cpp)
target_link_libraries(hexflesh-boundary PRIVATE hexflesh_common CLI11::CLI11)
