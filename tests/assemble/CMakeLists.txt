hexflesh_add_test(test_assemble LABEL stage
  SOURCES AssembleStageTest.cpp CalculixStretchTest.cpp JoinModelPartsTest.cpp
  LIBS hexflesh_assemble OpenVDB::openvdb ${HDF5_C_LIBRARIES}
  NEEDS hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary hexflesh-bind hexflesh-merge
        hexflesh-assemble)
target_include_directories(test_assemble SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
