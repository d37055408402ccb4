# hexflesh_grid: The grid frame (origin, voxel size, samples per axis), tiles and chunk boxes.
hexflesh_add_library(hexflesh_grid FOLDER grid
  SOURCES TileBox.cpp
  PUBLIC hexflesh_util)
