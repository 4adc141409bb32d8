# Google Benchmark programs (bench/*.cpp -> envmap_bench). Results: bench/results/.
# The accuracy benchmark and verification reports are envmap-bench (accuracy/).
file(GLOB ENVMAP_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
if(ENVMAP_BENCH_SOURCES)
  add_executable(envmap_bench ${ENVMAP_BENCH_SOURCES})
  target_link_libraries(envmap_bench PRIVATE envmap_internal envmap_warnings benchmark::benchmark envmap_verify)
endif()
