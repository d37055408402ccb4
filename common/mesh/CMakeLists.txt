# hexflesh_mesh: Surface meshes: loading (assimp), welding, checks, writing PLY and STL, triangle-box overlap.
hexflesh_add_library(hexflesh_mesh FOLDER mesh
  SOURCES AttachmentRegion.cpp MeshComponents.cpp SurfaceMesh.cpp TriangleBox.cpp WriteBinaryPly.cpp WriteBinaryStl.cpp
  PUBLIC hexflesh_util Eigen3::Eigen
  PRIVATE assimp::assimp)
