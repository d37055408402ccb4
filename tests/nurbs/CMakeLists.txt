hexflesh_add_test(test_nurbs LABEL unit
  SOURCES
    NurbsBasisTest.cpp
    NurbsCurveTest.cpp
    NurbsSurfaceTest.cpp
    NurbsFileTest.cpp
    NurbsVolumeTest.cpp
    NurbsInverseTest.cpp
    NurbsFibreDirectionTest.cpp
    NurbsFitMuscleTubeTest.cpp
  LIBS hexflesh_nurbs hexflesh_fit_muscle)
