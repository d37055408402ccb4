hexflesh_add_test(test_assemble LABEL stage
  SOURCES AssembleStageTest.cpp CalculixStretchTest.cpp
  LIBS hexflesh_assemble
  NEEDS hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-bind hexflesh-assemble)
