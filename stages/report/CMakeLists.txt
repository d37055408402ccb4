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

# The viewer (viewer.html) runs on three.js from the npm registry, which scripts/install-deps.sh puts into
# .node/. A page opened from file:// may not load ES modules, so three.js and its OrbitControls are bundled
# here by esbuild into one classic script; that, the page, its style and its script are carried inside the
# executable (cmake/EmbedTextFiles.cmake).
set(node_modules ${PROJECT_SOURCE_DIR}/.node/node_modules)
if(NOT EXISTS ${node_modules}/three/package.json OR NOT EXISTS ${node_modules}/.bin/esbuild)
  message(FATAL_ERROR "hexflesh-report's viewer needs three.js and esbuild in ${node_modules}: run scripts/install-deps.sh")
endif()
set(three_bundle ${CMAKE_CURRENT_BINARY_DIR}/three-bundle.js)
add_custom_command(OUTPUT ${three_bundle}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${node_modules} ${node_modules}/.bin/esbuild
    ${CMAKE_CURRENT_SOURCE_DIR}/viewer/three-entry.js --bundle --format=iife --global-name=THREE --minify
    --legal-comments=inline --log-level=warning --outfile=${three_bundle}
  DEPENDS viewer/three-entry.js ${node_modules}/three/package.json
  COMMENT "Bundling three.js for the report viewer" VERBATIM)
set(viewer_files viewer.html=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.html,viewer/viewer.css=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.css,viewer/viewer.js=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js,viewer/three.js=${three_bundle})
set(viewer_assets ${CMAKE_CURRENT_BINARY_DIR}/ViewerAssets.cpp)
add_custom_command(OUTPUT ${viewer_assets}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${viewer_assets} -DHEADER=hexflesh/report/ViewerAssets.h
    -DFUNCTION=hexflesh::report::viewerAssets -DFILES=${viewer_files} -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
  DEPENDS viewer/viewer.html viewer/viewer.css viewer/viewer.js ${three_bundle} ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
  COMMENT "Embedding the report viewer's files" VERBATIM)

# The work folder's contents, the page and the viewer are plain C++; only ReportPictures.cpp sees VTK.
hexflesh_add_library(hexflesh_report FOLDER report
  SOURCES ReportInputs.cpp ReportViews.cpp ReportPictures.cpp ReportHtml.cpp WriteReport.cpp WriteViewer.cpp ${viewer_assets}
  PUBLIC hexflesh_tables hexflesh_stage hexflesh_solver
  PRIVATE ${VTK_LIBRARIES} X11::X11)
vtk_module_autoinit(TARGETS hexflesh_report MODULES ${VTK_LIBRARIES})

add_executable(hexflesh-report main.cpp)
target_link_libraries(hexflesh-report PRIVATE hexflesh_report CLI11::CLI11)
