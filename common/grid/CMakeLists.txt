# hexflesh_grid: The grid frame (origin, voxel size, samples per axis), tiles, chunk boxes, the limits of one run and the blend of elements a bound vertex may follow.
hexflesh_add_library(hexflesh_grid FOLDER grid
  SOURCES ElementBlend.cpp RunLimits.cpp TileBox.cpp
  PUBLIC hexflesh_util)
