# hexflesh_model: The model description (model.yaml), its validation, the tissue library and the layer setup it implies.
hexflesh_add_library(hexflesh_model FOLDER model
  SOURCES LayerMaterialSetup.cpp Materials.cpp ModelDescription.cpp
  PUBLIC hexflesh_util
  PRIVATE yaml-cpp)
