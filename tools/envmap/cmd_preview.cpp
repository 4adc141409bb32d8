// envmap preview ENV OUT: a reflective object lit by ENV in front of ENV as a skybox, on the
// GPU or by the CPU reference renderer (docs/preview.md); frames, blends, ripples, masks,
// displacement; --compare draws the four formats of ENV side by side.
#include "cli.h"
#include "options.h"

#include <envmap/gpu.h>
#include <envmap/io.h>
#include <envmap/preview.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>

namespace envmap::cli {

namespace {

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s = {
        {"object", true, "sphere (default) | torus | teapot | a mesh file (.obj, .gltf, .glb)", "O"},
        {"size", true, "image size WxH, or N for NxN (default 512x512)", "WxH"},
        {"camera", true, "yaw,pitch,distance of the orbit camera, degrees and object radii (default 0,15,3)", "Y,P,D"},
        {"fov", true, "vertical field of view in degrees (default 45)", "DEG"},
        {"exposure", true, "exposure in stops, applied to every output (default 0)", "EV"},
        {"tone", true, "tone curve of 8-bit outputs: aces (default) | reinhard | clamp (none)", "T"},
        {"material", true, "mirror (default) | fresnel[:R,G,B] (Schlick, F0; default 0.04) | glossy[:ROUGHNESS] "
                           "(default 0.3) | matcap (sphere map as view-space lighting) | ggx[:ROUGHNESS] (a GGX "
                           "split-sum chain read at the roughness, default 0.3)", "M"},
        {"specular", true, "ggx: the prefiltered chain: a mip-mapped cube written by envmap ibl --specular (.exr, .ktx2, "
                           ".dds), or its levels as cube files, comma-separated (default: computed from ENV)", "FILE[,..]"},
        {"specular-roughness", true, "ggx --specular: the roughness of each level: linear (r = l / (L - 1), envmap ibl's "
                                     "default) | filament (cmgen's r = 1 - sqrt(1 - l / (L - 1))) | r0,r1,.. (default linear)", "R"},
        {"specular-size", true, "ggx: face size of the chain computed from ENV, a power of two (default: ENV's cube "
                                "size, 8 to 128)", "N"},
        {"brdf", true, "ggx: none (default: the prefiltered radiance) | dfg (times F0 A + B, the split sum's "
                       "environment BRDF)", "B"},
        {"f0", true, "ggx --brdf dfg: F0 as R,G,B or one grey value (default 1, a white metal)", "F0"},
        {"device", true, "gpu | cpu | auto (default: gpu if a context can be made, else cpu)", "D"},
        {"frames", true, "render N frames (a turntable unless --no-turntable); OUT needs %04d or ####, "
                         "else _%04d is added before the extension", "N"},
        {"no-turntable", false, "keep the camera still over the frames"},
        {"blend", true, "crossfade to a second environment over the frames", "ENV2"},
        {"ripple", true, "ripple the reflection: amplitude (1/1000), frequency, speed", "A,F,S"},
        {"mask", true, "alpha mask: the object is cut away where channel 0 < 0.5 (read raw, not sRGB)", "FILE"},
        {"displace", true, "displacement map (channel 0, read raw) moving vertices along the normal", "FILE"},
        {"amount", true, "displacement scale in object radii (default 0.1)", "A"},
        {"no-skybox", false, "black behind the object"},
        {"compare", false, "one sheet: cube, lat-long, sphere and paraboloid versions of ENV at one texel budget "
                           "with their differences to a CPU render of ENV"},
        {"budget", true, "--compare: texels per version (default 98304 = a 128 cube)", "N"},
        {"diff-scale", true, "--compare: difference images show |diff| x S (default 8)", "S"},
        {"threads", true, "CPU threads (default 0 = all cores)", "N"},
        {"json", false, "print the result as JSON on stdout"},
        {"quiet", false, "no progress bar or warnings"},
        {"help", false, "this text"},
    };
    s.push_back(memoryOptionSpec());
    for (auto& o : readOptionSpecs()) s.push_back(o);
    s.push_back(inConventionOptionSpec());
    return s;
}

std::pair<int, int> parseSize(const std::string& s) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    const int n = std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra);
    if (n == 1) return {w, w};
    if (n == 3 && (x == 'x' || x == 'X')) return {w, h};
    throw Error(Error::Kind::Usage, "--size: expected WxH or N, got '" + s + "'");
}

void parseMaterial(const std::string& s, PreviewOptions& o) {
    const auto colon = s.find(':');
    const std::string name = s.substr(0, colon), arg = colon == std::string::npos ? "" : s.substr(colon + 1);
    auto m = parsePreviewMaterial(name);
    if (!m)
        throw Error(Error::Kind::Usage, "--material: expected mirror, fresnel[:R,G,B], glossy[:ROUGHNESS], matcap or "
                                        "ggx[:ROUGHNESS], got '" + s + "'");
    o.material = *m;
    if (arg.empty()) return;
    std::vector<double> v;
    std::stringstream ss(arg);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            std::size_t pos = 0;
            v.push_back(std::stod(item, &pos));
            if (pos != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw Error(Error::Kind::Usage, "--material: '" + item + "' is not a number");
        }
    }
    if (o.material == PreviewMaterial::Fresnel && (v.size() == 1 || v.size() == 3))
        o.baseColor = v.size() == 1 ? Vec3d(v[0]) : Vec3d(v[0], v[1], v[2]);
    else if ((o.material == PreviewMaterial::Glossy || o.material == PreviewMaterial::Ggx) && v.size() == 1)
        o.roughness = v[0];
    else
        throw Error(Error::Kind::Usage, "--material " + s + ": fresnel takes R,G,B (or one grey value), glossy and ggx one "
                                        "roughness, the others nothing");
}

// Frame file name: printf-style %d / %0Nd, or a run of '#' (zero-padded to its length).
std::string framePath(const std::string& pattern, int index, int frames) {
    const auto pct = pattern.find('%');
    if (pct != std::string::npos) {
        std::size_t end = pct + 1;
        while (end < pattern.size() && (std::isdigit((unsigned char)pattern[end]) != 0)) ++end;
        if (end < pattern.size() && pattern[end] == 'd') {
            // The width of %0Nd, at most kMaxFrameDigits: a larger one made a name longer than
            // any file system takes (and the buffer cut it, so every frame got the same name).
            const std::string digits = pattern.substr(pct + 1, end - pct - 1);
            const std::size_t width = digits.empty() ? 0 : std::size_t(std::min(std::strtoull(digits.c_str(), nullptr, 10),
                                                                                 1000000ull));
            constexpr std::size_t kMaxFrameDigits = 16;
            if (width > kMaxFrameDigits)
                throw Error(Error::Kind::Usage, "OUT: the frame number's width in '" + pattern + "' is " + digits +
                                                    "; at most " + std::to_string(kMaxFrameDigits) + " digits");
            if (pattern.find('%', end + 1) != std::string::npos)
                throw Error(Error::Kind::Usage, "OUT: only one %d or %0Nd may appear in a frame pattern, got '" + pattern + "'");
            std::string number = std::to_string(index);
            if (number.size() < width) number.insert(0, width - number.size(), '0');
            return pattern.substr(0, pct) + number + pattern.substr(end + 1);
        }
        throw Error(Error::Kind::Usage, "OUT: only %d or %0Nd may appear in a frame pattern, got '" + pattern + "'");
    }
    const auto hash = pattern.find('#');
    if (hash != std::string::npos) {
        std::size_t end = hash;
        while (end < pattern.size() && pattern[end] == '#') ++end;
        std::string num = std::to_string(index);
        if (num.size() < end - hash) num.insert(0, end - hash - num.size(), '0');
        return pattern.substr(0, hash) + num + pattern.substr(end);
    }
    if (frames == 1) return pattern;
    const std::string ext = extensionOf(pattern);
    const std::string stem = pattern.substr(0, pattern.size() - ext.size());
    char b[32];
    std::snprintf(b, sizeof b, "_%04d", index);
    return stem + b + ext;
}

// --specular and --specular-roughness: the chain and the roughness of its levels.
std::shared_ptr<const SpecularChain> readSpecular(const Args& a, int threads, bool quiet) {
    const std::vector<std::string> paths = splitList(a.get("specular"));
    if (paths.empty()) throw Error(Error::Kind::Usage, "--specular needs a file");
    SpecularChain chain;
    if (paths.size() == 1) chain.levels = readCubeMipChain(paths[0], threads);
    else
        for (const std::string& p : paths) chain.levels.push_back(readInput(p, ReadOptions{}, quiet));
    const std::size_t n = chain.levels.size();
    std::vector<double> r;
    const std::string mode = a.get("specular-roughness", "linear");
    if (mode == "linear" || mode == "filament") {
        for (std::size_t l = 0; l < n; ++l) {
            const double t = n < 2 ? 0.0 : double(l) / double(n - 1);
            r.push_back(mode == "linear" ? t : 1.0 - std::sqrt(1.0 - t));
        }
    } else {
        for (const std::string& item : splitList(mode)) {
            char* end = nullptr;
            const double v = std::strtod(item.c_str(), &end);
            if (*end != '\0') throw Error(Error::Kind::Usage, "--specular-roughness: '" + item + "' is not a number");
            r.push_back(v);
        }
        if (r.size() != n)
            throw Error(Error::Kind::Usage, "--specular-roughness gives " + std::to_string(r.size()) + " values for a chain of " +
                                                std::to_string(n) + " levels");
    }
    for (std::size_t l = 0; l < n; ++l) {
        SpecularLevel info;
        info.roughness = r[l];
        info.alpha = r[l] * r[l];
        info.size = chain.levels[l].size();
        chain.info.push_back(info);
    }
    return std::make_shared<const SpecularChain>(std::move(chain));
}

std::shared_ptr<const Image> readRaw(const std::string& path) {
    return std::make_shared<const Image>(readImage(path, "raw"));
}

// What one invocation asks for, after the options are parsed (in the order they are checked).
struct Request {
    std::string envPath, out;
    bool json = false, quiet = false, exr = false;
    PreviewOptions options;
    double exposure = 0.0;
    ToneCurve tone = ToneCurve::Aces;
    int frames = 1;
    PreviewDevice device = PreviewDevice::Cpu;
};

// The renderer's options from size, camera, fov, object, material, ripple, mask, displace,
// amount, no-skybox and threads.
PreviewOptions previewOptionsFrom(const Args& a) {
    PreviewOptions o;
    if (a.has("size")) std::tie(o.width, o.height) = parseSize(a.get("size"));
    else if (a.has("compare")) o.width = o.height = 384;
    if (a.has("camera")) {
        const auto c = a.getDoubles("camera", 3);
        o.camera.yaw = c[0];
        o.camera.pitch = c[1];
        o.camera.distance = c[2];
    } else if (a.has("compare")) {
        o.camera.yaw = 150;  // the sphere map's rim direction (-Z) and the paraboloid seam both in view
        o.camera.pitch = 20;
    }
    o.camera.fov = a.getDouble("fov", o.camera.fov);
    const std::string object = a.get("object", "sphere");
    if (auto ob = parsePreviewObject(object)) o.object = *ob;
    else {
        const std::string ext = extensionOf(object);
        if (ext != ".obj" && ext != ".gltf" && ext != ".glb")
            throw Error(Error::Kind::Usage, "--object " + object + ": not a built-in object (sphere, torus, teapot) "
                                            "nor a mesh file (.obj, .gltf, .glb)");
        o.object = PreviewObject::Mesh;
        o.meshPath = object;
    }
    if (a.has("material")) parseMaterial(a.get("material"), o);
    if (a.has("ripple")) {
        const auto r = a.getDoubles("ripple", 3);
        o.ripple = {r[0], r[1], r[2]};
    }
    if (a.has("mask")) o.mask = readRaw(a.get("mask"));
    if (a.has("displace")) o.displacement = readRaw(a.get("displace"));
    else if (a.has("amount")) throw Error(Error::Kind::Usage, "--amount needs --displace FILE");
    o.displaceAmount = a.getDouble("amount", 0.1);
    o.skybox = !a.has("no-skybox");
    o.threads = a.getInt("threads", 0);
    const bool ggx = o.material == PreviewMaterial::Ggx;
    refuseUnless(a, ggx, {"specular", "specular-size", "brdf", "f0"}, "without --material ggx");
    refuseUnless(a, a.has("specular"), {"specular-roughness"}, "without --specular");
    if (a.has("specular") && a.has("specular-size"))
        throw Error(Error::Kind::Usage, "--specular-size sizes the chain computed from ENV, not one read with --specular");
    o.specularSize = a.getInt("specular-size", 0);
    if (a.has("brdf")) o.brdf = parseModeOrThrow<PreviewBrdf>(a.get("brdf"), "--brdf");
    refuseUnless(a, o.brdf == PreviewBrdf::SplitSum, {"f0"}, "without --brdf dfg");
    if (a.has("f0")) {
        const std::vector<std::string> f = splitList(a.get("f0"));
        if (f.size() != 1 && f.size() != 3) throw Error(Error::Kind::Usage, "--f0 takes R,G,B or one grey value");
        const auto v = a.getDoubles("f0", f.size());
        o.specularF0 = f.size() == 1 ? Vec3d(v[0]) : Vec3d(v[0], v[1], v[2]);
    }
    if (a.has("specular")) o.specular = readSpecular(a, o.threads, a.has("quiet") || a.has("json"));
    return o;
}

PreviewDevice deviceFrom(const Args& a, bool quiet, bool json) {
    const std::string device = a.get("device", "auto");
    if (device == "auto") {
        const GpuInfo gi = gpuInfo();
        if (!gi.available) warn("--device auto: rendering on the CPU (" + gi.reason + ")", quiet || json);
        return gi.available ? PreviewDevice::Gpu : PreviewDevice::Cpu;
    }
    if (auto d = parsePreviewDevice(device)) return *d;
    throw Error(Error::Kind::Usage, "--device: expected gpu, cpu or auto, got '" + device + "'");
}

Request requestFrom(const Args& a) {
    if (a.positional().size() != 2) throw Error(Error::Kind::Usage, "preview needs ENV and OUT (see --help)");
    Request r;
    r.envPath = a.positional()[0];
    r.out = a.positional()[1];
    r.json = a.has("json");
    r.quiet = a.has("quiet");
    r.options = previewOptionsFrom(a);
    r.exposure = a.getDouble("exposure", 0.0);
    for (const char* name : {"exposure", "fov", "amount", "diff-scale"})
        if (!std::isfinite(a.getDouble(name, 0.0)))
            throw Error(Error::Kind::Usage, std::string("--") + name + " must be a finite number, got '" + a.get(name) + "'");
    if (a.has("tone")) {
        auto t = parseToneCurve(a.get("tone"));
        if (!t) throw Error(Error::Kind::Usage, "--tone: expected aces, reinhard or clamp, got '" + a.get("tone") + "'");
        r.tone = *t;
    }
    r.frames = a.getInt("frames", 1);
    if (r.frames < 1 || r.frames > 100000) throw Error(Error::Kind::Usage, "--frames must lie in 1..100000");
    r.device = deviceFrom(a, r.quiet, r.json);
    r.exr = extensionOf(r.out) == ".exr";
    return r;
}

void warnStaleTemps(const WriteReport& wr, bool quiet) {
    for (const auto& t : wr.staleTempsRemoved)
        warn("removed " + t + ", left behind by an earlier run that was killed", quiet);
}

nlohmann::json envJson(const Request& r, const EnvMap& env) {
    return {{"path", r.envPath}, {"format", toString(env.format())}, {"size", env.size()}};
}

// --compare: the four formats of ENV side by side, one frame.
int runCompare(const Args& a, const Request& r, const EnvMap& env) {
    if (r.frames != 1 || a.has("blend")) throw Error(Error::Kind::Usage, "--compare renders one frame without --blend");
    CompareOptions co;
    co.preview = r.options;
    co.device = r.device;
    co.exposure = r.exposure;
    co.tone = r.tone;
    co.diffScale = a.getDouble("diff-scale", 8.0);
    if (a.has("budget")) {
        const double b = a.getDouble("budget", 0);
        if (!(b >= 64 && b < 1e10)) throw Error(Error::Kind::Usage, "--budget must lie in [64, 1e10) texels");
        co.texelBudget = std::int64_t(b);
    }
    const std::string request = "a comparison at --budget " + std::to_string(co.texelBudget) + " texels per version";
    // One version at a time, with the convert's own buffers (measured: twice the version).
    const double sheet = double(co.preview.width) * double(co.preview.height) * 10.0;  // 5 x 2 cells
    checkMemory(a, request, {{"the map", floatBytes(double(env.texelCount()), env.channels())},
                             {"a version", 2.0 * floatBytes(double(co.texelBudget > 0 ? co.texelBudget : 98304), env.channels())},
                             {"the sheet", floatBytes(sheet, 3) + writePeakBytes(sheet, 3, Layout::Single, r.out)}});
    chargeMemory(kUsage, request);
    Progress progress("comparing", !r.json && !r.quiet);
    progress(0.0);
    const CompareResult c = previewCompare(env, co);
    progress.finish();
    if (c.font.empty()) warn("no TrueType font found (install fonts-dejavu-core): the sheet has no labels", r.quiet);
    const WriteReport wr = writeImage(c.sheet, r.out);
    warnStaleTemps(wr, r.quiet);
    if (r.json) {
        nlohmann::json j;
        j["env"] = envJson(r, env);
        j["device"] = toString(r.device);
        j["font"] = c.font;
        j["reference_seconds"] = c.referenceSeconds;
        for (const auto& e : c.entries)
            j["versions"].push_back({{"format", toString(e.format)}, {"size", e.size}, {"texels", e.texels},
                                     {"rmse", e.rmse}, {"max_error", e.maxError}, {"render_seconds", e.renderSeconds}});
        j["output"] = wr.files;
        printJson(j);
    } else if (!r.quiet) {
        printWritten(wr.files);
    }
    return kOk;
}

// The --json report of a rendering run.
void printRenderJson(const Request& r, const EnvMap& env, const PreviewInfo& info, double total,
                     const nlohmann::json& frames) {
    const PreviewOptions& o = r.options;
    nlohmann::json j;
    j["env"] = envJson(r, env);
    j["device"] = toString(info.device);
    j["renderer"] = info.device == PreviewDevice::Gpu ? info.renderer : "cpu";
    j["object"] = o.object == PreviewObject::Mesh ? o.meshPath : std::string(toString(o.object));
    j["analytic"] = info.analytic;
    j["triangles"] = info.triangles;
    j["material"] = toString(o.material);
    j["lookup_format"] = toString(info.format);
    j["glossy_levels"] = info.glossyLevels;
    if (o.material == PreviewMaterial::Ggx)
        j["ggx"] = {{"roughness", o.roughness}, {"level_roughness", info.levelRoughness}, {"lod", info.lod},
                    {"brdf", std::string(toString(o.brdf))},
                    {"f0", {o.specularF0.x, o.specularF0.y, o.specularF0.z}},
                    {"chain", o.specular ? "read (--specular)" : "computed from ENV"}};
    j["size"] = {o.width, o.height};
    j["camera"] = {{"yaw", o.camera.yaw}, {"pitch", o.camera.pitch}, {"distance", o.camera.distance},
                   {"fov", o.camera.fov}};
    j["exposure"] = r.exposure;
    j["tone"] = r.exr ? "none (linear EXR)" : std::string(toString(r.tone));
    nlohmann::json vars = nlohmann::json::array();
    for (const auto& v : info.variants) {
        nlohmann::json d = nlohmann::json::object();
        for (const auto& [k, val] : v) d[k] = val;
        vars.push_back(d);
    }
    j["shader_variants"] = vars;
    j["notes"] = info.notes;
    j["prepare_seconds"] = info.prepareSeconds;
    j["compile_seconds"] = info.compileSeconds;
    j["render_seconds_total"] = total;
    j["frames"] = frames;
    printJson(j);
}

// Renders the frames (a turntable when there are several) and writes one file per frame.
int runFrames(const Args& a, const Request& r, const EnvMap& env, const ReadOptions& ro) {
    const PreviewOptions& o = r.options;
    std::unique_ptr<EnvMap> env2;
    chargeMemory(kInput, "reading " + a.get("blend"));
    if (a.has("blend")) env2 = std::make_unique<EnvMap>(readInput(a.get("blend"), ro, r.quiet || r.json));
    const std::string request = "a preview of --size " + std::to_string(o.width) + "x" + std::to_string(o.height);
    const double frame = double(o.width) * double(o.height);
    checkMemory(a, request, {{"the maps", floatBytes(double(env.texelCount()), env.channels()) +
                                              (env2 ? floatBytes(double(env2->texelCount()), env2->channels()) : 0.0)},
                             {"a frame", floatBytes(frame, 4)},
                             {"writing it", writePeakBytes(frame, r.exr ? 4 : 3, Layout::Single, r.out)}});
    chargeMemory(kUsage, request);
    PreviewRenderer renderer(env, o, r.device, env2.get());
    const PreviewInfo& info = renderer.info();
    for (const auto& n : info.notes) warn(n, r.quiet || r.json);

    const bool turntable = r.frames > 1 && !a.has("no-turntable");
    Progress progress("rendering", !r.json && !r.quiet);
    nlohmann::json jf = nlohmann::json::array();
    std::vector<std::string> files;
    std::int64_t clipped = 0;
    double total = 0;
    for (int i = 0; i < r.frames; ++i) {
        const PreviewFrame f = previewFrame(i, r.frames, turntable);
        double seconds = 0;
        Image img = renderer.render(f, &seconds);
        total += seconds;
        // EXR: the exposure only (Clamp's curve is the identity on positive values; the 8-bit
        // encode is what clips), linear values above 1 are kept.
        toneMap(img, r.exposure, r.exr ? ToneCurve::Clamp : r.tone);
        const std::string path = framePath(r.out, i, r.frames);
        const WriteReport wr = writeImage(img, path, {}, {{"envmap:preview", std::string(toString(o.material))}});
        clipped += wr.clampedLdr;
        warnStaleTemps(wr, r.quiet);
        files.insert(files.end(), wr.files.begin(), wr.files.end());
        jf.push_back({{"file", path}, {"render_seconds", seconds}, {"yaw", o.camera.yaw + f.yawOffset},
                      {"time", f.time}, {"blend", env2 ? f.blend : 0.0}});
        progress(double(i + 1) / r.frames);
    }
    progress.finish();
    if (clipped > 0 && r.tone == ToneCurve::Clamp && !r.exr)
        warn(std::to_string(clipped) + " values outside [0,1] were clipped (--tone clamp)", r.quiet || r.json);
    if (r.json) printRenderJson(r, env, info, total, jf);
    else if (!r.quiet)
        printWritten(files);
    return kOk;
}

}  // namespace

std::vector<OptionSpec> previewOptions() { return spec(); }

int cmdPreview(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap preview ENV OUT [options]   |   envmap preview --compare ENV OUT.png [options]",
                               "Render a reflective object lit by ENV (any format), with ENV behind it as a skybox.\n"
                               "OUT.exr is linear (exposure applied); other outputs are tone-mapped and sRGB-encoded.\n"
                               "See docs/preview.md for the camera, the objects' uv, the materials and the bounds.",
                               sp);
        return kOk;
    }
    chargeMemory(kInput, "reading --mask or --displace");
    const Request r = requestFrom(a);
    const ReadOptions ro = readOptionsFrom(a);
    checkOutput(framePath(r.out, 0, r.frames));  // before the map is read and rendered
    FileInfo fi;
    chargeMemory(kInput, "reading " + r.envPath);
    const EnvMap env = readInput(r.envPath, ro, r.quiet || r.json, &fi);
    warnIfGuessed(r.envPath, fi, env, r.quiet || r.json);
    return a.has("compare") ? runCompare(a, r, env) : runFrames(a, r, env, ro);
}

}  // namespace envmap::cli
