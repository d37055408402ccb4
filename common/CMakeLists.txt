# What two or more stages, or the contract between them, use: one library per concept folder, its
# headers beside its sources, included as "hexflesh/<folder>/X.h" (docs/architecture.md draws the
# layers and what may include what). Third-party libraries stay private wherever no header names
# their types, so a stage links only what it calls.
find_package(fmt REQUIRED)
configure_file(${PROJECT_SOURCE_DIR}/cmake/Version.h.in ${PROJECT_BINARY_DIR}/include/hexflesh/Version.h @ONLY)

# The solver needs only these: they link no OpenVDB, Embree or assimp, so hexflesh-simulate can be
# carried to a GPU machine with only CUDA, HDF5 and TBB.
add_subdirectory(util)
add_subdirectory(grid)
add_subdirectory(hdf5)
if(HEXFLESH_SOLVER_ONLY)
  return()
endif()

add_subdirectory(model)
add_subdirectory(mesh)
add_subdirectory(scene)
add_subdirectory(winding)
add_subdirectory(nurbs)
add_subdirectory(voxel)
add_subdirectory(sampling)
add_subdirectory(vdb)
add_subdirectory(tables)
add_subdirectory(stage)
add_subdirectory(inputs)
