# hexflesh_sampling: Where the surfaces meet the grid: the grid's placement, the sample lines and their walk, the voxelisation they give, the voxels a surface's triangles touch.
hexflesh_add_library(hexflesh_sampling FOLDER sampling
  SOURCES IntersectedVoxels.cpp PlaceGrid.cpp VoxeliseVolumes.cpp WindingSamples.cpp
  PUBLIC hexflesh_voxel hexflesh_model hexflesh_scene hexflesh_mesh hexflesh_winding TBB::tbb)
