hexflesh_add_test(test_bind LABEL unit SOURCES NearestElementTest.cpp BindSurfaceTest.cpp BlendSurfaceTest.cpp
  LIBS hexflesh_bind hexflesh_solver)
hexflesh_add_test(test_bind_stage LABEL stage
  SOURCES BindStageTest.cpp
  LIBS hexflesh_tables hexflesh_inputs
  NEEDS hexflesh-voxelise hexflesh-bind)
