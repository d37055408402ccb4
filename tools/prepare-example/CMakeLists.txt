add_executable(hexflesh-prepare-example main.cpp Forehead.cpp Armadillo.cpp ScalpAnchor.cpp VolumeMesh.cpp)
target_link_libraries(hexflesh-prepare-example PRIVATE hexflesh_mesh hexflesh_model OpenVDB::openvdb TBB::tbb CLI11::CLI11)
