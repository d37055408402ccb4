# hexflesh_merge: the chunks' tables and grids stitched into the unchunked ones, bit for bit.
hexflesh_add_library(hexflesh_merge FOLDER merge
  SOURCES MergeChunks.cpp
  PUBLIC hexflesh_tables hexflesh_inputs hexflesh_stage
  PRIVATE hexflesh_vdb OpenVDB::openvdb)
add_executable(hexflesh-merge main.cpp)
target_link_libraries(hexflesh-merge PRIVATE hexflesh_merge)
