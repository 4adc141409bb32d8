#include "gl/shader.h"

#include "envmap/error.h"
#include "shared_constants.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace envmap::gpu {

std::string ProgramDesc::key() const {
    std::string k;
    for (const auto& s : stages) k += std::to_string(s.type) + ":" + s.file + ";";
    for (const auto& [n, v] : defines) k += n + "=" + v + ";";
    return k;
}

std::string shaderDir() {
    if (const char* e = std::getenv("ENVMAP_SHADER_DIR"); e && *e) return e;
    return {};
}

std::string shaderOrigin() {
    const std::string dir = shaderDir();
    return dir.empty() ? std::string("embedded shaders/") : dir + "/";
}

namespace {

std::string readFile(const std::string& dir, const std::string& name, const std::string& includedFrom) {
    const std::string from = includedFrom.empty() ? "" : " (included from " + includedFrom + ")";
    // Not a file of shaders/: made from the C++ constants of this build, wherever the rest comes from.
    if (name == kSharedConstantsFile) return shared::sharedConstantsGlsl();
    if (dir.empty()) {
        for (std::size_t i = 0; i < kEmbeddedShaderCount; ++i)
            if (name == kEmbeddedShaders[i].path) return kEmbeddedShaders[i].text;
        throw Error(Error::Kind::Internal, "GPU: no shader " + name + " among the embedded shaders" + from);
    }
    const std::string path = dir + "/" + name;
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(Error::Kind::Input, "GPU: cannot read shader " + path + from +
                                            "; ENVMAP_SHADER_DIR must name a folder laid out like shaders/ "
                                            "(unset it to use the embedded shaders)");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Appends `name` to out, replacing #include "x" lines. Each file is included once.
void expand(const std::string& dir, const std::string& name, const std::string& from, ShaderText& out,
            std::vector<std::string>& stack) {
    for (const auto& f : stack)
        if (f == name) throw Error(Error::Kind::Input, "GPU: shader include cycle through " + name);
    for (const auto& f : out.files)
        if (f == name) return;
    const std::string src = readFile(dir, name, from);
    const int index = int(out.files.size());
    out.files.push_back(name);
    stack.push_back(name);
    std::istringstream lines(src);
    std::string line;
    int lineNo = 0;
    out.text += "#line 1 " + std::to_string(index) + "\n";
    while (std::getline(lines, line)) {
        ++lineNo;
        const auto p = line.find_first_not_of(" \t");
        if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
            const auto a = line.find('"', p), b = line.rfind('"');
            if (a == std::string::npos || b <= a)
                throw Error(Error::Kind::Input,
                            "GPU: shader " + name + " line " + std::to_string(lineNo) + ": expected #include \"file\"");
            expand(dir, line.substr(a + 1, b - a - 1), name, out, stack);
            out.text += "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
            continue;
        }
        out.text += line;
        out.text += '\n';
    }
    stack.pop_back();
}

std::string legend(const std::vector<std::string>& files) {
    std::string s = "source strings:";
    for (std::size_t i = 0; i < files.size(); ++i) s += " " + std::to_string(i) + " = " + files[i] + (i + 1 < files.size() ? "," : "");
    return s;
}

const char* stageName(GLenum t) {
    switch (t) {
        case GL_VERTEX_SHADER: return "vertex";
        case GL_FRAGMENT_SHADER: return "fragment";
        case GL_GEOMETRY_SHADER: return "geometry";
        case GL_COMPUTE_SHADER: return "compute";
        default: return "shader";
    }
}

}  // namespace

ShaderText loadShaderText(const std::string& file, const std::vector<std::pair<std::string, std::string>>& defines) {
    ShaderText t;
    t.text = "#version 450 core\n";
    for (const auto& [n, v] : defines) t.text += "#define " + n + " " + v + "\n";
    std::vector<std::string> stack;
    expand(shaderDir(), file, "", t, stack);
    return t;
}

Program buildProgram(const ProgramDesc& desc) {
    const GlApi& g = gl();
    std::vector<Shader> shaders;
    std::vector<std::string> allFiles;
    Program prog(g.CreateProgram());
    if (!prog) throw Error(Error::Kind::Internal, "GPU: glCreateProgram failed");
    for (const auto& st : desc.stages) {
        const ShaderText t = loadShaderText(st.file, desc.defines);
        Shader sh(g.CreateShader(st.type));
        if (!sh) throw Error(Error::Kind::Internal, std::string("GPU: glCreateShader failed for ") + st.file);
        const char* text = t.text.c_str();
        g.ShaderSource(sh.id(), 1, &text, nullptr);
        g.CompileShader(sh.id());
        GLint ok = 0, len = 0;
        g.GetShaderiv(sh.id(), GL_COMPILE_STATUS, &ok);
        if (!ok) {
            g.GetShaderiv(sh.id(), GL_INFO_LOG_LENGTH, &len);
            std::string log(std::size_t(len > 0 ? len : 1), '\0');
            g.GetShaderInfoLog(sh.id(), len, nullptr, log.data());
            std::string defs;
            for (const auto& [n, v] : desc.defines) defs += " " + n + "=" + v;
            throw Error(Error::Kind::Internal, "GPU: " + std::string(stageName(st.type)) + " shader " + shaderOrigin() +
                                                   st.file + " failed to compile (variant:" + defs + "; " +
                                                   legend(t.files) + "):\n" + log.c_str());
        }
        g.AttachShader(prog.id(), sh.id());
        for (const auto& f : t.files) allFiles.push_back(f);
        shaders.push_back(std::move(sh));
    }
    g.LinkProgram(prog.id());
    GLint ok = 0, len = 0;
    g.GetProgramiv(prog.id(), GL_LINK_STATUS, &ok);
    for (const auto& sh : shaders) g.DetachShader(prog.id(), sh.id());
    if (!ok) {
        g.GetProgramiv(prog.id(), GL_INFO_LOG_LENGTH, &len);
        std::string log(std::size_t(len > 0 ? len : 1), '\0');
        g.GetProgramInfoLog(prog.id(), len, nullptr, log.data());
        std::string files;
        for (const auto& st : desc.stages) files += (files.empty() ? "" : " + ") + st.file;
        throw Error(Error::Kind::Internal, "GPU: program " + files + " failed to link:\n" + log.c_str());
    }
    checkGl("shader compilation");
    return prog;
}

}  // namespace envmap::gpu
