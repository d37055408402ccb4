hexflesh_add_test(test_wrinkles
  SOURCES WrinkleMeasureTest.cpp WrinklesStageTest.cpp SurfaceFrameTest.cpp
  LIBS hexflesh_common)
add_dependencies(test_wrinkles hexflesh-wrinkles)
