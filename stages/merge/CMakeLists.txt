add_executable(hexflesh-merge main.cpp)
target_link_libraries(hexflesh-merge PRIVATE hexflesh_common CLI11::CLI11)
