# Layer rules of libenvmap (docs/architecture.md), checked on the #include lines:
#   * infrastructure (libenvmap/src/gl/, libenvmap/src/embree/) includes no feature:
#     nothing from src/bake/, src/preview/, src/convert/, src/ibl/ (features include infrastructure,
#     never the reverse);
#   * the math layer (libenvmap/include/envmap/mapping/) includes only mapping/ headers, GLM,
#     the standard library and the generated export macro (envmap/export.h);
#   * the data layer (images, maps, layouts, the format registry, modes, errors) includes no
#     algorithm, feature or back-end header (no sampler.h, convert.h, analyze.h, io.h, ...);
#   * the sampler includes no conversion, analysis or feature header;
#   * public headers include no dependency (OpenImageIO, OpenEXR, OpenColorIO, EGL, GL,
#     Embree) and nothing from src/;
#   * the library includes nothing from tools/, tests/ or bench/ (the product apart from its
#     proof);
#   * OpenImageIO is included only by its module, libenvmap/src/oiio/module.cpp.
# Run by ctest (tests/CMakeLists.txt, test "layers.include_rules"):
#   cmake -DROOT=<source dir> -P cmake/CheckLayers.cmake
# Fails (FATAL_ERROR) listing every file:line that breaks a rule.
if(NOT ROOT)
  message(FATAL_ERROR "CheckLayers: pass -DROOT=<source dir>")
endif()
set(broken)

function(envmap_includes file out)
  file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include")
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

file(GLOB infra "${ROOT}/libenvmap/src/gl/*" "${ROOT}/libenvmap/src/embree/*")
foreach(f IN LISTS infra)
  file(RELATIVE_PATH rel "${ROOT}" "${f}")
  envmap_includes("${f}" lines)
  foreach(l IN LISTS lines)
    if(l MATCHES "#[ \t]*include[ \t]*[\"<](bake|preview|convert|ibl)/")
      list(APPEND broken "${rel}: infrastructure includes a feature: ${l}")
    endif()
  endforeach()
endforeach()

file(GLOB math "${ROOT}/libenvmap/include/envmap/mapping/*")
foreach(f IN LISTS math)
  file(RELATIVE_PATH rel "${ROOT}" "${f}")
  envmap_includes("${f}" lines)
  foreach(l IN LISTS lines)
    if(l MATCHES "#[ \t]*include[ \t]*\"envmap/mapping/[^\"/]+\"")
    elseif(l MATCHES "#[ \t]*include[ \t]*\"envmap/export\\.h\"")
    elseif(l MATCHES "#[ \t]*include[ \t]*<glm/[^>]+>")
    elseif(l MATCHES "#[ \t]*include[ \t]*<[a-z_]+>")  # the standard library: no extension, no folder
    else()
      list(APPEND broken "${rel}: the math layer may include only mapping/, GLM, the standard library and envmap/export.h: ${l}")
    endif()
  endforeach()
endforeach()

# (file globs, forbidden include pattern, rule) of the other layers.
set(dataFiles image envmap layout formats modes error filter parallel features convention)
set(data)
foreach(n IN LISTS dataFiles)
  list(APPEND data "${ROOT}/libenvmap/include/envmap/${n}.h" "${ROOT}/libenvmap/src/${n}.cpp")
endforeach()
set(upper "envmap/(sampler|convert|analyze|io|bake|scene|preview|gpu|plot|ibl)\\.h")
function(envmap_forbid files pattern rule)
  foreach(f IN LISTS files)
    if(NOT EXISTS "${f}")
      continue()
    endif()
    file(RELATIVE_PATH rel "${ROOT}" "${f}")
    envmap_includes("${f}" lines)
    foreach(l IN LISTS lines)
      if(l MATCHES "#[ \t]*include[ \t]*[\"<]${pattern}")
        set(broken ${broken} "${rel}: ${rule}: ${l}")
      endif()
    endforeach()
  endforeach()
  set(broken "${broken}" PARENT_SCOPE)
endfunction()
envmap_forbid("${data}" "${upper}" "the data layer includes an upper layer")
envmap_forbid("${ROOT}/libenvmap/include/envmap/sampler.h;${ROOT}/libenvmap/src/sampler.cpp"
              "envmap/(convert|analyze|io|bake|scene|preview|gpu|plot|ibl)\\.h" "the sampler includes an upper layer")
file(GLOB_RECURSE public "${ROOT}/libenvmap/include/*.h")
envmap_forbid("${public}" "(OpenImageIO|OpenEXR|Imath|OpenColorIO|EGL|GL|embree3)/" "a public header includes a dependency")
envmap_forbid("${public}" "(gl|embree|io|bake|preview|convert|ibl)/" "a public header includes the library's sources")
file(GLOB_RECURSE lib "${ROOT}/libenvmap/*.h" "${ROOT}/libenvmap/*.cpp")
envmap_forbid("${lib}" "(\\.\\./)*(tools|tests|bench|support)/" "the library includes the tools, tests or benchmarks")
# OpenImageIO only in its module (src/oiio/module.cpp, loaded on first use): the library
# itself never links it.
set(libNotModule "${lib}")
list(REMOVE_ITEM libNotModule "${ROOT}/libenvmap/src/oiio/module.cpp")
envmap_forbid("${libNotModule}" "OpenImageIO/" "OpenImageIO outside its module src/oiio/module.cpp")

list(LENGTH infra ni)
list(LENGTH math nm)
if(ni EQUAL 0 OR nm EQUAL 0)
  message(FATAL_ERROR "CheckLayers: no files under ${ROOT}/libenvmap/src/{gl,embree} or include/envmap/mapping")
endif()
if(broken)
  list(JOIN broken "\n  " text)
  message(FATAL_ERROR "Layer rules broken:\n  ${text}")
endif()
message(STATUS "Layer rules hold (${ni} infrastructure files, ${nm} math headers)")
