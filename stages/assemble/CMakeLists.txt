# hexflesh_assemble: gathering the stage tables into the solver's model.h5 and exporting it (XDMF,
# CalculiX/Abaqus). A library of its own because it writes through hexflesh_solver's writeModel, which
# hexflesh_common (OpenVDB, Embree) must not pull into every stage.
add_library(hexflesh_assemble STATIC
  AssembleModel.cpp
  ModelInp.cpp
  ModelXdmf.cpp
  SampleSlidingSurface.cpp
  StageTables.cpp)
target_include_directories(hexflesh_assemble PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexflesh_assemble PUBLIC hexflesh_common hexflesh_solver)

add_executable(hexflesh-assemble main.cpp)
target_link_libraries(hexflesh-assemble PRIVATE hexflesh_assemble CLI11::CLI11)
