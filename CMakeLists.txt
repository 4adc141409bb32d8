# libenvmap — environment-map conversion, baking, sampling analysis and preview.
#
#   cmake -B build && cmake --build build      ->  build/bin/envmap
#
# Required: OpenEXR (linked), OpenImageIO (in the module libenvmap_oiio.so, loaded on first use), GLM.
# Optional back-ends switch on when found and never fail the configure step:
#   ENVMAP_WITH_OCIO    OpenColorIO 2.x   (8-bit file colour transforms; without it a built-in sRGB curve is used)
#   ENVMAP_WITH_GL      EGL + OpenGL 4.5  (GPU conversion, raster baking, GPU preview)
#   ENVMAP_WITH_EMBREE  Embree 3          (ray-traced baking, CPU preview of meshes)
#   ENVMAP_WITH_HWY     Highway           (SIMD lat-long lookups, dispatched per CPU at run time)
#   ENVMAP_BUILD_PYTHON pybind11 + Python 3 development files (the Python module `envmap`,
#                       python/ and docs/python.md)
# `envmap --version` reports which of them this build carries.
#
# Installing and using it (README.md, "Install and use from C++"):
#   BUILD_SHARED_LIBS   a shared libenvmap.so (versioned SONAME) instead of the static libenvmap.a
#   ENVMAP_INSTALL      install rules: library, headers, envmap, envmap.1, the CMake package
#                       envmap::envmap (lib/cmake/envmap) and envmap.pc; ON when top level
# Tests and benchmarks default to ON only when libenvmap is the top-level project, so that
# add_subdirectory(libenvmap) builds the library and the tool alone.
cmake_minimum_required(VERSION 3.21)
project(libenvmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(ENVMAP_WITH_OCIO "Use OpenColorIO for 8-bit colour transforms (if found)" ON)
option(ENVMAP_WITH_GL "Build the EGL/OpenGL GPU back-end (if found)" ON)
option(ENVMAP_WITH_EMBREE "Build the Embree ray-tracing back-end (if found)" ON)
option(ENVMAP_WITH_HWY "Use Highway for SIMD lookups (if found)" ON)
option(ENVMAP_BUILD_PYTHON "Build the Python module envmap (if pybind11 and Python 3 are found)" ON)
option(ENVMAP_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(ENVMAP_BUILD_BENCH "Build envmap-bench, and the Google Benchmark programs (if found)" ${PROJECT_IS_TOP_LEVEL})
option(ENVMAP_INSTALL "Generate the install rules (library, headers, envmap, CMake package, pkg-config)"
       ${PROJECT_IS_TOP_LEVEL})
option(ENVMAP_WERROR "Treat warnings as errors" OFF)
set(ENVMAP_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(ENVMAP_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# Debian ships OpenColorIO's CMake config in /usr/share/cmake.
list(APPEND CMAKE_PREFIX_PATH /usr/share/cmake)

add_library(envmap_warnings INTERFACE)
target_compile_options(envmap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wno-missing-field-initializers)
if(ENVMAP_WERROR)
  target_compile_options(envmap_warnings INTERFACE -Werror)
endif()
if(ENVMAP_SANITIZE)
  add_compile_options(-fsanitize=${ENVMAP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ENVMAP_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
# Debian's imported targets list include directories that may not exist: OpenImageIO's
# names /usr/include/opencv4 (only for OIIO's own OpenCV functions, unused here) and
# OpenColorIO's config, found through /usr/share/cmake, computes its prefix as "/" and names
# /include. Drop the missing paths instead of failing the configure step.
function(envmap_prune_missing_includes target)
  get_target_property(_inc ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    set(_keep)
    foreach(_d IN LISTS _inc)
      if(EXISTS "${_d}" OR _d MATCHES "^\\$<")
        list(APPEND _keep "${_d}")
      endif()
    endforeach()
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_keep}")
  endif()
endfunction()
envmap_prune_missing_includes(OpenImageIO::OpenImageIO)
find_package(glm CONFIG REQUIRED)

set(ENVMAP_HAS_OCIO OFF)
if(ENVMAP_WITH_OCIO)
  find_package(OpenColorIO CONFIG QUIET)
  if(OpenColorIO_FOUND)
    envmap_prune_missing_includes(OpenColorIO::OpenColorIO)
    set(ENVMAP_HAS_OCIO ON)
  else()
    message(STATUS "OpenColorIO not found: 8-bit files use the built-in sRGB curve")
  endif()
endif()

set(ENVMAP_HAS_GL OFF)
if(ENVMAP_WITH_GL)
  find_package(OpenGL COMPONENTS OpenGL EGL QUIET)
  if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
    set(ENVMAP_HAS_GL ON)
  else()
    message(STATUS "EGL/OpenGL not found: the GPU back-end is not built")
  endif()
endif()

set(ENVMAP_HAS_EMBREE OFF)
if(ENVMAP_WITH_EMBREE)
  find_package(embree 3 CONFIG QUIET)
  if(embree_FOUND)
    set(ENVMAP_HAS_EMBREE ON)
  else()
    message(STATUS "Embree 3 not found: ray-traced baking is not built")
  endif()
endif()

set(ENVMAP_HAS_HWY OFF)
if(ENVMAP_WITH_HWY)
  find_package(hwy CONFIG QUIET)
  if(hwy_FOUND)
    set(ENVMAP_HAS_HWY ON)
  else()
    message(STATUS "Highway not found: lat-long lookups stay scalar")
  endif()
endif()

# The Python module needs an interpreter that imports NumPy at run time (its arrays are NumPy
# arrays). With several python3 on PATH (pyenv, a venv, the system's) take the first that
# does, unless Python3_EXECUTABLE is given.
set(ENVMAP_HAS_PYTHON OFF)
if(ENVMAP_BUILD_PYTHON)
  if(NOT Python3_EXECUTABLE)
    find_program(_envmap_python3 NAMES python3 NO_CACHE)
    foreach(_py IN ITEMS ${_envmap_python3} /usr/bin/python3)
      execute_process(COMMAND ${_py} -c "import numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(Python3_EXECUTABLE ${_py})
        break()
      endif()
    endforeach()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(ENVMAP_HAS_PYTHON ON)
  else()
    message(STATUS "pybind11 or Python 3's development files not found: the Python module is not built")
  endif()
endif()

message(STATUS "libenvmap back-ends: OCIO=${ENVMAP_HAS_OCIO} GL=${ENVMAP_HAS_GL} Embree=${ENVMAP_HAS_EMBREE} Highway=${ENVMAP_HAS_HWY} Python=${ENVMAP_HAS_PYTHON}")

include(GNUInstallDirs)
add_subdirectory(libenvmap)
add_subdirectory(tools)
if(ENVMAP_HAS_PYTHON)
  add_subdirectory(python)
endif()
if(ENVMAP_INSTALL)
  include(cmake/Install.cmake)
endif()
# Verification support for the tests, and envmap-bench (bench/accuracy/CMakeLists.txt).
if(ENVMAP_BUILD_TESTS OR ENVMAP_BUILD_BENCH)
  add_subdirectory(bench/accuracy)
endif()

if(ENVMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ENVMAP_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
