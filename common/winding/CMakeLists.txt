# hexflesh_winding: Generalised winding numbers of triangle soups (Jacobson et al. 2013), evaluated fast
# with a tree of dipole expansions (Barill et al. 2018), and the bound on their change along a segment.
hexflesh_add_library(hexflesh_winding FOLDER winding
  SOURCES SurfaceWindings.cpp WindingNumberTree.cpp WindingRim.cpp
  PUBLIC hexflesh_mesh Eigen3::Eigen
  PRIVATE TBB::tbb)
# Without errno, sqrt is an instruction and the leaves' near field vectorises (results unchanged).
target_compile_options(hexflesh_winding PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno>)
