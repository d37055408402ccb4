hexflesh_add_test(test_solver
  SOURCES ElementKernelTest.cpp SolverTest.cpp FilmBucklingTest.cpp SimulationTest.cpp
  LIBS hexflesh_solver)
