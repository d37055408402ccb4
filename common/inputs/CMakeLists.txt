# hexflesh_inputs: Each generation stage's inputs and cache key, which later stages recompute to check a table is current.
hexflesh_add_library(hexflesh_inputs FOLDER inputs
  SOURCES BindInputs.cpp BoundaryInputs.cpp FibresInputs.cpp LayersInputs.cpp VoxeliseInputs.cpp
  PUBLIC hexflesh_model hexflesh_mesh hexflesh_sampling TBB::tbb)
