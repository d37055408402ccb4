# hexflesh_vdb: OpenVDB grids of a voxel model (voxels.vdb), and the checked writing of every grid file.
hexflesh_add_library(hexflesh_vdb FOLDER vdb
  SOURCES MergeGridFiles.cpp VoxelGridFile.cpp WriteGridFile.cpp
  PUBLIC hexflesh_voxel
  PRIVATE OpenVDB::openvdb)
