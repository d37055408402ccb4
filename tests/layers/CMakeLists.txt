hexflesh_add_test(test_layers LABEL unit
  SOURCES TriangleBoxTest.cpp LayerMaterialsTest.cpp SkinDistanceTest.cpp
  LIBS hexflesh_layers)
hexflesh_add_test(test_layers_stage LABEL stage
  SOURCES LayersStageTest.cpp
  LIBS hexflesh_tables
  NEEDS hexflesh-voxelise hexflesh-layers)
