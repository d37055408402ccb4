# hexflesh_nurbs: NURBS curves, surfaces and volumes: evaluation, inversion, fibre directions, the .nurbs file.
hexflesh_add_library(hexflesh_nurbs FOLDER nurbs
  SOURCES NurbsBasis.cpp NurbsCurve.cpp NurbsFibreDirection.cpp NurbsFile.cpp NurbsInverse.cpp NurbsSurface.cpp NurbsVolume.cpp NurbsVolumeEvaluator.cpp
  PUBLIC hexflesh_util Eigen3::Eigen)
