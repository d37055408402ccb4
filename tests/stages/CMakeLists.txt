hexflesh_add_test(test_stages LABEL stage
  SOURCES VoxeliseStageTest.cpp FibresStageTest.cpp
  LIBS hexflesh_tables hexflesh_vdb hexflesh_mesh OpenVDB::openvdb
  NEEDS hexflesh-voxelise hexflesh-fibres hexflesh-bind hexflesh-assemble)
