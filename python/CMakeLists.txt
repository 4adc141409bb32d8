# The Python module `envmap` (docs/python.md): pybind11 bindings of the public API, one
# extension module built into build/python/ (importable with PYTHONPATH=build/python) beside
# its type stubs envmap.pyi, and installed into ENVMAP_PYTHON_INSTALL_DIR of the prefix.
#
# The module links the shipped library `envmap`: libenvmap.so in a shared build (found through
# an $ORIGIN-relative RUNPATH once installed), or libenvmap.a linked in, whose objects must
# then be position-independent code.
set_target_properties(envmap_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)

# NO_EXTRAS: no LTO or stripping; the module is a thin layer over the library.
pybind11_add_module(envmap_python MODULE NO_EXTRAS module.cpp)
set_target_properties(envmap_python PROPERTIES OUTPUT_NAME envmap
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(envmap_python PRIVATE envmap envmap_warnings)
# The stubs beside the module, as PEP 561 places them for a single-file module.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/envmap.pyi
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/envmap.pyi ${PROJECT_BINARY_DIR}/python/envmap.pyi
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/envmap.pyi VERBATIM)
add_custom_target(envmap_python_stubs ALL DEPENDS ${PROJECT_BINARY_DIR}/python/envmap.pyi)
add_dependencies(envmap_python envmap_python_stubs)

if(ENVMAP_INSTALL)
  # Debian's layout: PREFIX/lib/python3/dist-packages, which /usr/bin/python3 searches for
  # PREFIX = /usr; elsewhere put it on PYTHONPATH (or set this to a site-packages folder
  # relative to the prefix, e.g. lib/python3.11/site-packages).
  set(ENVMAP_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
      "Where the Python module is installed, relative to the prefix")
  file(RELATIVE_PATH _lib_from_python /${ENVMAP_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
  # A shared libenvmap.so, and in either build libenvmap_oiio.so (dlopen()ed by the object
  # holding the library: here the module itself when libenvmap is static), in the lib folder.
  set_target_properties(envmap_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_lib_from_python}")
  install(TARGETS envmap_python LIBRARY DESTINATION ${ENVMAP_PYTHON_INSTALL_DIR} COMPONENT python)
  install(FILES envmap.pyi DESTINATION ${ENVMAP_PYTHON_INSTALL_DIR} COMPONENT python)
endif()
