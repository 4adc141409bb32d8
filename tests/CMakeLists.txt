# tests/unit/*.cpp  -> envmap_tests      (library properties; one file per module)
# tests/cli/*.cpp   -> envmap_cli_tests  (runs the built `envmap` and `envmap-bench` on small files)
# Tests needing an optional back-end GTEST_SKIP() with a reason when it is not built.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB ENVMAP_UNIT_TESTS CONFIGURE_DEPENDS unit/*.cpp)
add_executable(envmap_tests ${ENVMAP_UNIT_TESTS})
# OpenImageIO and OpenEXR: to craft files the library's writer does not make, and to read
# its output with a second reader.
target_link_libraries(envmap_tests PRIVATE envmap_internal envmap_verify envmap_warnings GTest::gtest GTest::gtest_main
  OpenImageIO::OpenImageIO OpenEXR::OpenEXR)
target_include_directories(envmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/libenvmap/src)
target_compile_definitions(envmap_tests PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ENVMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
foreach(def OCIO GL EMBREE HWY)
  if(ENVMAP_HAS_${def})
    target_compile_definitions(envmap_tests PRIVATE ENVMAP_HAS_${def}=1)
  endif()
endforeach()
gtest_discover_tests(envmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

file(GLOB ENVMAP_CLI_TESTS CONFIGURE_DEPENDS cli/*.cpp)
if(NOT TARGET envmap_bench_tool)  # test_bench.cpp runs envmap-bench (ENVMAP_BUILD_BENCH)
  list(FILTER ENVMAP_CLI_TESTS EXCLUDE REGEX "/test_bench\\.cpp$")
endif()
if(ENVMAP_CLI_TESTS)
  add_executable(envmap_cli_tests ${ENVMAP_CLI_TESTS})
  # test_peers.cpp calls the benchmark's peer runners directly (envmap_bench_peers).
  target_link_libraries(envmap_cli_tests PRIVATE envmap_internal envmap_cli_common envmap_verify envmap_bench_peers envmap_warnings GTest::gtest
    GTest::gtest_main OpenEXR::OpenEXR)  # OpenEXR: to craft inputs the library does not write
  target_include_directories(envmap_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(envmap_cli_tests PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ENVMAP_CLI="$<TARGET_FILE:envmap_cli>")
  if(ENVMAP_SANITIZE)  # tests that limit the address space (ulimit -v) cannot run sanitized
    target_compile_definitions(envmap_cli_tests PRIVATE ENVMAP_TEST_SANITIZED=1)
  endif()
  add_dependencies(envmap_cli_tests envmap_cli)
  if(TARGET envmap_bench_tool)
    target_compile_definitions(envmap_cli_tests PRIVATE ENVMAP_BENCH_TOOL="$<TARGET_FILE:envmap_bench_tool>")
    add_dependencies(envmap_cli_tests envmap_bench_tool)
  endif()
  gtest_discover_tests(envmap_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# scripts/batch-parallel killed mid-way and rerun over a 200-job manifest (GNU parallel; the
# script exits 77, skipped, without it). RUN_SERIAL: its kill lands by the log's progress,
# and other tests on the two cores would only stretch it.
add_test(NAME batch.parallel_kill_rerun
  COMMAND ${PROJECT_SOURCE_DIR}/tests/batch/parallel_kill_rerun.sh $<TARGET_FILE:envmap_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(batch.parallel_kill_rerun PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)

if(ENVMAP_FUZZ)
  add_subdirectory(fuzz)
endif()

# Layer rules on #include lines (cmake/CheckLayers.cmake): infrastructure (src/gl, src/embree)
# includes no feature folder; the math headers (include/envmap/mapping) only mapping/, GLM, std.
add_test(NAME layers.include_rules
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)

# The README's library example, compiled and run as it is written: the first ```cpp block
# after "## Library" becomes a program that runs in a folder holding data/forest.exr, and
# the cube it writes must read back as an OpenEXR cube on the node grid.
file(READ ${PROJECT_SOURCE_DIR}/README.md _readme)
string(FIND "${_readme}" "## Library" _at)
string(SUBSTRING "${_readme}" ${_at} -1 _readme)
string(REGEX MATCH "```cpp\n([^`]*)```" _block "${_readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md: no ```cpp block after '## Library'")
endif()
set(ENVMAP_README_EXAMPLE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
file(CONFIGURE OUTPUT ${ENVMAP_README_EXAMPLE} CONTENT "${CMAKE_MATCH_1}" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
add_executable(envmap_readme_example ${ENVMAP_README_EXAMPLE})
target_link_libraries(envmap_readme_example PRIVATE envmap)
set(_readme_dir ${CMAKE_CURRENT_BINARY_DIR}/readme_run)
file(MAKE_DIRECTORY ${_readme_dir}/data)
file(COPY ${PROJECT_SOURCE_DIR}/data/forest.exr DESTINATION ${_readme_dir}/data)
add_test(NAME readme.library_example COMMAND envmap_readme_example WORKING_DIRECTORY ${_readme_dir})
add_test(NAME readme.library_example_output COMMAND envmap_cli info cube.exr --json WORKING_DIRECTORY ${_readme_dir})
set_tests_properties(readme.library_example_output PROPERTIES DEPENDS readme.library_example
  PASS_REGULAR_EXPRESSION "\"exr_envmap\": \"cube\"[^}]*\"grid\": \"node\"[^}]*\"layout\": \"exr\"[^}]*\"size\": 256")

# The Python module (python/, docs/python.md): tests/python with pytest, against the module
# in build/python and the built envmap tool. Registered when the interpreter the module is
# built for has pytest, and not in a sanitizer build: an instrumented module cannot be loaded
# into an uninstrumented python3 (the sanitizer runtime has to be loaded first).
if(TARGET envmap_python)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE _pytest_missing
    OUTPUT_QUIET ERROR_QUIET)
  if(ENVMAP_SANITIZE)
    message(STATUS "ENVMAP_SANITIZE: the Python tests are not registered")
  elseif(_pytest_missing)
    message(STATUS "${Python3_EXECUTABLE} lacks NumPy or pytest: the Python tests are not registered")
  else()
    # -p no:cacheprovider and PYTHONDONTWRITEBYTECODE: nothing is written into the source tree.
    add_test(NAME python.pytest
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;ENVMAP_CLI=$<TARGET_FILE:envmap_cli>;ENVMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};EGL_PLATFORM=surfaceless")
  endif()
endif()
