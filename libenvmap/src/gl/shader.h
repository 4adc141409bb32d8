// GLSL loading: the shaders/ files compiled into the library at build time
// (cmake/EmbedShaders.cmake), or read from $ENVMAP_SHADER_DIR when it is set (shader work
// without a rebuild, tests of broken shaders); our own `#include "file"` (include-once,
// resolved against shaders/), variants selected by #defines, compile and link errors turned
// into envmap::Error with the file names and the driver's log.
//
// Shader files carry no #version line: the loader writes "#version 450 core", then the
// variant's #defines, then the files with #line directives. Source-string number k in a
// driver message is the k-th file of the legend appended to the error.
#pragma once

#include "gl/resources.h"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace envmap::gpu {

struct ShaderStage {
    GLenum type;       // GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER, ...
    std::string file;  // relative to shaders/, e.g. "convert.frag"
};

struct ProgramDesc {
    std::vector<ShaderStage> stages;
    std::vector<std::pair<std::string, std::string>> defines;  // name, value
    std::string key() const;  // identifies the variant (files and defines)
};

// "generated/constants.glsl": the #defines of libenvmap/src/shared_constants.h, served by the
// loader itself (also when $ENVMAP_SHADER_DIR is set), never read from a folder.
inline constexpr const char* kSharedConstantsFile = "generated/constants.glsl";

// Where shaders come from: $ENVMAP_SHADER_DIR if set, else "" (the embedded copies).
std::string shaderDir();
// For messages: the folder, or "embedded shaders/".
std::string shaderOrigin();

// The embedded files (generated embedded_shaders.cpp), paths relative to shaders/.
struct EmbeddedShader {
    const char* path;
    const char* text;
};
extern const EmbeddedShader kEmbeddedShaders[];
extern const std::size_t kEmbeddedShaderCount;

// The preprocessed source of one stage (after the #version line and defines), and the files
// it was assembled from, in source-string order. Throws Error(Input) for a missing file or
// an include cycle.
struct ShaderText {
    std::string text;
    std::vector<std::string> files;
};
ShaderText loadShaderText(const std::string& file, const std::vector<std::pair<std::string, std::string>>& defines);

// Compiles and links. Throws Error(Internal) with the file legend and the driver's log.
Program buildProgram(const ProgramDesc& desc);

}  // namespace envmap::gpu
