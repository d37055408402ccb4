# hexflesh_boundary: rigid, sliding and anchored nodes from restricting surfaces, rigid regions and elastic
# anchors, and the
# sliding surfaces' distance grids (paper section 4.4).
hexflesh_add_library(hexflesh_boundary FOLDER boundary
  SOURCES AnchorNodes.cpp NodeNormals.cpp RestrictNodes.cpp SlidingDistanceGrid.cpp SurfaceProximity.cpp
  PUBLIC hexflesh_inputs hexflesh_tables hexflesh_scene
  PRIVATE hexflesh_sampling hexflesh_vdb embree OpenVDB::openvdb)
add_executable(hexflesh-boundary main.cpp)
target_link_libraries(hexflesh-boundary PRIVATE hexflesh_boundary hexflesh_stage hexflesh_vdb)
