# hexflesh_mesh: Surface meshes: loading (assimp), welding, checks, writing PLY and STL, triangle-box overlap,
# and the closest triangle of every voxel of a narrow band (closest-point regions scan-converted).
hexflesh_add_library(hexflesh_mesh FOLDER mesh
  SOURCES AttachmentRegion.cpp ClosestPointRegions.cpp ClosestTriangles.cpp MeshComponents.cpp SurfaceMesh.cpp TriangleBox.cpp TriangleEdges.cpp WriteBinaryPly.cpp WriteBinaryStl.cpp
  PUBLIC hexflesh_util Eigen3::Eigen
  PRIVATE assimp::assimp TBB::tbb)
