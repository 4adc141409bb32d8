# Verification and benchmark code, apart from the shipped library and `envmap`:
#   envmap_verify       the truth the library is measured against: analytic environments
#                       (synthetic.h), the binary128 solid-angle reference
#                       (solid_angle_reference.h) and measureSolidAngleAccuracy; linked by the
#                       tests and envmap-bench
#   envmap_bench_peers  exrenvmap, ffmpeg v360, cmgen and the envmap CLI run as processes
#                       (bench_peers.h), and the scoring on each output's own grid
#                       (bench_score.h); linked by envmap-bench and the CLI tests
#   envmap-bench        accuracy, budget, ibl, solid-angle, stability-report (ENVMAP_BUILD_BENCH; needs no
#                       Google Benchmark)
add_library(envmap_verify STATIC solid_angle_accuracy.cpp)
target_include_directories(envmap_verify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(envmap_verify PUBLIC envmap_internal PRIVATE envmap_warnings)

add_library(envmap_bench_peers STATIC bench_peers.cpp bench_score.cpp)
target_include_directories(envmap_bench_peers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(envmap_bench_peers PUBLIC envmap_internal PRIVATE envmap_warnings)

if(ENVMAP_BUILD_BENCH)
  file(GLOB ENVMAP_BENCH_TOOL_SOURCES CONFIGURE_DEPENDS cmd_*.cpp)
  add_executable(envmap_bench_tool main.cpp ${ENVMAP_BENCH_TOOL_SOURCES})
  set_target_properties(envmap_bench_tool PROPERTIES OUTPUT_NAME envmap-bench)
  target_link_libraries(envmap_bench_tool PRIVATE envmap_verify envmap_bench_peers envmap_cli_common envmap_internal
    envmap_warnings)
  # stability-report shares the stability tests' cases (tests/support/stability_cases.h), whose
  # GLSL mapping probe uses the GL back-end's internals.
  target_include_directories(envmap_bench_tool PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/libenvmap/src)
  if(ENVMAP_HAS_GL)
    target_compile_definitions(envmap_bench_tool PRIVATE ENVMAP_HAS_GL=1)
  endif()
endif()
