hexflesh_add_test(test_solver LABEL unit
  SOURCES ElementKernelTest.cpp SolverTest.cpp FilmBucklingTest.cpp SimulationTest.cpp GltfExportTest.cpp
          SolverPhysicsTest.cpp DistanceFieldTest.cpp SimdPathTest.cpp
  LIBS hexflesh_solver TinyGLTF::TinyGLTF)

# The hexflesh-simulate executable end to end: its command line over the scenario.
hexflesh_add_test(test_simulate_stage LABEL stage
  SOURCES SimulateCommandTest.cpp
  LIBS hexflesh_solver
  NEEDS hexflesh-simulate)
