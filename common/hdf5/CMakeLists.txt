# hexflesh_hdf5: HDF5 tables: typed datasets, the grid frame and the provenance attributes every table carries.
hexflesh_add_library(hexflesh_hdf5 FOLDER hdf5
  SOURCES GridFrameFile.cpp Provenance.cpp TableFile.cpp
  PUBLIC hexflesh_util hexflesh_grid
  PRIVATE ${HDF5_C_LIBRARIES} TBB::tbb libdeflate::libdeflate)
target_include_directories(hexflesh_hdf5 SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
