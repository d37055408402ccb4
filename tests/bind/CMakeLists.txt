hexflesh_add_test(test_bind
  SOURCES NearestElementTest.cpp BindSurfaceTest.cpp BindStageTest.cpp
  LIBS hexflesh_common)
add_dependencies(test_bind hexflesh-voxelise hexflesh-bind)
