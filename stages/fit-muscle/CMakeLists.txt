# hexflesh_fit_muscle: NURBS volumes fitted to muscle meshes: tubes round a centre line, sheets, rings
# and fans (docs/nurbs-format.md, docs/stages/fit-muscle.md).
hexflesh_add_library(hexflesh_fit_muscle FOLDER fit-muscle
  SOURCES BSplineLeastSquares.cpp CentreLineFile.cpp CheckMuscleFit.cpp NurbsFitMuscleShell.cpp NurbsFitMuscleTube.cpp
  PUBLIC hexflesh_nurbs hexflesh_mesh
  PRIVATE hexflesh_winding TBB::tbb)
add_executable(hexflesh-fit-muscle main.cpp)
target_link_libraries(hexflesh-fit-muscle PRIVATE hexflesh_fit_muscle CLI11::CLI11)
