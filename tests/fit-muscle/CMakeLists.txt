hexflesh_add_test(test_fit_muscle_shell LABEL unit SOURCES CentreLineFileTest.cpp NurbsFitMuscleShellTest.cpp
  ShippedMusclesTest.cpp
  LIBS hexflesh_fit_muscle hexflesh_fibres)
