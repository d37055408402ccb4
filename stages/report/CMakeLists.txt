# hexflesh-report: pictures (VTK, off-screen) and an HTML page of a pipeline work folder (docs/report.md).
# Debian's VTK 9.1 renders through X only (no EGL or OSMesa build), so the executable needs a display:
# the pipeline runs it under a private Xvfb (pipelines/with-display.sh). Without VTK the rest of the project still builds.
# VTK's config looks for TBB through TBBConfig.cmake, whose export set refuses to load when some of its
# targets exist already: the root's find_package(TBB) (OpenVDB's FindTBB module) defined TBB::tbb,
# tbbmalloc and tbbmalloc_proxy but not tbbbind_2_5, which nothing here links. An empty stand-in
# completes the set, so TBBConfig.cmake keeps the targets that are there. GLOBAL: tests/report links
# VTK::IOImage to read the pictures back.
if(TARGET TBB::tbb AND NOT TARGET TBB::tbbbind_2_5)
  add_library(TBB::tbbbind_2_5 INTERFACE IMPORTED)
endif()
find_package(VTK 9 QUIET GLOBAL COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersCore FiltersGeometry FiltersSources FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation IOImage)
find_package(X11 QUIET)
if(NOT VTK_FOUND OR NOT X11_FOUND)
  message(STATUS "hexflesh: hexflesh-report not built (needs VTK 9 and X11: Debian libvtk9-dev)")
  return()
endif()

# The work folder's contents and the page are plain C++; only ReportPictures.cpp sees VTK.
hexflesh_add_library(hexflesh_report FOLDER report
  SOURCES ReportInputs.cpp ReportViews.cpp ReportPictures.cpp ReportHtml.cpp WriteReport.cpp
  PUBLIC hexflesh_tables hexflesh_stage hexflesh_solver
  PRIVATE ${VTK_LIBRARIES} X11::X11)
vtk_module_autoinit(TARGETS hexflesh_report MODULES ${VTK_LIBRARIES})

add_executable(hexflesh-report main.cpp)
target_link_libraries(hexflesh-report PRIVATE hexflesh_report CLI11::CLI11)
