add_executable(hexflesh-bind main.cpp)
target_link_libraries(hexflesh-bind PRIVATE hexflesh_common CLI11::CLI11)
