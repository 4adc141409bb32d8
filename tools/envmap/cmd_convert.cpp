// envmap convert IN OUT --to FORMAT [...]: resample a map into another format and layout.
#include "cli.h"
#include "options.h"

#include <envmap/features.h>
#include <envmap/formats.h>

#include <envmap/convert.h>
#include <envmap/gpu.h>
#include <envmap/io.h>
#include <envmap/preview.h>
#include <envmap/parallel.h>

#include <cmath>
#include <iostream>

namespace envmap::cli {

namespace {
// Levels of a full mip chain of n x n faces down to 1 x 1.
int mipLevels(int n) {
    int l = 1;
    while (n > 1) n /= 2, ++l;
    return l;
}
}  // namespace

namespace {

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"to", true, "output format: " + modeChoices<Format>() + " (required)", "F"},
        {"size", true, "cube face edge, lat-long width, sphere edge, paraboloid half edge (default: matched)", "N"},
        {"filter", true, "nearest | bilinear (default) | bicubic (enlarging) | area (reducing: solid-angle-weighted footprint mean)", "F"},
        {"outside", true, "texels outside a disk: extend (default; continuation/rim) | zero | alpha (zero, and an alpha "
                          "channel holding each texel's exact coverage of the disk)", "P"},
        {"nan", true, "NaN/Inf source texels: repair (default, counted and set to 0) | keep | error", "P"},
        {"device", true, "cpu (default) | gpu (headless OpenGL 4.5) | auto (gpu if a context can be made, else cpu)", "D"},
        {"threads", true, "worker threads (default 0 = all cores); output is identical for any count", "N"},
        {"json", false, "print the result as JSON on stdout"},
        {"quiet", false, "no progress bar or warnings"},
        {"help", false, "this text"},
    };
    for (auto& o : toneOptionSpecs()) s.push_back(o);
    s.push_back(memoryOptionSpec());
    for (auto& o : outputOptionSpecs()) s.push_back(o);
    for (auto& o : readOptionSpecs()) s.push_back(o);
    s.push_back(inConventionOptionSpec());
    for (auto& o : rotationOptionSpecs()) s.push_back(o);
    return s;
}

// The conversion options the command line sets, but the grid (the output target's) and progress.
ConvertOptions convertOptionsFrom(const Args& a) {
    ConvertOptions co;
    co.to = parseFormatOrThrow(a.get("to"), "--to");
    co.size = a.getInt("size", 0);
    if (a.has("size") && co.size <= 0) throw Error(Error::Kind::Usage, "--size must be positive");
    co.filter = parseFilterOrThrow(a.get("filter", "bilinear"));
    co.rotation = rotationFrom(a);
    co.threads = a.getInt("threads", 0);
    if (co.threads < 0) throw Error(Error::Kind::Usage, "--threads must be 0 (all cores) or positive");
    co.outside = parseModeOrThrow<Outside>(a.get("outside", "extend"), "--outside");
    if (co.outside == Outside::Alpha && !visit(co.to, [](auto m) { return decltype(m)::disk; }))
        throw Error(Error::Kind::Usage, "--outside alpha applies to the disk formats (sphere, paraboloid); a " +
                                            std::string(toString(co.to)) + " map has no outside");
    co.nan = parseModeOrThrow<NanPolicy>(a.get("nan", "repair"), "--nan");
    return co;
}

// --device: whether the GPU path runs (it replaces only the resampling step).
bool useGpu(const Args& a, bool quiet) {
    const Device device = parseModeOrThrow<Device>(a.get("device", "cpu"), "--device");
    if (device != Device::Auto) return device == Device::Gpu;
    const GpuInfo gi = gpuInfo();
    if (!gi.available) warn("--device auto: using the CPU (" + gi.reason + ")", quiet);
    return gi.available;
}

// What one conversion did, for the report.
struct ConvertRun {
    bool onGpu = false;
    ConvertStats stats;
    GpuTimings gpu;
    // Wall-clock seconds as the user waits for them: from the process' start to the first
    // read, then each phase.
    double startup = 0, read = 0, convert = 0, write = 0;
};

void printConvertJson(const std::string& in, const FileInfo& info, const EnvMap& src, const EnvMap& dst,
                      const ConvertOptions& co, const WriteOptions& wo, const WriteReport& wr, const ConvertRun& run) {
    nlohmann::json j;
    j["input"] = {{"path", in}, {"format", toString(src.format())}, {"layout", toString(src.layout())},
                  {"size", src.size()}, {"grid", toString(src.grid())}, {"channels", src.channels()},
                  {"convention", std::string(modeName(src.convention()))}, {"decided", decidedJson(info)}};
    const bool exr = !wr.files.empty() && extensionOf(wr.files.front()) == ".exr";
    const bool ktx2 = !wr.files.empty() && isTextureContainer(wr.files.front());
    j["output"] = {{"files", wr.files}, {"format", toString(dst.format())}, {"layout", ktx2 ? nlohmann::json(nullptr) : nlohmann::json(toString(wo.layout))},
                   {"size", dst.size()}, {"grid", toString(dst.grid())}, {"texels", dst.texelCount()},
                   {"convention", std::string(modeName(dst.convention()))},
                   {"pixel_type", wo.packed != PackedFloat::None ? nlohmann::json(std::string(modeName(wo.packed)))
                                  : exr || ktx2 ? nlohmann::json(wo.half ? "half" : "float")
                                                : nlohmann::json(nullptr)},
                   {"mip_levels", ktx2 ? nlohmann::json(wo.mips ? mipLevels(dst.faceWidth()) : 1)
                                  : exr ? nlohmann::json(wo.mips ? wr.mipLevels : 1)
                                        : nlohmann::json(nullptr)},
                   {"compression", exr ? nlohmann::json(std::string(modeName(wo.compression))) : nlohmann::json(nullptr)}};
    j["filter"] = toString(co.filter);
    j["copied"] = run.stats.copied;
    j["device"] = run.onGpu ? "gpu" : "cpu";
    if (run.onGpu) {
        const GpuInfo& gi = GpuContext::shared().info();
        const GpuTimings& gt = run.gpu;
        j["gpu"] = {{"renderer", gi.glRenderer}, {"version", gi.glVersion}, {"platform", gi.platform}};
        j["timings"] = {{"prepare", gt.prepare}, {"compile", gt.compile}, {"upload", gt.upload},
                        {"draw", gt.draw}, {"readback", gt.readback}, {"total", gt.total}, {"passes", gt.passes}};
    }
    const ConvertStats& stats = run.stats;
    j["threads"] = resolveThreads(co.threads);
    j["seconds"] = {{"startup", run.startup}, {"read", run.read}, {"convert", run.convert}, {"write", run.write},
                    {"total", run.startup + run.read + run.convert + run.write}};
    j["mtexels_per_second"] = stats.seconds > 0 ? double(dst.texelCount()) / stats.seconds * 1e-6 : 0.0;
    j["nonfinite_source"] = stats.nonFiniteSource;
    j["clamped_half"] = wr.clampedHalf;
    j["clipped_ldr"] = wr.clampedLdr;
    j["negative_zeroed"] = wr.negativeZeroed;
    j["clamped_rgbe"] = wr.clampedRgbe;
    j["nonfinite_zeroed"] = wr.nonFiniteZeroed;
    j["clamped_packed"] = wr.clampedPacked;
    j["packed_max_rel_error"] = wo.packed != PackedFloat::None ? nlohmann::json(wr.packedMaxRelError) : nlohmann::json(nullptr);
    printJson(j);
}

}  // namespace

std::vector<OptionSpec> convertOptions() { return spec(); }

int cmdConvert(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap convert IN OUT --to FORMAT [options]",
                               "Resample IN into FORMAT and write OUT (layout from --layout or the extension).\n"
                               "A '%' in IN or OUT names one file per face (+X..-Z or --face-names, or front/back).\n"
                               "The same format, size, grid and convention without rotation copies the texels.\n"
                               "--in-convention and --convention say which engine's or tool's orientation the input\n"
                               "and the output are stored in (docs/conventions.md).",
                               sp);
        return kOk;
    }
    if (a.positional().size() != 2) throw Error(Error::Kind::Usage, "convert needs IN and OUT (see --help)");
    if (!a.has("to")) throw Error(Error::Kind::Usage, "convert needs --to FORMAT (" + modeList<Format>() + ")");
    const std::string& in = a.positional()[0];
    const std::string& out = a.positional()[1];

    ConvertOptions co = convertOptionsFrom(a);
    const OutputTarget target = outputTargetFrom(a, co.to, out);
    // Exposure and tone curve, as preview applies them, for outputs that clip to [0, 1].
    const ToneOptions tone = toneOptionsFrom(a, out);
    WriteOptions wo = target.write;
    co.grid = target.grid;
    co.convention = target.convention;
    checkOutput(out, wo);  // before the input is read and resampled

    const bool json = a.has("json"), quiet = a.has("quiet");
    ConvertRun run;
    Stopwatch clock;
    run.startup = secondsSinceProcessStart();
    Progress progress("reading", !json && !quiet);
    progress(0.0);
    FileInfo info;
    chargeMemory(kInput, "reading " + in);
    const EnvMap src = readInput(in, readOptionsFrom(a), quiet, &info);
    run.read = clock.lap();
    // An EXR output keeps the input's pixel type unless asked (as oiiotool does): half in,
    // half out; float for every other input.
    if (!target.pixelTypeGiven) wo.half = info.pixelType == "half";

    const std::string request = "the " + std::string(toString(co.to)) + " map of " +
                                (co.size > 0 ? "--size " + std::to_string(co.size) : "the matched size");
    const double outTexels = mapTexels(co.to, co.size > 0 ? co.size : defaultSize(src.format(), src.size(), co.to));
    checkMemory(a, request, {{"the input", floatBytes(double(src.texelCount()), src.channels())},
                             {"the output", floatBytes(outTexels, src.channels())},
                             {"writing it", writePeakBytes(outTexels, src.channels(), wo.layout, out)}});
    chargeMemory(kUsage, request);
    progress.phase("converting");
    co.progress = progress.callback();
    run.onGpu = useGpu(a, quiet);
    EnvMap dst;
    if (run.onGpu) {
        dst = convertGpu(src, co, &run.gpu);
        run.stats.nonFiniteSource = run.gpu.nonFiniteSource;
        run.stats.seconds = run.gpu.total;
    } else {
        dst = convert(src, co, &run.stats);
    }
    if (tone.active()) toneMap(dst.storage(), tone.exposure, tone.tone);
    run.convert = clock.lap();
    // The CLI counts what the library's per-tap repair does not need to.
    ConvertStats& stats = run.stats;
    if (stats.nonFiniteSource < 0) stats.nonFiniteSource = countNonFinite(src.storage());

    progress.phase("writing");
    const WriteReport wr = writeEnvMap(dst, out, wo);
    run.write = clock.lap();
    progress(1.0);
    progress.finish();
    // What the input was taken for, when its shape alone said; and a conversion that would
    // have been a copy (the same format and size, unrotated) but for a grid nobody asked for.
    warnIfGuessed(in, info, src, quiet);
    if (co.to == src.format() && dst.size() == src.size() && co.rotation == Mat3d(1.0) && co.grid != src.grid() &&
        co.convention == src.convention() &&
        a.get("grid", "auto") == "auto")
        warn("the texel grid changes from " + std::string(modeName(src.grid())) + " (" + in + ") to " +
                 std::string(modeName(co.grid)) + " (" + out + "): resampled; --grid " +
                 std::string(modeName(src.grid())) + " keeps the texels",
             quiet);
    WriteReport rest = wr;
    if (stats.nonFiniteSource > 0) {
        std::string what = " were set to 0";
        if (co.nan != NanPolicy::Repair) {
            what = " were kept";
            if (wr.nonFiniteZeroed > 0) {  // an .hdr or 8-bit output stores them as 0
                what += " by the conversion, but " + out + " cannot hold them: " + std::to_string(wr.nonFiniteZeroed) +
                        " output values were written as 0";
                rest.nonFiniteZeroed = 0;
            }
        }
        warn(std::to_string(stats.nonFiniteSource) + " NaN/Inf values in " + in + what, quiet);
    }
    warnWriteReport(rest, quiet, kClipHint);

    if (json) printConvertJson(in, info, src, dst, co, wo, wr, run);
    else if (!quiet)
        printWritten(wr.files);
    return kOk;
}

}  // namespace envmap::cli
