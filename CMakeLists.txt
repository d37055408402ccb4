cmake_minimum_required(VERSION 3.25)
# C is enabled because find_package(HDF5) needs it.
project(hexflesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake" "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB")

# CUDA is used when nvcc is found and never required: AUTO (default), ON (fail without it), OFF.
set(HEXFLESH_CUDA AUTO CACHE STRING "Build the CUDA backend of the solver: AUTO, ON or OFF")
set_property(CACHE HEXFLESH_CUDA PROPERTY STRINGS AUTO ON OFF)
set(HEXFLESH_HAVE_CUDA OFF)
if(NOT HEXFLESH_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)  # H100 / H200
    endif()
    enable_language(CUDA)
    set(CMAKE_CUDA_STANDARD 17)
    set(HEXFLESH_HAVE_CUDA ON)
  elseif(HEXFLESH_CUDA STREQUAL "ON")
    message(FATAL_ERROR "HEXFLESH_CUDA=ON but no CUDA compiler (nvcc) was found")
  endif()
endif()
message(STATUS "hexflesh: CUDA backend ${HEXFLESH_HAVE_CUDA}")

# The generation stages need the geometry libraries; the solver alone (HEXFLESH_SOLVER_ONLY) needs
# only HDF5 and TBB, so that it builds on a GPU machine that has no package registry.
option(HEXFLESH_SOLVER_ONLY "Build only the simulation executable and its tests" OFF)
option(HEXFLESH_TESTS "Build the tests" ON)

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(hwy REQUIRED)  # Debian libhwy-dev: the CPU backend's SIMD element pass
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Libdeflate REQUIRED)  # Debian libdeflate-dev: TableFile deflates chunks itself, several at once
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TinyGLTF REQUIRED)  # Debian libtinygltf-dev: the simulation's .glb files
if(NOT HEXFLESH_SOLVER_ONLY)
  find_package(OpenVDB REQUIRED)
  find_package(embree 3 REQUIRED)
  find_package(assimp REQUIRED)
  find_package(yaml-cpp REQUIRED)
endif()
include(HeaderOnlyTarget)
hexflesh_header_only_target(nlohmann_json::nlohmann_json nlohmann_json nlohmann/json.hpp)
hexflesh_header_only_target(CLI11::CLI11 CLI11 CLI/CLI.hpp)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
option(HEXFLESH_WERROR "Treat compiler warnings as errors" OFF)
if(HEXFLESH_WERROR)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
# HEXFLESH_SANITIZE: a list for -fsanitize=, e.g. address,undefined (use a build folder of its own).
set(HEXFLESH_SANITIZE "" CACHE STRING "Sanitizers to build with, as -fsanitize= takes them (e.g. address,undefined)")
if(HEXFLESH_SANITIZE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${HEXFLESH_SANITIZE}>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=all>)
  add_link_options(-fsanitize=${HEXFLESH_SANITIZE})
endif()
# HEXFLESH_FUZZ: the libFuzzer executables of tests/fuzz (clang only; scripts/fuzz.sh sets it up),
# every library instrumented for the fuzzer's coverage.
option(HEXFLESH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(HEXFLESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HEXFLESH_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=fuzzer-no-link>)
endif()
# x86-64-v2 brings the popcount instruction the tile masks count with; it adds no FMA, so floating
# point results stay the same on every x86-64 machine.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=x86-64-v2>)
endif()

include(AddSubfolders)
include(HexfleshLibrary)

add_subdirectory(common)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gpu/CMakeLists.txt)
  add_subdirectory(gpu)
endif()
if(HEXFLESH_SOLVER_ONLY)
  add_subdirectory(stages/simulate)
  add_subdirectory(bench/simulate)
else()
  add_subdirectory(stages)
  add_subdirectory(tools)
  add_subdirectory(bench)
endif()
if(HEXFLESH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
