# hexflesh_layers: skin layers, the epidermis rule and per-element material blends (paper section 4.2).
hexflesh_add_library(hexflesh_layers FOLDER layers
  SOURCES EpidermisTypes.cpp LayerMaterials.cpp SkinDistance.cpp
  PUBLIC hexflesh_sampling hexflesh_tables
  PRIVATE hexflesh_vdb OpenVDB::openvdb)
add_executable(hexflesh-layers main.cpp)
target_link_libraries(hexflesh-layers PRIVATE hexflesh_layers hexflesh_inputs hexflesh_stage hexflesh_vdb)
