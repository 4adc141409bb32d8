#include "options.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sys/resource.h>
#include <unistd.h>

namespace envmap::cli {

std::vector<OptionSpec> readOptionSpecs() {
    return {
        {"from", true, "input format if it cannot be detected: " + modeChoices<Format>(), "F"},
        {"in-layout", true, "input layout: " + modeChoices<Layout>(), "L"},
        {"in-grid", true, "input texel grid: cell (GL) | node (OpenEXR envmap)", "G"},
        {"in-colorspace", true, "colour space of an 8/16-bit input (default: from the file, else sRGB)", "CS"},
        {"part", true, "the part of a multi-part OpenEXR input: its index or name (default: the first with an "
                       "envmap attribute, else with R,G,B or Y channels)", "P"},
    };
}

OptionSpec inConventionOptionSpec() {
    return {"in-convention", true,
            "the convention the input is stored in: " + modeChoices<Convention>() +
                " (default: its envmap:convention tag, else opengl; docs/conventions.md)",
            "C"};
}

Format parseFormatOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Format>(s, option); }

Layout parseLayoutOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Layout>(s, option); }
Grid parseGridOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Grid>(s, option); }
Filter parseFilterOrThrow(const std::string& s) { return parseModeOrThrow<Filter>(s, "--filter"); }

ReadOptions readOptionsFrom(const Args& a) {
    ReadOptions r;
    if (a.has("from")) r.format = parseFormatOrThrow(a.get("from"), "--from");
    if (a.has("in-layout")) r.layout = parseLayoutOrThrow(a.get("in-layout"), "--in-layout");
    if (a.has("in-grid")) r.grid = parseModeOrThrow<Grid>(a.get("in-grid"), "--in-grid");
    if (a.has("in-convention")) r.convention = parseModeOrThrow<Convention>(a.get("in-convention"), "--in-convention");
    r.colorspace = a.get("in-colorspace");
    r.part = a.get("part");
    r.threads = a.getInt("threads", 0);  // OpenEXR's decoding threads, where the command has --threads
    return r;
}

EnvMap readInput(const std::string& path, const ReadOptions& options, bool quiet, FileInfo* info) {
    FileInfo fi;
    EnvMap map = readEnvMap(path, options, &fi);
    for (const std::string& w : fi.warnings) warn(w, quiet);
    if (info) *info = std::move(fi);
    return map;
}

namespace {

// "2:1": the image's width to height in lowest terms.
std::string aspectText(int w, int h) {
    const int g = std::gcd(std::max(w, 1), std::max(h, 1));
    return std::to_string(w / g) + ":" + std::to_string(h / g);
}

std::string decisionText(Decision d, const char* what, const std::string& option, const std::string& tag,
                         const std::string& aspect, const std::string& value) {
    std::string r = what;
    switch (d) {
    case Decision::Option: r += " by " + option; break;
    case Decision::Tag: r += " by tag (" + tag + ")"; break;
    case Decision::EnvmapAttribute: r += " by OpenEXR's envmap attribute"; break;
    case Decision::FileName: r += " by file name ('%')"; break;
    case Decision::AspectRatio: r += " by aspect ratio" + aspect; break;
    case Decision::Default: r += " default (" + value + ")"; break;
    case Decision::Container: r += " by the texture container (a cube map's six faces)"; break;
    }
    return r;
}

}  // namespace

nlohmann::json decidedJson(const FileInfo& info) {
    return {{"format", std::string(modeName(info.decided.format))},
            {"layout", std::string(modeName(info.decided.layout))},
            {"grid", std::string(modeName(info.decided.grid))},
            {"convention", std::string(modeName(info.decided.convention))},
            {"face_naming", info.faceNaming ? nlohmann::json(std::string(modeName(*info.faceNaming))) : nlohmann::json(nullptr)}};
}

std::string decidedText(const FileInfo& info, const EnvMap& map, const ReadOptions& read) {
    const std::string aspect = " (" + aspectText(info.width, info.height) + ")";
    std::string r = decisionText(info.decided.format, "format", read.format ? "--from" : "--in-layout", "envmap:format",
                                 aspect, std::string(toString(map.format())));
    r += ", " + decisionText(info.decided.layout, "layout", "--in-layout", "envmap:layout", "",
                             std::string(toString(map.layout())));
    r += ", " + decisionText(info.decided.grid, "grid", read.grid ? "--in-grid" : "--in-layout", "envmap:grid", "",
                             std::string(toString(map.grid())));
    if (info.faceNaming) r += ", face names " + std::string(modeName(*info.faceNaming));
    if (info.decided.convention != Decision::Default)
        r += ", " + decisionText(info.decided.convention, "convention", "--in-convention", "envmap:convention", "",
                                 std::string(modeName(map.convention())));
    return r;
}

void warnIfGuessed(const std::string& path, const FileInfo& info, const EnvMap& map, bool quiet) {
    if (info.decided.format != Decision::AspectRatio) return;
    warn(path + ": no option, tag or envmap attribute says what it holds; read as a " +
             std::string(toString(map.format())) + " map (layout " + std::string(toString(map.layout())) +
             ") from its " + aspectText(info.width, info.height) + " shape; --from and --in-layout say otherwise",
         quiet);
}

std::vector<OptionSpec> rotationOptionSpecs() {
    return {
        {"rotate", true, "rotate the environment: yaw,pitch,roll in degrees (about +Y, +X, +Z); "
                         "for a sphere map this sets the viewer", "Y,P,R"},
        {"matrix", true, "rotate or reflect by a 3x3 orthonormal matrix (determinant +1 or -1), 9 numbers, row-major", "M"},
        {"mirror", true, "mirror the environment across the planes normal to these axes (x, y, z, or several: xz), "
                         "before --rotate or --matrix", "AXES"},
    };
}

namespace {

// --mirror AXES: diag(+-1), the listed axes negated.
Mat3d mirrorFrom(const Args& a) {
    Mat3d m(1.0);
    if (!a.has("mirror")) return m;
    const std::string axes = a.get("mirror");
    if (axes.empty()) throw Error(Error::Kind::Usage, "--mirror needs axes: x, y, z or several (xz)");
    for (char c : axes) {
        const int i = c == 'x' || c == 'X' ? 0 : c == 'y' || c == 'Y' ? 1 : c == 'z' || c == 'Z' ? 2 : -1;
        if (i < 0 || m[i][i] < 0)
            throw Error(Error::Kind::Usage, "--mirror '" + axes + "': expected each of x, y, z at most once (as in xz)");
        m[i][i] = -1.0;
    }
    return m;
}

Mat3d rotationOrMatrixFrom(const Args& a) {
    if (a.has("rotate") && a.has("matrix"))
        throw Error(Error::Kind::Usage, "--rotate and --matrix cannot be combined");
    if (a.has("rotate")) {
        auto v = a.getDoubles("rotate", 3);
        for (double x : v)
            if (!std::isfinite(x)) throw Error(Error::Kind::Usage, "--rotate: angles must be finite");
        return rotationFromYawPitchRoll(v[0], v[1], v[2]);
    }
    if (a.has("matrix")) {
        auto v = a.getDoubles("matrix", 9);
        Mat3d m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[c][r] = v[r * 3 + c];
        // A rotation or a reflection: orthonormal (so the determinant is +1 or -1). The
        // conversion reads out(d) = in(M^T d), which needs M^T = M^-1 and nothing more.
        const Mat3d e = glm::transpose(m) * m - Mat3d(1.0);
        double err = 0;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(e[c][r]));
        if (!(err < 1e-6))
            throw Error(Error::Kind::Usage, "--matrix is not orthonormal (a rotation or a reflection: M^T M = I)");
        return m;
    }
    return Mat3d(1.0);
}

}  // namespace

Mat3d rotationFrom(const Args& a) { return rotationOrMatrixFrom(a) * mirrorFrom(a); }

std::vector<OptionSpec> toneOptionSpecs() {
    return {
        {"exposure", true, "8-bit outputs (PNG, JPEG...): exposure in stops before the encode (default 0)", "EV"},
        {"tone", true, "8-bit outputs: tone curve clamp (default: the values as they are) | reinhard | aces", "T"},
    };
}

ToneOptions toneOptionsFrom(const Args& a, const std::string& out) {
    const std::string ext = extensionOf(out);
    const bool clipsToUnit =
        !(ext == ".exr" || ext == ".hdr" || ext == ".tif" || ext == ".tiff" || isTextureContainer(out) || ext == ".fits");
    refuseUnless(a, clipsToUnit, {"exposure", "tone"}, "on " + out + " (it stores HDR values as they are)");
    ToneOptions t;
    t.exposure = a.getDouble("exposure", 0.0);
    if (!std::isfinite(t.exposure)) throw Error(Error::Kind::Usage, "--exposure must be a finite number of stops");
    if (a.has("tone")) t.tone = parseModeOrThrow<ToneCurve>(a.get("tone"), "--tone");
    return t;
}

std::vector<OptionSpec> outputOptionSpecs() {
    return {
        {"layout", true, "output layout (default: exr for cubes in .exr, hcross otherwise; sidebyside)", "L"},
        {"grid", true, "output texel grid: auto|cell|node (auto: node for OpenEXR envmaps)", "G"},
        {"pixel-type", true, "pixel type: half|float (EXR: default the input's, float without one; KTX2, DDS: default half; "
                             "half clamps to +-65504 and counts), or for KTX2 and DDS the packed floats b10g11r11|e5b9g9r9 "
                             "(no alpha, no negatives)", "T"},
        {"half", false, "the same as --pixel-type half"},
        {"compression", true, "EXR compression: none|rle|zips|zip (default)|piz|pxr24|b44|b44a|dwaa|dwab, with a level as zip:9 (zlib 0-9, default 4) or dwaa:45", "C[:L]"},
        {"colorspace", true, "colour space to encode 8/16-bit outputs in (default sRGB)", "CS"},
        {"mips", false, "KTX2, DDS and OpenEXR outputs: the full mip chain, each texel the solid-angle-weighted mean of its "
                        "2x2 children (OpenEXR: tiled MIPMAP_LEVELS ROUND_DOWN on the cell grid; levels below the smallest "
                        "map hold its mean)"},
        {"face-names", true, "names that replace the '%' of one file per face: signed (+X..-Z, default) | short (px nx py ny pz nz) | "
                             "long (posx negx ..) | words (right left top bottom front back)", "N"},
        {"convention", true, "the convention the output is stored in: " + modeChoices<Convention>() +
                                 " (default opengl): its texel axes, and its layout, grid and face names where --layout, "
                                 "--grid and --face-names do not say (docs/conventions.md)", "C"},
    };
}

OutputTarget outputTargetFrom(const Args& a, Format to, const std::string& path) {
    OutputTarget t;
    WriteOptions& wo = t.write;
    const bool exr = extensionOf(path) == ".exr", ktx2 = isTextureContainer(path);
    if (a.has("pixel-type") || a.has("half")) {
        const std::string type = a.has("pixel-type") ? a.get("pixel-type") : "half";
        if (a.has("pixel-type") && a.has("half") && type != "half")
            throw Error(Error::Kind::Usage, "--half and --pixel-type " + type + " contradict each other");
        const std::optional<PackedFloat> packed = parseMode<PackedFloat>(type);
        if (type != "half" && type != "float" && !packed)
            throw Error(Error::Kind::Usage, "--pixel-type must be half, float or (KTX2, DDS) " + modeList<PackedFloat>() +
                                                ", not '" + type + "'");
        if (!exr && !ktx2)
            throw Error(Error::Kind::Usage, "--pixel-type and --half apply to OpenEXR, KTX2 and DDS outputs, not " + path);
        if (packed && !ktx2)
            throw Error(Error::Kind::Usage, "--pixel-type " + type + " is a texture container's packed float: it applies "
                                                "to KTX2 and DDS outputs, not " + path);
        wo.half = type == "half";
        if (packed) wo.packed = *packed;
        t.pixelTypeGiven = true;
    }
    if (a.has("compression")) {
        const std::string c = a.get("compression");
        const std::size_t colon = c.find(':');
        wo.compression = parseModeOrThrow<ExrCompression>(c.substr(0, colon), "--compression");
        if (colon != std::string::npos) {
            const std::string level = c.substr(colon + 1);
            char* end = nullptr;
            wo.compressionLevel = std::strtod(level.c_str(), &end);
            if (level.empty() || *end != '\0' || wo.compressionLevel < 0)
                throw Error(Error::Kind::Usage, "--compression " + c + ": the level must be a number >= 0");
            const std::string problem = exrCompressionLevelProblem(wo.compression, wo.compressionLevel);
            if (!problem.empty()) throw Error(Error::Kind::Usage, "--compression " + c + ": " + problem);
        }
        if (!exr) throw Error(Error::Kind::Usage, "--compression applies to OpenEXR outputs, not " + path);
    }
    if (ktx2) {
        // KTX2 and DDS store half (R16G16B16A16 float) unless --pixel-type float says.
        if (!t.pixelTypeGiven) wo.half = true;
        t.pixelTypeGiven = true;
        if (a.has("layout"))
            throw Error(Error::Kind::Usage, "--layout has no effect on a KTX2 or DDS output (its cube faces are stored as faces)");
    }
    if (a.has("mips")) {
        if (!ktx2 && (!exr || path.find('%') != std::string::npos))
            throw Error(Error::Kind::Usage, "--mips has no effect on " + path +
                                                " (mip chains are written to .ktx2, .dds and .exr outputs, one file)");
        wo.mips = true;
    }
    wo.colorspace = a.get("colorspace");
    wo.threads = a.getInt("threads", 0);  // OpenEXR's encoding threads, where the command has --threads
    const Layout layout = a.has("layout") ? parseLayoutOrThrow(a.get("layout"), "--layout") : Layout::Auto;
    const std::string grid = a.get("grid", "auto");
    std::optional<Grid> g;
    if (grid != "auto") g = parseModeOrThrow<Grid>(grid, "--grid");
    if (a.has("convention")) t.convention = parseModeOrThrow<Convention>(a.get("convention"), "--convention");
    // A mip-mapped OpenEXR file is on the cell grid, whose texels nest (OpenEXR's own envmaps
    // sample on the node grid, whose texels do not).
    if (wo.mips && exr && !g) g = Grid::Cell;
    const envmap::OutputTarget r = outputTarget(to, path, layout, g, t.convention);  // the library decides
    wo.layout = r.layout;
    wo.faceNaming = r.faceNaming;
    if (a.has("face-names")) {
        wo.faceNaming = parseModeOrThrow<FaceNaming>(a.get("face-names"), "--face-names");
        if (path.find('%') == std::string::npos || (wo.layout != Layout::Separate && wo.layout != Layout::ExrCube))
            throw Error(Error::Kind::Usage, "--face-names has no effect on " + path + " (it names the files of a '%' output, one per face)");
        if (separateFaceNames(to, FaceNaming::Signed) == separateFaceNames(to, FaceNaming::Short))
            throw Error(Error::Kind::Usage, "--face-names has no effect on a " + std::string(toString(to)) +
                                                " map (its faces are named " + separateFaceNames(to).front() + " and " +
                                                separateFaceNames(to).back() + " in every naming)");
    }
    t.grid = r.grid;
    return t;
}

OptionSpec memoryOptionSpec() {
    return {"max-memory", true,
            "memory the request may take: bytes with k/M/G/T, or P% of the physical memory (default: "
            "$ENVMAP_MAX_MEMORY, else 75%; never beyond ulimit -v)",
            "SIZE"};
}

namespace {

double physicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? double(pages) * double(pageSize) : 0.0;
}

// cgroup v2's memory.max of this process' group ("max" or absent: no limit, 0).
double cgroupLimit() {
    std::ifstream cg("/proc/self/cgroup");
    std::string line, path;
    while (std::getline(cg, line))
        if (line.rfind("0::", 0) == 0) path = line.substr(3);
    std::ifstream in("/sys/fs/cgroup" + path + "/memory.max");
    std::string v;
    if (!(in >> v) || v == "max") return 0.0;
    return std::strtod(v.c_str(), nullptr);
}

// The address space left under RLIMIT_AS (0: no limit).
double addressSpaceLeft() {
    rlimit rl{};
    if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return 0.0;
    std::ifstream statm("/proc/self/statm");
    double pages = 0;
    statm >> pages;
    return std::max(1.0, double(rl.rlim_cur) - pages * double(sysconf(_SC_PAGE_SIZE)));
}

double parseMemorySize(const std::string& text, const std::string& what) {
    const auto bad = [&]() {
        return Error(Error::Kind::Usage, what + ": expected bytes with an optional k, M, G or T (as 8G or 512MiB) or a "
                                                "percentage of the physical memory (as 50%), got '" + text + "'");
    };
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || !std::isfinite(v) || v <= 0) throw bad();
    std::string unit(end);
    if (unit == "%") {
        if (v > 100) throw bad();
        return physicalMemory() * v / 100.0;
    }
    if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
    const bool binary = !unit.empty() && unit.back() == 'i';
    if (binary) unit.pop_back();
    if (unit.size() > 1) throw bad();
    static const std::string prefixes = "kMGT";
    double scale = 1;
    if (!unit.empty()) {
        const auto at = prefixes.find(unit == "K" ? 'k' : unit[0]);
        if (at == std::string::npos) throw bad();
        scale = std::pow(binary ? 1024.0 : 1000.0, double(at + 1));
    } else if (binary) {
        throw bad();
    }
    return v * scale;
}

}  // namespace

MemoryBudget memoryBudget(const Args& a) {
    MemoryBudget b;
    if (a.has("max-memory")) {
        b.bytes = parseMemorySize(a.get("max-memory"), "--max-memory");
        b.source = "--max-memory " + a.get("max-memory");
    } else if (const char* env = std::getenv("ENVMAP_MAX_MEMORY"); env && *env) {
        b.bytes = parseMemorySize(env, "ENVMAP_MAX_MEMORY");
        b.source = std::string("ENVMAP_MAX_MEMORY=") + env;
    } else {
        const double physical = physicalMemory(), cgroup = cgroupLimit();
        b.bytes = 0.75 * physical;
        b.source = "3/4 of this machine's memory";
        if (cgroup > 0 && (physical <= 0 || cgroup < physical)) {
            b.bytes = 0.75 * cgroup;
            b.source = "3/4 of this control group's memory.max";
        }
        if (b.bytes <= 0) b.bytes = 1e300, b.source = "no limit known";
    }
    if (const double left = addressSpaceLeft(); left > 0 && left < b.bytes) {
        b.bytes = left;
        b.source = "the address space left under ulimit -v";
    }
    return b;
}

void checkMemory(const Args& a, const std::string& request, const std::vector<std::pair<std::string, double>>& parts) {
    double needed = 0;
    std::string detail;
    for (const auto& [what, bytes] : parts) {
        if (bytes <= 0) continue;
        needed += bytes;
        detail += (detail.empty() ? "" : ", ") + what + " " + byteText(bytes);
    }
    const MemoryBudget b = memoryBudget(a);
    if (needed <= b.bytes) return;
    throw Error(Error::Kind::Usage, request + " needs about " + byteText(needed) + " (" + detail +
                                        "), more than the memory budget of " + byteText(b.bytes) + " (" + b.source +
                                        "); ask for less, or " +
                                        (b.source.find("ulimit") != std::string::npos
                                             ? std::string("raise ulimit -v")
                                             : std::string("set the budget with --max-memory or ENVMAP_MAX_MEMORY")));
}

double floatBytes(double texels, int channels) { return texels * double(channels) * sizeof(float); }

double mapTexels(Format format, int size) {
    checkMapSize(format, size, 1);
    const FaceDims d = faceDims(format, size);
    return double(d.width) * double(d.height) * double(faceCount(format));
}

double writePeakBytes(double texels, int channels, Layout layout, const std::string& path) {
    const std::string ext = extensionOf(path);
    const double packed = floatBytes(texels, channels) * (layout == Layout::HCross || layout == Layout::VCross ? 2.0 : 1.0);
    if (ext == ".exr") return packed;
    if (ext == ".hdr" || ext == ".tif" || ext == ".tiff" || ext == ".fits" || ext == ".pfm") return 1.3 * packed;
    return 6.5 * packed;
}

bool isTextureContainer(const std::string& path) {
    const std::string e = extensionOf(path);
    return e == ".ktx2" || e == ".dds";
}

std::string extensionOf(const std::string& path) {
    auto slash = path.find_last_of('/');
    auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace envmap::cli
