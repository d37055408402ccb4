# hexflesh_fibres: muscle weights and fibre directions per element from NURBS volumes (paper section 4.3).
hexflesh_add_library(hexflesh_fibres FOLDER fibres
  SOURCES ComputeFibres.cpp
  PUBLIC hexflesh_nurbs hexflesh_sampling hexflesh_tables)
add_executable(hexflesh-fibres main.cpp)
target_link_libraries(hexflesh-fibres PRIVATE hexflesh_fibres hexflesh_inputs hexflesh_stage)
