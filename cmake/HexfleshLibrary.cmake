# hexflesh_add_library(<target> FOLDER <name> [SOURCES <files...>] [PUBLIC <targets...>] [PRIVATE <targets...>])
#
# One library per concept folder (common/<name>/) or stage (stages/<name>/), its headers beside its
# sources. Code includes them as "hexflesh/<name>/X.h": the build tree's include/hexflesh/<name> is a
# link to the folder, so a header has one place in the source tree and one name in every #include.
# Without SOURCES the library is header-only (an INTERFACE target).
function(hexflesh_add_library target)
  cmake_parse_arguments(ARG "" "FOLDER" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  if(NOT ARG_FOLDER)
    message(FATAL_ERROR "hexflesh_add_library(${target}): FOLDER is required")
  endif()
  set(include_root ${PROJECT_BINARY_DIR}/include)
  set(link ${include_root}/hexflesh/${ARG_FOLDER})
  file(MAKE_DIRECTORY ${include_root}/hexflesh)
  file(REMOVE ${link})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${link} SYMBOLIC)
  if(ARG_SOURCES)
    add_library(${target} STATIC ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC ${include_root})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${include_root})
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
endfunction()
