hexflesh_add_test(test_layers LABEL unit
  SOURCES TriangleBoxTest.cpp LayerMaterialsTest.cpp SkinDistanceTest.cpp
  LIBS hexflesh_layers)
hexflesh_add_test(test_layers_stage LABEL stage
  SOURCES LayersStageTest.cpp
  LIBS hexflesh_tables ${HDF5_C_LIBRARIES}
  NEEDS hexflesh-voxelise hexflesh-layers)
# The test writes an attribute of elements.h5 with the HDF5 C API, as an older hexflesh's file holds it.
target_include_directories(test_layers_stage SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
