hexflesh_add_test(test_wrinkles LABEL unit SOURCES WrinkleMeasureTest.cpp SurfaceFrameTest.cpp PointCacheFrameTest.cpp LIBS hexflesh_wrinkles)
hexflesh_add_test(test_wrinkles_stage LABEL stage
  SOURCES WrinklesStageTest.cpp
  LIBS hexflesh_mesh nlohmann_json::nlohmann_json
  NEEDS hexflesh-wrinkles)
