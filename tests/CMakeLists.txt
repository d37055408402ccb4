find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real third-party meshes live (../shared/data/real beside the checkout).
set(HEXFLESH_REAL_DATA "${PROJECT_SOURCE_DIR}/../shared/data/real" CACHE PATH "Folder of the real test meshes")

# hexflesh_add_test(<name> LABEL <label> SOURCES <files...> LIBS <targets...> [NEEDS <executables...>]):
# one GoogleTest executable, its tests registered with ctest under one label, so that
# `scripts/test.sh --label unit` runs one kind:
#   unit      a function or class on synthetic inputs, in memory (seconds)
#   stage     a stage executable end to end on a small model
#   pipeline  Snakemake over the stages, chunks and merges, the Slurm cluster
#   example   the shipped examples made from the real meshes
# NEEDS names the executables the tests run (built first, where they are built). Tests find the source
# tree, the real meshes and the built executables through the compile definitions below.
function(hexflesh_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS;NEEDS" ${ARGN})
  if(NOT ARG_LABEL MATCHES "^(unit|stage|pipeline|example)$")
    message(FATAL_ERROR "hexflesh_add_test(${name}): LABEL must be unit, stage, pipeline or example")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} hexflesh_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${ARG_LABEL})
  foreach(executable ${ARG_NEEDS})
    if(TARGET ${executable})
      add_dependencies(${name} ${executable})
    endif()
  endforeach()
endfunction()

add_library(hexflesh_test_support INTERFACE)
target_compile_definitions(hexflesh_test_support INTERFACE
  HEXFLESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HEXFLESH_REAL_DATA="${HEXFLESH_REAL_DATA}"
  HEXFLESH_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(hexflesh_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexflesh_test_support INTERFACE hexflesh_util)  # Scratch.h records stage outputs

if(HEXFLESH_SOLVER_ONLY)
  # Only the suites that need none of the geometry libraries.
  add_subdirectory(core)
  add_subdirectory(solver)
else()
  hexflesh_add_subfolders()
endif()
