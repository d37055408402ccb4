hexflesh_add_test(test_voxelise LABEL unit
  SOURCES VoxeliseVolumesTest.cpp LevelRulesTest.cpp TileBoxTest.cpp TileNumberingTest.cpp WindingNumbersTest.cpp
  LIBS hexflesh_sampling hexflesh_inputs)
