# hexflesh_fibres: muscle weights and fibre directions per element from NURBS volumes (paper section 4.3),
# and fibre directions as the gradient of a harmonic field between a muscle's origin and insertion.
hexflesh_add_library(hexflesh_fibres FOLDER fibres
  SOURCES ComputeFibres.cpp HarmonicFibreField.cpp
  PUBLIC hexflesh_nurbs hexflesh_sampling hexflesh_tables hexflesh_winding)
add_executable(hexflesh-fibres main.cpp)
target_link_libraries(hexflesh-fibres PRIVATE hexflesh_fibres hexflesh_inputs hexflesh_stage TBB::tbb)
