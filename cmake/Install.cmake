# Install rules (ENVMAP_INSTALL): the library, its headers (with the generated envmap/export.h),
# the envmap tool and its man page, the CMake package envmap::envmap and envmap.pc.
#   cmake --install build --prefix P
#   P/lib/cmake/envmap/envmapConfig.cmake     find_package(envmap) -> envmap::envmap
#   P/lib/pkgconfig/envmap.pc                 pkg-config --cflags --libs envmap
# Nothing from data/ or shaders/ is installed: the OCIO config and the shaders are compiled
# into the library, so an installed envmap runs without the source tree.
include(CMakePackageConfigHelpers)
set(ENVMAP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/envmap)
get_target_property(ENVMAP_LIBRARY_TYPE envmap TYPE)
if(ENVMAP_LIBRARY_TYPE STREQUAL "STATIC_LIBRARY")
  set(ENVMAP_STATIC ON)
else()
  set(ENVMAP_STATIC OFF)
endif()

# The tool finds a shared libenvmap in ../lib of wherever the prefix is moved to.
if(NOT ENVMAP_STATIC)
  file(RELATIVE_PATH _lib_from_bin /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
  set_target_properties(envmap_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${_lib_from_bin}")
endif()

install(TARGETS envmap EXPORT envmapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT devel
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libenvmap/include/envmap
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel FILES_MATCHING PATTERN "*.h")
install(FILES ${ENVMAP_EXPORT_HEADER} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/envmap COMPONENT devel)
install(TARGETS envmap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
# OpenImageIO's module, loaded at run time from the library's folder (or ../lib of the tool).
install(TARGETS envmap_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)

# envmap.1 from the built tool's --help (cmake/ManPage.cmake), rebuilt with the tool.
set(ENVMAP_MAN_PAGE ${PROJECT_BINARY_DIR}/man/envmap.1)
add_custom_command(OUTPUT ${ENVMAP_MAN_PAGE}
  COMMAND ${CMAKE_COMMAND} -DENVMAP=$<TARGET_FILE:envmap_cli> -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${ENVMAP_MAN_PAGE} -P ${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake
  DEPENDS envmap_cli ${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake
  COMMENT "Writing the envmap(1) man page from envmap --help"
  VERBATIM)
add_custom_target(envmap_man ALL DEPENDS ${ENVMAP_MAN_PAGE})
install(FILES ${ENVMAP_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)

install(EXPORT envmapTargets NAMESPACE envmap:: DESTINATION ${ENVMAP_CMAKE_DIR} COMPONENT devel)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/envmapConfig.cmake.in
  ${PROJECT_BINARY_DIR}/envmapConfig.cmake INSTALL_DESTINATION ${ENVMAP_CMAKE_DIR})
# Same major version: a 1.x request accepts any 1.y >= 1.x, never 2.0 (the C++ API and ABI may
# change at a major version; libenvmap.so's SONAME carries the major version too).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/envmapConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/envmapConfig.cmake ${PROJECT_BINARY_DIR}/envmapConfigVersion.cmake
  DESTINATION ${ENVMAP_CMAKE_DIR} COMPONENT devel)

# pkg-config: glm.pc carries GLM's include path; the GLM_FORCE_XYZW_ONLY the headers need is
# ours. A static libenvmap.a lists its private back-ends for `pkg-config --static`. The prefix
# is found from the .pc file's own place, so a moved prefix still works.
file(RELATIVE_PATH ENVMAP_PC_PREFIX_FROM_PCDIR /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" ENVMAP_PC_PREFIX_FROM_PCDIR "${ENVMAP_PC_PREFIX_FROM_PCDIR}")
set(ENVMAP_PC_STATIC_CFLAGS "")
set(ENVMAP_PC_REQUIRES_PRIVATE "")
set(ENVMAP_PC_LIBS_PRIVATE "")
if(ENVMAP_STATIC)
  set(ENVMAP_PC_STATIC_CFLAGS " -DENVMAP_STATIC_DEFINE")
  set(ENVMAP_PC_REQUIRES_PRIVATE "OpenEXR")
  if(ENVMAP_HAS_OCIO)
    string(APPEND ENVMAP_PC_REQUIRES_PRIVATE " OpenColorIO")
  endif()
  if(ENVMAP_HAS_EMBREE)
    string(APPEND ENVMAP_PC_LIBS_PRIVATE " -lembree3")
  endif()
  if(ENVMAP_HAS_HWY)
    string(APPEND ENVMAP_PC_REQUIRES_PRIVATE " libhwy")
  endif()
  if(CMAKE_DL_LIBS)
    string(APPEND ENVMAP_PC_LIBS_PRIVATE " -l${CMAKE_DL_LIBS}")
  endif()
  string(APPEND ENVMAP_PC_LIBS_PRIVATE " -pthread")
  string(STRIP "${ENVMAP_PC_LIBS_PRIVATE}" ENVMAP_PC_LIBS_PRIVATE)
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/envmap.pc.in ${PROJECT_BINARY_DIR}/envmap.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/envmap.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT devel)
