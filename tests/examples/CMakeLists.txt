# The shipped examples built from real meshes (data/small/forehead, data/small/armadillo): their
# preparation, their generation at coarse voxel sizes and the forehead's furrows at 1 mm.
hexflesh_add_test(test_examples SOURCES ExamplesTest.cpp LIBS hexflesh_common)
foreach(target hexflesh-prepare-example hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary
               hexflesh-bind hexflesh-assemble hexflesh-simulate hexflesh-wrinkles)
  if(TARGET ${target})
    add_dependencies(test_examples ${target})
  endif()
endforeach()
