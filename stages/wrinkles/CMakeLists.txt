# hexflesh_wrinkles: furrows (count, depth, spacing) on profiles of a deformed surface (docs/wrinkles.md).
hexflesh_add_library(hexflesh_wrinkles FOLDER wrinkles
  SOURCES PointCacheFrame.cpp SurfaceFrame.cpp WrinkleMeasure.cpp
  PUBLIC hexflesh_mesh nlohmann_json::nlohmann_json)
add_executable(hexflesh-wrinkles main.cpp)
target_link_libraries(hexflesh-wrinkles PRIVATE hexflesh_wrinkles hexflesh_stage)
