# The library: layers are folders (see docs/architecture.md).
#   src/*.cpp         core: images, layouts, CPU conversion, analysis      (always)
#   src/io/*.cpp      OpenImageIO / OpenEXR / OpenColorIO file access        (always; OCIO optional)
#   src/gpu/*.cpp     EGL + OpenGL 4.5 back-end                              (ENVMAP_HAS_GL)
#   src/bake/*.cpp    scenes and the CPU (Embree) baker                      (scene loading always; Embree optional)
#   src/preview/*.cpp preview renderers
file(GLOB ENVMAP_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp src/io/*.cpp src/bake/*.cpp src/preview/*.cpp)
file(GLOB ENVMAP_GL_SOURCES CONFIGURE_DEPENDS src/gpu/*.cpp)
file(GLOB ENVMAP_EMBREE_SOURCES CONFIGURE_DEPENDS src/embree/*.cpp)

add_library(envmap STATIC ${ENVMAP_CORE_SOURCES})
target_include_directories(envmap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(envmap PUBLIC glm::glm Threads::Threads PRIVATE envmap_warnings OpenImageIO::OpenImageIO)
target_compile_definitions(envmap PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE ENVMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ENVMAP_VERSION="${PROJECT_VERSION}")

if(ENVMAP_HAS_OCIO)
  target_link_libraries(envmap PRIVATE OpenColorIO::OpenColorIO)
  target_compile_definitions(envmap PRIVATE ENVMAP_HAS_OCIO=1)
endif()
if(ENVMAP_HAS_GL)
  target_sources(envmap PRIVATE ${ENVMAP_GL_SOURCES})
  # GL/EGL are loaded at run time (dlopen) so that a CPU-only run never touches them;
  # the headers come from the system, no link-time dependency on libEGL/libGL.
  target_link_libraries(envmap PRIVATE ${CMAKE_DL_LIBS})
  target_include_directories(envmap PRIVATE ${OPENGL_INCLUDE_DIR} ${OPENGL_EGL_INCLUDE_DIRS})
  target_compile_definitions(envmap PRIVATE ENVMAP_HAS_GL=1)
endif()
if(ENVMAP_HAS_EMBREE)
  target_sources(envmap PRIVATE ${ENVMAP_EMBREE_SOURCES})
  target_link_libraries(envmap PRIVATE embree)
  target_compile_definitions(envmap PRIVATE ENVMAP_HAS_EMBREE=1)
endif()
