hexflesh_add_test(test_boundary
  SOURCES SurfaceProximityTest.cpp RestrictNodesTest.cpp BoundaryStageTest.cpp
  LIBS hexflesh_common)
add_dependencies(test_boundary hexflesh-voxelise hexflesh-boundary)
