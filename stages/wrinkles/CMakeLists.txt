add_executable(hexflesh-wrinkles main.cpp)
target_link_libraries(hexflesh-wrinkles PRIVATE hexflesh_common CLI11::CLI11)
