# hexflesh_vdb: OpenVDB grids of a voxel model (voxels.vdb).
hexflesh_add_library(hexflesh_vdb FOLDER vdb
  SOURCES VoxelGridFile.cpp
  PUBLIC hexflesh_voxel
  PRIVATE OpenVDB::openvdb)
