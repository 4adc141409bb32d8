// envmap info FILE: what a map file holds — format, layout, size, conventions, statistics.
#include "cli.h"
#include "options.h"

#include <envmap/convention.h>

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
        {"quiet", false, "no warnings on the terminal"},
        {"gpu", false, "describe the GPU back-end instead of a file (EGL vendor, GL renderer and version)"},
        {"help", false, "this text"},
    };
    for (auto& o : readOptionSpecs()) s.push_back(o);
    s.push_back(inConventionOptionSpec());
    return s;
}

// envmap info --gpu: the GPU back-end's description; kUnsupported when it is unavailable.
int describeGpu(bool json) {
    const GpuInfo g = gpuInfo();
    if (json) {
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

// Per-channel min, max and mean of the finite values, and the NaN and Inf counts.
struct ChannelStats {
    int c;
    std::vector<double> mn, mx, sum;
    std::vector<std::int64_t> finite;
    std::int64_t nan = 0, inf = 0;

    explicit ChannelStats(const EnvMap& m)
        : c(m.channels()), mn(c, std::numeric_limits<double>::infinity()), mx(c, -std::numeric_limits<double>::infinity()),
          sum(c, 0.0), finite(c, 0) {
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
    }
    // A channel without finite values has none of these (null in JSON, "none" in text).
    bool any(int k) const { return finite[k] > 0; }
    double min(int k) const { return mn[k]; }
    double max(int k) const { return mx[k]; }
    double mean(int k) const { return sum[k] / double(finite[k]); }
    const char* name(int k) const {
        static const char* names[] = {"R", "G", "B", "A"};
        return c == 1 ? "Y" : names[k];
    }
};

void printInfoJson(const std::string& path, const FileInfo& fi, const EnvMap& m, const ChannelStats& st) {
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
    j["convention"] = std::string(modeName(m.convention()));
    j["channels"] = st.c;
    j["exr_envmap"] = fi.exrEnvmap;
    j["decided"] = decidedJson(fi);
    j["nan"] = st.nan;
    j["inf"] = st.inf;
    for (int k = 0; k < st.c; ++k) {
        auto& s = j["stats"][std::string(st.name(k))];
        s = {{"min", nullptr}, {"max", nullptr}, {"mean", nullptr}, {"finite", st.finite[k]}};
        if (st.any(k)) s.update({{"min", st.min(k)}, {"max", st.max(k)}, {"mean", st.mean(k)}});
    }
    printJson(j);
}

void printInfoText(const std::string& path, const FileInfo& fi, const EnvMap& m, const ChannelStats& st,
                   const ReadOptions& ro) {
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
    if (m.convention() != Convention::OpenGl)
        std::cout << "  convention: " << modeName(m.convention()) << " (" << conventionFacts(m.convention()).title
                  << "; a texel whose direction is p in mapping/" << toString(m.format()) << " holds our direction "
                  << requireConventionFormat(m.convention(), m.format()).texel.text() << " of p)\n";
    if (!fi.exrEnvmap.empty()) std::cout << "  envmap:   " << fi.exrEnvmap << " (OpenEXR attribute)\n";
    std::cout << "  decided:  " << decidedText(fi, m, ro) << "\n";
    std::cout << std::setprecision(6);
    for (int k = 0; k < st.c; ++k) {
        std::cout << "  " << st.name(k) << ":        ";
        if (st.any(k)) std::cout << "min " << st.min(k) << "  max " << st.max(k) << "  mean " << st.mean(k) << "\n";
        else std::cout << "no finite values\n";
    }
    std::cout << "  NaN/Inf:  " << st.nan << " NaN, " << st.inf << " Inf\n";
}

}  // namespace

std::vector<OptionSpec> infoOptions() { return spec(); }

int cmdInfo(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap info FILE [options]",
                               "Describe an environment map file: format, layout, size, texel grid,\n"
                               "colour space, how each was decided (option, tag, OpenEXR envmap attribute,\n"
                               "file name, aspect ratio, default), and per-channel min/max/mean with the\n"
                               "NaN/Inf count.",
                               sp);
        return kOk;
    }
    if (a.has("gpu")) return describeGpu(a.has("json"));
    if (a.positional().size() != 1) throw Error(Error::Kind::Usage, "info needs exactly one FILE");
    const std::string& path = a.positional()[0];
    FileInfo fi;
    chargeMemory(kInput, "reading " + path);
    const ReadOptions ro = readOptionsFrom(a);
    const EnvMap m = readInput(path, ro, a.has("quiet"), &fi);
    warnIfGuessed(path, fi, m, a.has("quiet"));
    const ChannelStats st(m);
    if (a.has("json")) printInfoJson(path, fi, m, st);
    else printInfoText(path, fi, m, st, ro);
    return kOk;
}

}  // namespace envmap::cli
