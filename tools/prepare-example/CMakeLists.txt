# The fairing is a library of its own so that tests/examples can test it without the executable.
add_library(hexflesh_prepare_fairing STATIC FairSurface.cpp)
target_include_directories(hexflesh_prepare_fairing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexflesh_prepare_fairing PUBLIC hexflesh_mesh)

add_executable(hexflesh-prepare-example main.cpp Forehead.cpp Armadillo.cpp ScalpAnchor.cpp VolumeMesh.cpp)
target_link_libraries(hexflesh-prepare-example PRIVATE hexflesh_prepare_fairing hexflesh_mesh hexflesh_model
                      OpenVDB::openvdb TBB::tbb CLI11::CLI11)
