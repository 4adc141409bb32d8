# tests/unit/*.cpp  -> envmap_tests      (library properties; one file per module)
# tests/cli/*.cpp   -> envmap_cli_tests  (runs the built `envmap` and `envmap-bench` on small files)
# Tests needing an optional back-end GTEST_SKIP() with a reason when it is not built.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB ENVMAP_UNIT_TESTS CONFIGURE_DEPENDS unit/*.cpp)
add_executable(envmap_tests ${ENVMAP_UNIT_TESTS})
target_link_libraries(envmap_tests PRIVATE envmap envmap_verify envmap_warnings GTest::gtest GTest::gtest_main)
target_include_directories(envmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/libenvmap/src)
target_compile_definitions(envmap_tests PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ENVMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
foreach(def OCIO GL EMBREE)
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
  target_link_libraries(envmap_cli_tests PRIVATE envmap envmap_verify envmap_bench_peers envmap_warnings GTest::gtest
    GTest::gtest_main)
  target_include_directories(envmap_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(envmap_cli_tests PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ENVMAP_CLI="$<TARGET_FILE:envmap_cli>")
  add_dependencies(envmap_cli_tests envmap_cli)
  if(TARGET envmap_bench_tool)
    target_compile_definitions(envmap_cli_tests PRIVATE ENVMAP_BENCH_TOOL="$<TARGET_FILE:envmap_bench_tool>")
    add_dependencies(envmap_cli_tests envmap_bench_tool)
  endif()
  gtest_discover_tests(envmap_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(ENVMAP_FUZZ)
  add_subdirectory(fuzz)
endif()

# Layer rules on #include lines (cmake/CheckLayers.cmake): infrastructure (src/gl, src/embree)
# includes no feature folder; the math headers (include/envmap/mapping) only mapping/, GLM, std.
add_test(NAME layers.include_rules
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
