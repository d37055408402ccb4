# Fuzz targets of the parsers (model.yaml, mesh files, .nurbs files, simulation scenarios, centre-line files, PC2 point caches) and of
# what every loaded surface is then put through. In every build, each target replays its corpus (seeds and past crashes) as a unit test;
# with HEXFLESH_FUZZ=ON (clang) they are also built as libFuzzer executables: scripts/fuzz.sh runs them.
set(HEXFLESH_FUZZ_TARGETS
  "fuzz_model_description:FuzzModelDescription.cpp:hexflesh_model hexflesh_mesh:model"
  "fuzz_surface_mesh:FuzzSurfaceMesh.cpp:hexflesh_scene hexflesh_winding:mesh"
  "fuzz_nurbs_file:FuzzNurbsFile.cpp:hexflesh_nurbs:nurbs"
  "fuzz_scenario:FuzzScenario.cpp:hexflesh_solver:scenario"
  "fuzz_centre_line:FuzzCentreLine.cpp:hexflesh_fit_muscle hexflesh_test_support:centre-line"
  "fuzz_point_cache:FuzzPointCache.cpp:hexflesh_wrinkles:point-cache")
foreach(entry ${HEXFLESH_FUZZ_TARGETS})
  string(REPLACE ":" ";" fields "${entry}")
  list(GET fields 0 name)
  list(GET fields 1 source)
  list(GET fields 2 libs)
  list(GET fields 3 corpus)
  separate_arguments(libs)
  add_executable(${name}_replay ${source} FuzzReplay.cpp)
  target_link_libraries(${name}_replay PRIVATE ${libs})
  add_test(NAME fuzz.${name}.ReplayCorpus COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz.${name}.ReplayCorpus PROPERTIES LABELS unit TIMEOUT 120)
  if(HEXFLESH_FUZZ)
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE ${libs})
  endif()
endforeach()
