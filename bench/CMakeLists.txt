# Google Benchmark programs (bench/*.cpp -> envmap_bench). Results: bench/results/.
# The accuracy benchmark and verification reports are envmap-bench (accuracy/).
file(GLOB ENVMAP_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
if(ENVMAP_BENCH_SOURCES)
  add_executable(envmap_bench ${ENVMAP_BENCH_SOURCES})
  target_link_libraries(envmap_bench PRIVATE envmap_internal envmap_warnings benchmark::benchmark envmap_verify)
endif()

# The I/O-only reference of the whole-process benchmark (bench/process/run.py): OpenEXR alone
# reading a conversion's input and writing its output.
add_executable(envmap_exr_io_reference process/exr_io_reference.cpp)
target_link_libraries(envmap_exr_io_reference PRIVATE OpenEXR::OpenEXR)
set_target_properties(envmap_exr_io_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
