hexflesh_add_test(test_reliability LABEL stage
  SOURCES CorruptTablesTest.cpp DiskFullTest.cpp HostileInputTest.cpp KillStageTest.cpp
  LIBS hexflesh_util ${HDF5_C_LIBRARIES}
  NEEDS hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary hexflesh-bind hexflesh-assemble
        hexflesh-simulate hexflesh-report)
target_include_directories(test_reliability SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
