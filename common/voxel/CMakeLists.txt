# hexflesh_voxel: The voxel model (voxels, elements, nodes in tile order) and the level rules of the paper's 4.1.
hexflesh_add_library(hexflesh_voxel FOLDER voxel
  SOURCES ElementLookup.cpp LevelRules.cpp TileNumbering.cpp VoxelModel.cpp
  PUBLIC hexflesh_grid TBB::tbb)
