# hexflesh_bind: every visual-surface vertex bound to its nearest element (paper section 4.5).
hexflesh_add_library(hexflesh_bind FOLDER bind
  SOURCES BindSurface.cpp BlendSurface.cpp NearestElement.cpp
  PUBLIC hexflesh_tables)
add_executable(hexflesh-bind main.cpp)
target_link_libraries(hexflesh-bind PRIVATE hexflesh_bind hexflesh_inputs hexflesh_stage)
