hexflesh_add_test(test_solver LABEL unit
  SOURCES ElementKernelTest.cpp SolverTest.cpp FilmBucklingTest.cpp SimulationTest.cpp GltfExportTest.cpp
  LIBS hexflesh_solver TinyGLTF::TinyGLTF)
