hexflesh_add_test(test_core LABEL unit SOURCES TableFileTest.cpp HashTest.cpp AtomicOutputTest.cpp Base64Test.cpp PlainDecimalTest.cpp LIBS hexflesh_util hexflesh_hdf5 TBB::tbb)
