// envmap info FILE: what a map file holds — format, layout, size, conventions, statistics.
#include "cli.h"
#include "options.h"

#include <envmap/gpu.h>
#include <envmap/io.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>

namespace envmap::cli {

namespace {

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"json", false, "print as JSON"},
        {"gpu", false, "describe the GPU back-end instead of a file (EGL vendor, GL renderer and version)"},
        {"help", false, "this text"},
    };
    for (auto& o : readOptionSpecs()) s.push_back(o);
    return s;
}

}  // namespace

int cmdInfo(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap info FILE [options]",
                               "Describe an environment map file: format, layout, size, texel grid,\n"
                               "colour space, and per-channel min/max/mean with the NaN/Inf count.",
                               sp);
        return kOk;
    }
    if (a.has("gpu")) {
        const GpuInfo g = gpuInfo();
        if (a.has("json")) {
            printJson({{"built", g.built}, {"available", g.available}, {"reason", g.reason}, {"platform", g.platform},
                       {"device", g.device}, {"egl_vendor", g.eglVendor}, {"egl_version", g.eglVersion},
                       {"gl_vendor", g.glVendor}, {"gl_renderer", g.glRenderer}, {"gl_version", g.glVersion},
                       {"glsl_version", g.glslVersion}, {"max_texture_size", g.maxTextureSize}});
        } else if (g.available) {
            std::cout << "GPU back-end: available\n  EGL:      " << g.eglVendor << " " << g.eglVersion << " (platform "
                      << g.platform << (g.device.empty() ? "" : ", device " + g.device) << ")\n  GL:       "
                      << g.glVendor << ", " << g.glRenderer << "\n  version:  " << g.glVersion << ", GLSL "
                      << g.glslVersion << "\n  textures: up to " << g.maxTextureSize << " texels\n";
        } else {
            std::cout << "GPU back-end: " << (g.built ? "unavailable" : "not built") << "\n  " << g.reason << "\n";
        }
        return g.available ? kOk : kUnsupported;
    }
    if (a.positional().size() != 1) throw Error(Error::Kind::Usage, "info needs exactly one FILE");
    const std::string& path = a.positional()[0];
    FileInfo fi;
    const EnvMap m = readEnvMap(path, readOptionsFrom(a), &fi);

    const int c = m.channels();
    std::vector<double> mn(c, std::numeric_limits<double>::infinity()), mx(c, -std::numeric_limits<double>::infinity()),
        sum(c, 0.0);
    std::vector<std::int64_t> finite(c, 0);
    std::int64_t nan = 0, inf = 0;
    const auto& px = m.storage().pixels();
    for (std::size_t i = 0; i < px.size(); ++i) {
        const float v = px[i];
        const int k = int(i % c);
        if (std::isnan(v)) { ++nan; continue; }
        if (std::isinf(v)) { ++inf; continue; }
        mn[k] = std::min(mn[k], double(v));
        mx[k] = std::max(mx[k], double(v));
        sum[k] += v;
        ++finite[k];
    }
    static const char* names[] = {"R", "G", "B", "A"};

    if (a.has("json")) {
        nlohmann::json j;
        j["path"] = path;
        j["file_format"] = fi.fileFormat;
        j["pixel_type"] = fi.pixelType;
        j["colorspace"] = fi.colorspace;
        j["format"] = toString(m.format());
        j["layout"] = toString(m.layout());
        j["size"] = m.size();
        j["face_width"] = m.faceWidth();
        j["face_height"] = m.faceHeight();
        j["faces"] = m.faceCount();
        j["grid"] = toString(m.grid());
        j["channels"] = c;
        j["exr_envmap"] = fi.exrEnvmap;
        j["nan"] = nan;
        j["inf"] = inf;
        for (int k = 0; k < c; ++k) {
            const std::string n = c == 1 ? "Y" : names[k];
            j["stats"][n] = {{"min", finite[k] ? mn[k] : 0.0},
                             {"max", finite[k] ? mx[k] : 0.0},
                             {"mean", finite[k] ? sum[k] / double(finite[k]) : 0.0}};
        }
        printJson(j);
        return kOk;
    }
    std::cout << path << "\n"
              << "  file:     " << fi.fileFormat << ", " << fi.width << "x" << fi.height << ", " << fi.channels
              << " channels, " << fi.pixelType << ", colour space " << fi.colorspace << "\n"
              << "  map:      " << toString(m.format()) << ", layout " << toString(m.layout()) << ", size "
              << m.size() << " (" << m.faceCount() << " face" << (m.faceCount() > 1 ? "s" : "") << " of "
              << m.faceWidth() << "x" << m.faceHeight() << ")\n"
              << "  grid:     " << toString(m.grid())
              << (m.grid() == Grid::Node ? " (texel centres on the boundary, OpenEXR envmap)"
                                         : " (texel edges on the boundary, OpenGL)")
              << "\n";
    if (!fi.exrEnvmap.empty()) std::cout << "  envmap:   " << fi.exrEnvmap << " (OpenEXR attribute)\n";
    std::cout << std::setprecision(6);
    for (int k = 0; k < c; ++k)
        std::cout << "  " << (c == 1 ? "Y" : names[k]) << ":        min " << (finite[k] ? mn[k] : 0.0) << "  max "
                  << (finite[k] ? mx[k] : 0.0) << "  mean " << (finite[k] ? sum[k] / double(finite[k]) : 0.0)
                  << "\n";
    std::cout << "  NaN/Inf:  " << nan << " NaN, " << inf << " Inf\n";
    return kOk;
}

}  // namespace envmap::cli
