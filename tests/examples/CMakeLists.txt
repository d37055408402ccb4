# The shipped examples built from real meshes (data/small/forehead, data/small/armadillo): their
# preparation, their generation at coarse voxel sizes and the forehead's furrows at 1 mm.
hexflesh_add_test(test_examples LABEL example
  SOURCES ExamplesTest.cpp
  LIBS hexflesh_boundary hexflesh_model hexflesh_hdf5
  NEEDS hexflesh-prepare-example hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary hexflesh-bind
        hexflesh-assemble hexflesh-simulate hexflesh-wrinkles)
hexflesh_add_test(test_fair_surface LABEL unit SOURCES FairSurfaceTest.cpp LIBS hexflesh_prepare_fairing)
