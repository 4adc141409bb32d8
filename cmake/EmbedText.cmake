# Writes OUTPUT, a C++ source defining `const char SYMBOL[]` (namespace envmap) with the text
# of INPUT as a raw string literal, so that the library needs no file of the source tree at
# run time. Run by libenvmap/CMakeLists.txt at build time whenever INPUT changes:
#   cmake -DINPUT=data/ocio/config.ocio -DOUTPUT=embedded_ocio_config.cpp -DSYMBOL=kEmbeddedOcioConfig
#         -P cmake/EmbedText.cmake
set(delim "envmap_text")
file(READ "${INPUT}" text)
string(FIND "${text}" ")${delim}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "EmbedText: ${INPUT} contains the raw-string delimiter )${delim}\"")
endif()
get_filename_component(name "${INPUT}" NAME)
set(out "// Generated from ${name} by cmake/EmbedText.cmake at build time: do not edit.\n")
string(APPEND out "namespace envmap {\n\nextern const char ${SYMBOL}[];\n")
string(APPEND out "const char ${SYMBOL}[] = R\"${delim}(${text})${delim}\";\n\n}  // namespace envmap\n")
# Rewrite only on change, so that an unchanged input recompiles nothing.
file(WRITE "${OUTPUT}.tmp" "${out}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
