# hexflesh_tables: One home per stage table: its type, writer and reader (elements, materials, fibres, boundary, binding).
hexflesh_add_library(hexflesh_tables FOLDER tables
  SOURCES BindingTable.cpp BoundaryTable.cpp ElementsTable.cpp FibresTable.cpp MaterialsTable.cpp ReadTable.cpp
  PUBLIC hexflesh_hdf5 hexflesh_voxel hexflesh_model hexflesh_mesh)
