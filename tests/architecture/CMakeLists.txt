# The layering of docs/architecture.md, checked over every #include of common/, gpu/ and stages/.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture.Includes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture.Includes PROPERTIES LABELS unit)
