# hexflesh_scene: The Embree scene of the surfaces: robust crossings along sample lines and ray queries.
hexflesh_add_library(hexflesh_scene FOLDER scene
  SOURCES MeshDefects.cpp RayScene.cpp
  PUBLIC hexflesh_mesh
  PRIVATE embree TBB::tbb fmt::fmt)
