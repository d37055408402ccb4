# hexflesh_assemble: the stage tables gathered into the solver's model.h5 (written through
# hexflesh_solver's writeModel) and exported (XDMF, CalculiX/Abaqus).
hexflesh_add_library(hexflesh_assemble FOLDER assemble
  SOURCES AssembleModel.cpp JoinModelParts.cpp ModelInp.cpp ModelPart.cpp ModelXdmf.cpp ReadSlidingField.cpp
  PUBLIC hexflesh_tables hexflesh_inputs hexflesh_stage hexflesh_solver
  PRIVATE hexflesh_vdb OpenVDB::openvdb)

add_executable(hexflesh-assemble main.cpp)
target_link_libraries(hexflesh-assemble PRIVATE hexflesh_assemble CLI11::CLI11)
