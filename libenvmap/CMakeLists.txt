# The library. Folders are features or infrastructure (docs/architecture.md):
#   src/*.cpp, src/io/       core: images, layouts, CPU conversion, analysis, file access (OCIO optional)
#   src/convert/             conversion: CPU and GPU (convert/gl.cpp)
#   src/bake/                baking: scenes, shading, bake(); the Embree baker (bake/embree.cpp),
#                            the raster baker (bake/raster_gl.cpp)
#   src/preview/             preview: CPU renderer, GPU renderer (preview/gl.cpp), Embree mesh
#                            queries (preview/embree.cpp)
#   src/ibl/                 prefiltered lighting: GGX specular chains (CPU, and GPU in specular_gl.cpp),
#                            irradiance, SH, DFG and sheen tables, sun extraction
#   src/gl/                  infrastructure: EGL context, GL loader, RAII resources, shaders,
#                            the padded-source upload
#   src/embree/              infrastructure: Embree triangle upload (header only)
#   src/simd/                infrastructure: SIMD row kernels (Highway when found, else scalar)
#   src/oiio/                the OpenImageIO module libenvmap_oiio.so (module.cpp: every file
#                            format but OpenEXR, plot and sheet drawing) and its loader (load.cpp)
# A source's back-end follows from its name, not its folder:
#   src/gl/*, gl.cpp, *_gl.cpp              need ENVMAP_HAS_GL
#   src/embree/*, embree.cpp, *_embree.cpp  need ENVMAP_HAS_EMBREE
#   everything else                         always; stubs (gl_stub.cpp, preview/stubs.cpp and
#                                           the #if blocks of bake/bake.cpp) stand in for a
#                                           missing back-end
file(GLOB_RECURSE ENVMAP_ALL_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} src/*.cpp)
set(ENVMAP_CORE_SOURCES)
set(ENVMAP_GL_SOURCES)
set(ENVMAP_EMBREE_SOURCES)
foreach(_src IN LISTS ENVMAP_ALL_SOURCES)
  get_filename_component(_name ${_src} NAME)
  if(_src STREQUAL "src/oiio/module.cpp")
    continue()  # the module below
  elseif(_src MATCHES "^src/gl/" OR _name MATCHES "^(.*_)?gl\\.cpp$")
    list(APPEND ENVMAP_GL_SOURCES ${_src})
  elseif(_src MATCHES "^src/embree/" OR _name MATCHES "^(.*_)?embree\\.cpp$")
    list(APPEND ENVMAP_EMBREE_SOURCES ${_src})
  else()
    list(APPEND ENVMAP_CORE_SOURCES ${_src})
  endif()
endforeach()

# The sources are compiled once (envmap_objects) into the shipped library `envmap` (static, or
# shared with BUILD_SHARED_LIBS: versioned SONAME, only the ENVMAP_API symbols of
# include/envmap/ exported, envmap/export.h generated below) and, in a shared build, into the
# static `envmap_internal` as well: the tests and envmap-bench reach the library's internals
# (src/), which the shared library hides. In a static build envmap_internal is `envmap`.
# OpenEXR, OpenColorIO, Embree and dl are private: a shared `envmap` does not expose them,
# a static one carries them as link-only dependencies (cmake/envmapConfig.cmake.in).
include(GenerateExportHeader)
set(ENVMAP_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
add_library(envmap_objects OBJECT ${ENVMAP_CORE_SOURCES})
set_target_properties(envmap_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
if(BUILD_SHARED_LIBS)
  set_target_properties(envmap_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
target_include_directories(envmap_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${ENVMAP_GENERATED_INCLUDE}
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenEXR files are read and written through OpenEXR itself (src/io/exr.cpp); OpenImageIO is
# not linked: it lives in the module libenvmap_oiio.so, dlopen()ed on first use (src/oiio/),
# because its dependencies cost ~0.4 s at every process start.
target_link_libraries(envmap_objects PUBLIC glm::glm Threads::Threads
  PRIVATE envmap_warnings OpenEXR::OpenEXR ${CMAKE_DL_LIBS})
target_compile_definitions(envmap_objects PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE ENVMAP_VERSION="${PROJECT_VERSION}")
if(BUILD_SHARED_LIBS)
  target_compile_definitions(envmap_objects PRIVATE envmap_EXPORTS)
else()
  target_compile_definitions(envmap_objects PUBLIC ENVMAP_STATIC_DEFINE)
endif()
set(ENVMAP_PRIVATE_LIBS OpenEXR::OpenEXR ${CMAKE_DL_LIBS})

add_library(envmap $<TARGET_OBJECTS:envmap_objects>)
add_library(envmap::envmap ALIAS envmap)
set_target_properties(envmap PROPERTIES LINKER_LANGUAGE CXX VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME envmap)
generate_export_header(envmap BASE_NAME ENVMAP EXPORT_MACRO_NAME ENVMAP_API
  EXPORT_FILE_NAME ${ENVMAP_GENERATED_INCLUDE}/envmap/export.h)
set(ENVMAP_EXPORT_HEADER ${ENVMAP_GENERATED_INCLUDE}/envmap/export.h PARENT_SCOPE)  # installed by cmake/Install.cmake
if(BUILD_SHARED_LIBS)
  add_library(envmap_internal STATIC $<TARGET_OBJECTS:envmap_objects>)
  set_target_properties(envmap_internal PROPERTIES LINKER_LANGUAGE CXX)
  set(ENVMAP_LIBRARIES envmap envmap_internal)
else()
  add_library(envmap_internal ALIAS envmap)
  set(ENVMAP_LIBRARIES envmap)
endif()
foreach(_lib IN LISTS ENVMAP_LIBRARIES)
  target_include_directories(${_lib} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${ENVMAP_GENERATED_INCLUDE}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${_lib} PUBLIC glm::glm Threads::Threads)
  target_compile_definitions(${_lib} PUBLIC GLM_FORCE_XYZW_ONLY)
endforeach()
if(NOT BUILD_SHARED_LIBS)
  target_compile_definitions(envmap PUBLIC ENVMAP_STATIC_DEFINE)  # ENVMAP_API empty (envmap/export.h)
endif()

# build/lib/libenvmap_oiio.so, found from the executable as ../lib/ (src/oiio/load.cpp).
add_library(envmap_oiio MODULE src/oiio/module.cpp)
set_target_properties(envmap_oiio PROPERTIES OUTPUT_NAME envmap_oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib CXX_VISIBILITY_PRESET hidden)
target_include_directories(envmap_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(envmap_oiio PRIVATE envmap_warnings OpenImageIO::OpenImageIO)
# Whatever loads the library may load the module: build it with the library.
add_dependencies(envmap envmap_oiio)

if(ENVMAP_HAS_OCIO)
  target_link_libraries(envmap_objects PRIVATE OpenColorIO::OpenColorIO)
  list(APPEND ENVMAP_PRIVATE_LIBS OpenColorIO::OpenColorIO)
  target_compile_definitions(envmap_objects PRIVATE ENVMAP_HAS_OCIO=1)
  # data/ocio/config.ocio is compiled into the library (cmake/EmbedText.cmake; it names no LUT
  # files); ENVMAP_OCIO_CONFIG still overrides it at run time.
  set(ENVMAP_OCIO_CONFIG_FILE ${PROJECT_SOURCE_DIR}/data/ocio/config.ocio)
  set(ENVMAP_EMBEDDED_OCIO ${CMAKE_CURRENT_BINARY_DIR}/embedded_ocio_config.cpp)
  add_custom_command(OUTPUT ${ENVMAP_EMBEDDED_OCIO}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${ENVMAP_OCIO_CONFIG_FILE} -DOUTPUT=${ENVMAP_EMBEDDED_OCIO}
            -DSYMBOL=kEmbeddedOcioConfig -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${ENVMAP_OCIO_CONFIG_FILE} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding the OpenColorIO config"
    VERBATIM)
  target_sources(envmap_objects PRIVATE ${ENVMAP_EMBEDDED_OCIO})
endif()
if(ENVMAP_HAS_GL)
  target_sources(envmap_objects PRIVATE ${ENVMAP_GL_SOURCES})
  # GL/EGL are loaded at run time (dlopen) so that a CPU-only run never touches them;
  # the headers come from the system, no link-time dependency on libEGL/libGL.
  list(APPEND ENVMAP_PRIVATE_LIBS ${CMAKE_DL_LIBS})
  target_include_directories(envmap_objects PRIVATE ${OPENGL_INCLUDE_DIR} ${OPENGL_EGL_INCLUDE_DIRS})
  target_compile_definitions(envmap_objects PRIVATE ENVMAP_HAS_GL=1)
  # The GLSL sources are compiled into the library (cmake/EmbedShaders.cmake), regenerated
  # whenever a file under shaders/ changes; ENVMAP_SHADER_DIR still overrides them at run time.
  file(GLOB_RECURSE ENVMAP_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl
       ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.geom
       ${PROJECT_SOURCE_DIR}/shaders/*.comp)
  set(ENVMAP_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
  add_custom_command(OUTPUT ${ENVMAP_EMBEDDED_SHADERS}
    COMMAND ${CMAKE_COMMAND} -DSHADER_ROOT=${PROJECT_SOURCE_DIR}/shaders -DOUTPUT=${ENVMAP_EMBEDDED_SHADERS}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
    DEPENDS ${ENVMAP_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
    COMMENT "Embedding the GLSL shaders"
    VERBATIM)
  target_sources(envmap_objects PRIVATE ${ENVMAP_EMBEDDED_SHADERS})
endif()
if(ENVMAP_HAS_EMBREE)
  target_sources(envmap_objects PRIVATE ${ENVMAP_EMBREE_SOURCES})
  target_link_libraries(envmap_objects PRIVATE embree)
  list(APPEND ENVMAP_PRIVATE_LIBS embree)
  target_compile_definitions(envmap_objects PRIVATE ENVMAP_HAS_EMBREE=1)
endif()
if(ENVMAP_HAS_HWY)
  # src/simd/: Highway compiles each kernel for several instruction sets and picks one per
  # CPU at run time (HWY_DYNAMIC_DISPATCH), so the binary stays portable.
  target_link_libraries(envmap_objects PRIVATE hwy::hwy)
  list(APPEND ENVMAP_PRIVATE_LIBS hwy::hwy)
  target_compile_definitions(envmap_objects PRIVATE ENVMAP_HAS_HWY=1)
endif()
# The SIMD kernels give the scalar functions' results to the bit only if no product and sum
# is fused into one rounding (FMA) that the scalar code does not make.
file(GLOB ENVMAP_SIMD_SOURCES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} src/simd/*.cpp)
set_source_files_properties(${ENVMAP_SIMD_SOURCES} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
foreach(_lib IN LISTS ENVMAP_LIBRARIES)
  target_link_libraries(${_lib} PRIVATE ${ENVMAP_PRIVATE_LIBS})
endforeach()
