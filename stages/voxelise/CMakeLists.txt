# hexflesh-voxelise: the voxelisation itself (hexflesh_sampling's voxeliseVolumes) is shared with layers
# and fibres, which walk the same sample lines; the stage has no library of its own.
add_executable(hexflesh-voxelise main.cpp)
target_link_libraries(hexflesh-voxelise PRIVATE hexflesh_inputs hexflesh_stage hexflesh_tables hexflesh_vdb)
