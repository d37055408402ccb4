# hexflesh-report: its choices (cut, camera, glyphs, stress on the skin, layers) and the executable end to
# end on a coarse skin block. Built only where the report is (VTK, found GLOBAL by stages/report).
if(NOT TARGET hexflesh_report)
  return()
endif()
hexflesh_add_test(test_report LABEL unit SOURCES ReportViewsTest.cpp LIBS hexflesh_report)
hexflesh_add_test(test_report_stage LABEL stage
  SOURCES ReportStageTest.cpp
  LIBS hexflesh_report VTK::IOImage VTK::CommonDataModel VTK::RenderingCore
  NEEDS hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary hexflesh-bind hexflesh-assemble
        hexflesh-simulate hexflesh-report)
add_executable(ReconnectToDisplay ReconnectToDisplay.cpp)
target_link_libraries(ReconnectToDisplay PRIVATE X11::X11)
add_dependencies(test_report_stage ReconnectToDisplay)
target_compile_definitions(test_report_stage PRIVATE HEXFLESH_RECONNECT_TO_DISPLAY="$<TARGET_FILE:ReconnectToDisplay>")
