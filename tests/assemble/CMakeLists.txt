hexflesh_add_test(test_assemble
  SOURCES AssembleStageTest.cpp CalculixStretchTest.cpp
  LIBS hexflesh_assemble)
add_dependencies(test_assemble hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-bind hexflesh-assemble)
