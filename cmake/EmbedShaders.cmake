# Writes OUTPUT, a C++ source holding every shader file under SHADER_ROOT as a raw string
# literal (libenvmap/src/gl/shader.h: kEmbeddedShaders), so that an installed envmap needs no
# shader folder. Run by libenvmap/CMakeLists.txt at build time whenever a shader changes:
#   cmake -DSHADER_ROOT=shaders -DOUTPUT=embedded_shaders.cpp -P cmake/EmbedShaders.cmake
file(GLOB_RECURSE files RELATIVE "${SHADER_ROOT}" "${SHADER_ROOT}/*.glsl" "${SHADER_ROOT}/*.vert"
     "${SHADER_ROOT}/*.frag" "${SHADER_ROOT}/*.geom" "${SHADER_ROOT}/*.comp")
list(SORT files)
set(delim "envmap_glsl")
set(out "// Generated from shaders/ by cmake/EmbedShaders.cmake at build time: do not edit.\n")
string(APPEND out "#include \"gl/shader.h\"\n\nnamespace envmap::gpu {\n\n")
string(APPEND out "const EmbeddedShader kEmbeddedShaders[] = {\n")
foreach(f IN LISTS files)
  file(READ "${SHADER_ROOT}/${f}" text)
  string(FIND "${text}" ")${delim}\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "EmbedShaders: ${f} contains the raw-string delimiter )${delim}\"")
  endif()
  string(APPEND out "    {\"${f}\", R\"${delim}(${text})${delim}\"},\n")
endforeach()
list(LENGTH files count)
string(APPEND out "};\nconst std::size_t kEmbeddedShaderCount = ${count};\n\n}  // namespace envmap::gpu\n")
# Rewrite only on change, so that an unchanged shader set recompiles nothing.
file(WRITE "${OUTPUT}.tmp" "${out}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
