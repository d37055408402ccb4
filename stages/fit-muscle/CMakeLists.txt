# hexflesh_fit_muscle: a NURBS tube fitted round a muscle mesh's centre line (docs/nurbs-format.md).
hexflesh_add_library(hexflesh_fit_muscle FOLDER fit-muscle
  SOURCES NurbsFitMuscleTube.cpp
  PUBLIC hexflesh_nurbs hexflesh_mesh)
add_executable(hexflesh-fit-muscle main.cpp)
target_link_libraries(hexflesh-fit-muscle PRIVATE hexflesh_fit_muscle CLI11::CLI11)
