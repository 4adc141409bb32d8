# libFuzzer targets (clang only; scripts/fuzz configures build-fuzz with clang++ and
# ENVMAP_SANITIZE=address,undefined, builds these and runs each for FUZZ_SECONDS).
#   fuzz_read_envmap   readEnvMap on EXR / HDR / PNG / TIFF files, tagged or not
#   fuzz_layout        detectLayout, unpackLayout/packLayout, sampler lookups
#   fuzz_scene_obj     OBJ + MTL through loadScene
#   fuzz_scene_gltf    glTF / GLB through loadScene
# Seeds: corpus/<target>/. Crashes found become files in tests/data/regress/, replayed by
# tests/unit/test_regress.cpp in the ordinary suite.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "ENVMAP_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++); no fuzz targets")
  return()
endif()

# Coverage instrumentation for the library itself, not only the harness.
target_compile_options(envmap_objects PRIVATE -fsanitize=fuzzer-no-link)

foreach(t read_envmap layout scene_obj scene_gltf)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE envmap envmap_warnings)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_read_envmap PRIVATE OpenImageIO::OpenImageIO)
