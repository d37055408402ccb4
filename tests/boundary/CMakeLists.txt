hexflesh_add_test(test_boundary LABEL unit SOURCES SurfaceProximityTest.cpp RestrictNodesTest.cpp SlidingDistanceGridTest.cpp LIBS hexflesh_boundary)
hexflesh_add_test(test_boundary_stage LABEL stage
  SOURCES BoundaryStageTest.cpp
  LIBS hexflesh_hdf5 hexflesh_vdb hexflesh_mesh OpenVDB::openvdb
  NEEDS hexflesh-voxelise hexflesh-boundary)
