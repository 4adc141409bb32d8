# Layer rules of libenvmap (docs/architecture.md), checked on the #include lines:
#   * infrastructure (libenvmap/src/gl/, libenvmap/src/embree/) includes no feature:
#     nothing from src/bake/, src/preview/, src/convert/ (features include infrastructure,
#     never the reverse);
#   * the math layer (libenvmap/include/envmap/mapping/) includes only mapping/ headers, GLM
#     and the standard library.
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
    if(l MATCHES "#[ \t]*include[ \t]*[\"<](bake|preview|convert)/")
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
    elseif(l MATCHES "#[ \t]*include[ \t]*<glm/[^>]+>")
    elseif(l MATCHES "#[ \t]*include[ \t]*<[a-z_]+>")  # the standard library: no extension, no folder
    else()
      list(APPEND broken "${rel}: the math layer may include only mapping/, GLM and the standard library: ${l}")
    endif()
  endforeach()
endforeach()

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
