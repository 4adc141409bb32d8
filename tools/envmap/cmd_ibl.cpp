// envmap ibl IN [--specular S.exr] [--irradiance I.exr] [--dfg D.exr] [--sh]: prefiltered
// image-based lighting (envmap/ibl.h, docs/ibl.md).
#include "cli.h"
#include "options.h"

#include <envmap/convention.h>
#include <envmap/convert.h>
#include <envmap/features.h>
#include <envmap/gpu.h>
#include <envmap/ibl.h>
#include <envmap/io.h>
#include <envmap/parallel.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace envmap::cli {

namespace {

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"specular", true, "write the GGX-prefiltered cube, one mip level per roughness, to FILE (.exr, .ktx2 or .dds)", "FILE"},
        {"irradiance", true, "write the irradiance cube (E/pi, cell grid) to FILE", "FILE"},
        {"dfg", true, "write the split-sum DFG table (R: scale A, G: bias B, B: A + B) to FILE", "FILE"},
        {"sun", false, "find the sun (the brightest small source) and take it out of the map as a directional light: "
                       "its direction, solid angle and irradiance go to --json, the outputs hold the sky", ""},
        {"keep-sun", false, "with --sun: report the sun but leave it in the map", ""},
        {"sun-radius", true, "with --sun: the cone about the brightest texel that may hold the sun (degrees, default 5)", "DEG"},
        {"sun-threshold", true, "with --sun: a sun texel is this many times brighter than the sky around (default 20)", "K"},
        {"convention", true, "the convention the specular and irradiance cubes are stored in (docs/conventions.md; "
                             "default opengl); SH and the sun's direction stay in libenvmap's frame", "C"},
        {"sheen", true, "write the Charlie sheen albedo table (one channel, the DFG table's axes) to FILE", "FILE"},
        {"sh", false, "print the 9 order-2 SH coefficients per channel (radiance projection; --json: \"sh\")"},
        {"size", true, "face size of the specular cube's level 0, a power of two (default 128)", "N"},
        {"levels", true, "specular mip levels (default: down to 4 x 4 faces)", "L"},
        {"roughness", true, "perceptual roughness of each level, comma-separated (default: level / (levels - 1))", "R,.."},
        {"alpha", true, "GGX alpha from perceptual roughness r: squared (default, alpha = r^2) | linear (alpha = r)", "M"},
        {"exact", false, "the exact convolution over the source texels instead of filtered importance sampling"},
        {"samples", true, "importance samples per texel (default 256)", "S"},
        {"target-error", true, "choose each level's sample count from this relative RMSE, measured against the exact sum "
                               "at --probes texels (instead of --samples)", "E"},
        {"probes", true, "with --target-error: texels at which the error is measured (default 128)", "N"},
        {"lod-bias", true, "importance: added to each sample's mip level (default 1, Krivanek and Colbert 2008)", "B"},
        {"cutoff", true, "exact: the share of the GGX lobe's energy dropped beyond its cutoff cone (default 0.001)", "E"},
        {"device", true, "where the fast specular chain runs: cpu (default) | gpu (headless OpenGL 4.5; not with "
                         "--exact) | auto (gpu if a context can be made, else cpu)", "D"},
        {"source-size", true, "face size of the source cube both methods read (default: --size)", "N"},
        {"error", false, "also compute the other method and report each level's relative RMSE against the exact one"},
        {"irradiance-size", true, "face size of the irradiance cube (default 32)", "N"},
        {"irradiance-source", true, "face size of the source cube the irradiance sums (default 32)", "N"},
        {"sh-convention", true, "basis of the printed SH: three (default: Ramamoorthi-Hanrahan, three.js) | cmgen "
                                "(Condon-Shortley phase, as cmgen's --sh-output)", "C"},
        {"sh-window", true, "window of the SH bands against ringing: none (default) | hann | lanczos", "W"},
        {"dfg-size", true, "edge of the DFG and sheen tables (default 128)", "N"},
        {"dfg-samples", true, "samples per DFG or sheen texel (default 1024)", "S"},
        {"pixel-type", true, "half | float | (.ktx2, .dds) b10g11r11 | e5b9g9r9 (default: half for .ktx2 and .dds, "
                             "float for .exr)", "T"},
        {"threads", true, "worker threads (default 0 = all cores); output is identical for any count", "N"},
        {"json", false, "print the result as JSON on stdout"},
        {"quiet", false, "no progress bar or warnings"},
        {"help", false, "this text"},
    };
    for (auto& o : readOptionSpecs()) s.push_back(o);
    return s;
}

int positiveInt(const Args& a, const char* name, int fallback) {
    const int v = a.getInt(name, fallback);
    if (v <= 0) throw Error(Error::Kind::Usage, std::string("--") + name + " must be positive");
    return v;
}

// The write options of one output: the pixel type of --pixel-type, else half for texture
// containers and float for the rest.
WriteOptions writeOptionsFor(const Args& a, const std::string& path) {
    WriteOptions w;
    w.threads = a.getInt("threads", 0);
    const std::string type = a.get("pixel-type", isTextureContainer(path) ? "half" : "float");
    const std::optional<PackedFloat> packed = parseMode<PackedFloat>(type);
    if (type != "half" && type != "float" && !packed)
        throw Error(Error::Kind::Usage, "--pixel-type must be half, float or (KTX2, DDS) " + modeList<PackedFloat>() +
                                            ", not '" + type + "'");
    if (packed && !isTextureContainer(path))
        throw Error(Error::Kind::Usage, "--pixel-type " + type + " is a texture container's packed float: " + path +
                                            " is not a .ktx2 or .dds file");
    w.half = type == "half";
    if (packed) w.packed = *packed;
    if (isTextureContainer(path)) return w;
    // A cell-grid cube in any other file: the layout outputTarget gives for that grid.
    w.layout = outputTarget(Format::Cube, path, Layout::Auto, Grid::Cell).layout;
    return w;
}

nlohmann::json shJson(const ShCoefficients& raw, const ShCoefficients& irradiance, ShWindow window, bool cmgen) {
    auto triples = [](const ShCoefficients& c) {
        nlohmann::json t = nlohmann::json::array();
        for (const Vec3d& v : c.c) t.push_back({v.x, v.y, v.z});
        return t;
    };
    const std::string basis = cmgen ? "real SH of order 2 with the Condon-Shortley phase (Filament's cmgen): index "
                                      "l(l+1)+m, y0..y8 = 1, -y, z, -x, xy, -yz, 3z^2-1, -xz, x^2-y^2 times the "
                                      "constants of Ramamoorthi & Hanrahan 2001; libenvmap frame, +Y up"
                                    : "real SH of order 2, Ramamoorthi & Hanrahan 2001 eq. 3 (three.js SphericalHarmonics3 "
                                      "order and signs, no Condon-Shortley phase): index l(l+1)+m, y0..y8 = 1, y, z, x, "
                                      "xy, yz, 3z^2-1, xz, x^2-y^2 times their constants; libenvmap frame, +Y up";
    return {{"convention", cmgen ? "cmgen" : "three"},
            {"basis", basis},
            {"scaling", "radiance: L_lm = integral of L y_lm over the sphere (three.js SphericalHarmonics3)"},
            {"window", std::string(modeName(window))},
            {"coefficients", triples(raw)},
            {"irradiance_scaling", "A_l L_lm / pi, A = (pi, 2pi/3, pi/4): sum c_lm y_lm(n) = E(n)/pi"},
            {"irradiance_coefficients", triples(irradiance)}};
}

}  // namespace

std::vector<OptionSpec> iblOptions() { return spec(); }

int cmdIbl(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap ibl IN [--specular FILE] [--irradiance FILE] [--dfg FILE] [--sheen FILE] [--sh] [options]",
                               "Prefiltered image-based lighting from IN (any format): a GGX specular cube with one mip\n"
                               "level per roughness (split sum, n = v = r), the irradiance cube (E/pi), the nine SH\n"
                               "coefficients, the DFG table and the sheen table. docs/ibl.md has the math and the measured errors.",
                               sp);
        return kOk;
    }
    if (a.positional().size() != 1) throw Error(Error::Kind::Usage, "ibl needs one input IN (see --help)");
    const std::string& in = a.positional()[0];
    const std::string specularPath = a.get("specular"), irradiancePath = a.get("irradiance"), dfgPath = a.get("dfg");
    const std::string sheenPath = a.get("sheen");
    const bool wantSh = a.has("sh");
    const bool wantSun = a.has("sun");
    if (specularPath.empty() && irradiancePath.empty() && dfgPath.empty() && sheenPath.empty() && !wantSh && !wantSun)
        throw Error(Error::Kind::Usage, "ibl writes nothing without --specular, --irradiance, --dfg, --sheen, --sh or --sun");
    refuseUnless(a, wantSun, {"keep-sun", "sun-radius", "sun-threshold"}, "without --sun");
    const bool json = a.has("json"), quiet = a.has("quiet");
    refuseUnless(a, !specularPath.empty(), {"size", "levels", "roughness", "alpha", "exact", "samples", "lod-bias", "cutoff", "source-size", "error",
                  "target-error", "probes", "device"},
                 "without --specular");
    refuseUnless(a, !irradiancePath.empty(), {"irradiance-size", "irradiance-source"}, "without --irradiance");
    refuseUnless(a, wantSh, {"sh-window", "sh-convention"}, "without --sh");
    refuseUnless(a, !dfgPath.empty() || !sheenPath.empty(), {"dfg-size", "dfg-samples"}, "without --dfg or --sheen");

    SpecularOptions so;
    so.size = positiveInt(a, "size", 128);
    so.levels = a.has("levels") ? positiveInt(a, "levels", 1) : 0;
    for (const std::string& r : splitList(a.get("roughness"))) {
        char* end = nullptr;
        const double v = std::strtod(r.c_str(), &end);
        if (r.empty() || *end != '\0') throw Error(Error::Kind::Usage, "--roughness: '" + r + "' is not a number");
        so.roughness.push_back(v);
    }
    const std::string alpha = a.get("alpha", "squared");
    if (alpha != "squared" && alpha != "linear")
        throw Error(Error::Kind::Usage, "--alpha must be squared or linear, not '" + alpha + "'");
    so.squareRoughness = alpha == "squared";
    so.method = a.has("exact") ? PrefilterMethod::Exact : PrefilterMethod::Importance;
    so.samples = positiveInt(a, "samples", 256);
    refuseUnless(a, a.has("target-error"), {"probes"}, "without --target-error");
    if (a.has("target-error")) {
        if (a.has("exact")) throw Error(Error::Kind::Usage, "--target-error chooses the fast method's samples: not with --exact");
        if (a.has("samples")) throw Error(Error::Kind::Usage, "--target-error chooses the sample count: not with --samples");
        so.targetError = a.getDouble("target-error", 0.0);
        if (!(so.targetError > 0 && so.targetError < 1))
            throw Error(Error::Kind::Usage, "--target-error must lie in (0, 1) (a relative RMSE)");
        so.probes = positiveInt(a, "probes", 128);
    }
    so.cutoff = a.getDouble("cutoff", 1e-3);
    so.lodBias = a.getDouble("lod-bias", 1.0);
    if (!std::isfinite(so.lodBias)) throw Error(Error::Kind::Usage, "--lod-bias must be a finite number");
    so.sourceSize = a.has("source-size") ? positiveInt(a, "source-size", 1) : 0;
    so.threads = a.getInt("threads", 0);
    if (so.threads < 0) throw Error(Error::Kind::Usage, "--threads must be 0 (all cores) or positive");
    // --device: where the specular chain runs (GL is loaded only when the GPU is asked for).
    const Device device = parseModeOrThrow<Device>(a.get("device", "cpu"), "--device");
    if (device == Device::Gpu && so.method == PrefilterMethod::Exact)
        throw Error(Error::Kind::Usage, "--exact runs on the CPU only: the GPU computes the fast chain (drop --device gpu "
                                        "or --exact)");
    if (!specularPath.empty()) {
        specularRoughness(so);  // the option errors before the input is read
        if (!isTextureContainer(specularPath) && extensionOf(specularPath) != ".exr")
            throw Error(Error::Kind::Usage, "--specular " + specularPath + ": the mip-mapped cube is written to .exr, .ktx2 "
                                                "or .dds");
    }
    IrradianceOptions io;
    io.size = positiveInt(a, "irradiance-size", 32);
    io.sourceSize = positiveInt(a, "irradiance-source", 32);
    io.threads = so.threads;
    const ShWindow window = parseModeOrThrow<ShWindow>(a.get("sh-window", "none"), "--sh-window");
    const std::string shConvention = a.get("sh-convention", "three");
    if (shConvention != "three" && shConvention != "cmgen")
        throw Error(Error::Kind::Usage, "--sh-convention must be three or cmgen, not '" + shConvention + "'");
    const bool cmgenSh = shConvention == "cmgen";
    const Convention convention =
        a.has("convention") ? parseModeOrThrow<Convention>(a.get("convention"), "--convention") : Convention::OpenGl;
    requireConventionFormat(convention, Format::Cube);
    refuseUnless(a, !specularPath.empty() || !irradiancePath.empty(), {"convention"}, "without --specular or --irradiance");
    SunOptions sunOptions;
    sunOptions.radius = a.getDouble("sun-radius", 5.0);
    sunOptions.threshold = a.getDouble("sun-threshold", 20.0);
    sunOptions.threads = so.threads;
    checkSunOptions(sunOptions);  // before the input is read
    DfgOptions dop;
    dop.size = positiveInt(a, "dfg-size", 128);
    dop.samples = positiveInt(a, "dfg-samples", 1024);
    dop.squareRoughness = so.squareRoughness;
    dop.threads = so.threads;

    for (const std::string& p : {specularPath, irradiancePath, dfgPath, sheenPath})
        if (!p.empty()) checkOutput(p, writeOptionsFor(a, p));

    // The GPU last: every usage error comes first, and a missing GPU (exit 5) before the input is read.
    bool onGpu = false;
    if (!specularPath.empty() && device != Device::Cpu && so.method == PrefilterMethod::Importance) {
        const GpuInfo gi = gpuInfo();
        if (device == Device::Gpu && !gi.available)
            throw Error(Error::Kind::Unsupported, "--device gpu: no GPU context (" + gi.reason + "); use --device cpu");
        if (!gi.available) warn("--device auto: the specular chain runs on the CPU (" + gi.reason + ")", quiet);
        onGpu = gi.available;
    }

    Stopwatch clock;
    Progress progress("reading", !json && !quiet);
    progress(0.0);
    FileInfo info;
    chargeMemory(kInput, "reading " + in);
    EnvMap src = readInput(in, readOptionsFrom(a), quiet, &info);
    const double readSeconds = clock.lap();
    chargeMemory(kUsage, "the prefiltered maps of --size " + std::to_string(so.size));

    nlohmann::json j;
    j["input"] = {{"path", in}, {"format", toString(src.format())}, {"size", src.size()}, {"grid", toString(src.grid())},
                  {"decided", decidedJson(info)}};
    j["threads"] = resolveThreads(so.threads);
    std::vector<std::string> written;
    WriteReport reports;
    auto note = [&](const WriteReport& r) {
        for (const auto& f : r.files) written.push_back(f);
        reports.clampedHalf += r.clampedHalf;
        reports.clampedLdr += r.clampedLdr;
        reports.negativeZeroed += r.negativeZeroed;
        reports.clampedRgbe += r.clampedRgbe;
        reports.nonFiniteZeroed += r.nonFiniteZeroed;
        for (const auto& s : r.staleTempsRemoved) reports.staleTempsRemoved.push_back(s);
    };
    nlohmann::json seconds = {{"read", readSeconds}};

    if (wantSun) {
        const Sun sun = a.has("keep-sun") ? findSun(src, sunOptions) : extractSun(src, sunOptions);
        seconds["sun"] = clock.lap();
        auto rgb = [](const Vec3d& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
        j["sun"] = {{"found", sun.found}, {"removed", sun.found && !a.has("keep-sun")},
                    {"peak_over_sky", sun.peakOverSky}, {"sky", rgb(sun.sky)}};
        if (sun.found) {
            j["sun"].update({{"direction", rgb(sun.direction)},
                             {"frame", "libenvmap's (OpenGL cube map axes, +Y up)"},
                             {"direction_world", rgb(conventionFacts(convention).world.matrix() * sun.direction)},
                             {"world", std::string(modeName(convention)) + "'s world axes (" +
                                           std::string(conventionFacts(convention).up) + " up)"},
                             {"angular_radius_degrees", sun.angularRadius * 180.0 / kPi<double>},
                             {"solid_angle", sun.solidAngle}, {"texels", sun.texels},
                             {"radiance", rgb(sun.radiance)}, {"irradiance", rgb(sun.irradiance)}, {"share", sun.share}});
        }
        if (!json && !quiet) {
            std::ostringstream o;
            o << std::setprecision(6);
            if (sun.found)
                o << "sun: direction " << sun.direction.x << " " << sun.direction.y << " " << sun.direction.z << ", radius "
                  << sun.angularRadius * 180.0 / kPi<double> << " deg, irradiance " << sun.irradiance.x << " "
                  << sun.irradiance.y << " " << sun.irradiance.z << " (" << 100.0 * sun.share << "% of the map)"
                  << (a.has("keep-sun") ? ", left in the map\n" : ", removed from the map\n");
            else
                o << "sun: none (the brightest texel is " << sun.peakOverSky << " times the sky around it)\n";
            std::cout << o.str();
        }
    } else {
        j["sun"] = nullptr;
    }

    if (!specularPath.empty()) {
        progress.phase("specular");
        so.progress = progress.callback();
        GpuTimings gpuTimes;
        const SpecularChain chain = onGpu ? prefilterSpecularGpu(src, so, &gpuTimes) : prefilterSpecular(src, so);
        seconds["specular"] = clock.lap();
        std::vector<double> error(chain.levels.size(), std::nan(""));
        std::vector<double> otherSeconds(chain.levels.size(), std::nan(""));
        if (a.has("error")) {
            progress.phase("reference");
            SpecularOptions other = so;
            other.method = so.method == PrefilterMethod::Exact ? PrefilterMethod::Importance : PrefilterMethod::Exact;
            const SpecularChain ref = prefilterSpecular(src, other);
            for (std::size_t l = 0; l < chain.levels.size(); ++l) {
                const bool thisExact = so.method == PrefilterMethod::Exact;
                error[l] = relativeRmse(thisExact ? ref.levels[l] : chain.levels[l], thisExact ? chain.levels[l] : ref.levels[l]);
                otherSeconds[l] = ref.info[l].seconds;
            }
            seconds["reference"] = clock.lap();
        }
        progress.phase("writing");
        if (convention == Convention::OpenGl) {
            note(writeCubeMipChain(chain.levels, specularPath, writeOptionsFor(a, specularPath)));
        } else {
            std::vector<EnvMap> stored;
            for (const EnvMap& level : chain.levels) stored.push_back(inConvention(level, convention, so.threads));
            note(writeCubeMipChain(stored, specularPath, writeOptionsFor(a, specularPath)));
        }
        seconds["write_specular"] = clock.lap();
        nlohmann::json levels = nlohmann::json::array();
        for (std::size_t l = 0; l < chain.info.size(); ++l) {
            const SpecularLevel& s = chain.info[l];
            const bool exact = so.method == PrefilterMethod::Exact && s.alpha > 0;
            levels.push_back({{"level", l}, {"size", s.size}, {"roughness", s.roughness}, {"alpha", s.alpha},
                              {"seconds", s.seconds}, {"device", std::string(modeName(s.device))},
                              {"samples", s.samples > 0 ? nlohmann::json(s.samples) : nlohmann::json(nullptr)},
                              {"cutoff_degrees", exact ? nlohmann::json(s.cutoffAngle * 180.0 / kPi<double>) : nlohmann::json(nullptr)},
                              {"dropped_energy", exact ? nlohmann::json(s.droppedEnergy) : nlohmann::json(nullptr)},
                              {"estimated_error", s.estimatedError >= 0 ? nlohmann::json(s.estimatedError) : nlohmann::json(nullptr)},
                              {"target_met", s.estimatedError >= 0 ? nlohmann::json(s.targetMet) : nlohmann::json(nullptr)},
                              {"rmse_fast_vs_exact", std::isnan(error[l]) ? nlohmann::json(nullptr) : nlohmann::json(error[l])},
                              {"reference_seconds", std::isnan(otherSeconds[l]) ? nlohmann::json(nullptr) : nlohmann::json(otherSeconds[l])}});
        }
        j["specular"] = {{"file", specularPath}, {"method", std::string(modeName(so.method))},
                         {"convention", std::string(modeName(convention))},
                         {"samples", so.method == PrefilterMethod::Importance && so.targetError == 0 ? nlohmann::json(so.samples)
                                                                                                     : nlohmann::json(nullptr)},
                         {"target_error", so.targetError > 0 ? nlohmann::json(so.targetError) : nlohmann::json(nullptr)},
                         {"lod_bias", so.method == PrefilterMethod::Importance ? nlohmann::json(so.lodBias) : nlohmann::json(nullptr)},
                         {"cutoff", so.method == PrefilterMethod::Exact ? nlohmann::json(so.cutoff) : nlohmann::json(nullptr)},
                         {"source_size", so.sourceSize ? so.sourceSize : so.size},
                         {"alpha", so.squareRoughness ? "roughness^2" : "roughness"},
                         {"weighting", "split sum, n = v = r: sum L D(h) (n.l) / sum D(h) (n.l) (Karis 2013)"},
                         {"device", onGpu ? "gpu" : "cpu"},
                         {"levels", levels}};
        if (onGpu) {
            const GpuInfo& gi = GpuContext::shared().info();
            j["specular"]["gpu"] = {{"renderer", gi.glRenderer}, {"version", gi.glVersion}, {"platform", gi.platform}};
            j["specular"]["timings"] = {{"prepare", gpuTimes.prepare}, {"compile", gpuTimes.compile},
                                        {"upload", gpuTimes.upload}, {"draw", gpuTimes.draw},
                                        {"readback", gpuTimes.readback}, {"total", gpuTimes.total},
                                        {"passes", gpuTimes.passes}};
        }
        if (!json && !quiet && a.has("error"))
            for (std::size_t l = 0; l < chain.info.size(); ++l)
                std::cerr << "level " << l << " roughness " << chain.info[l].roughness << ": relative RMSE fast vs exact "
                          << error[l] << "\n";
    } else {
        j["specular"] = nullptr;
    }
    if (!irradiancePath.empty()) {
        progress.phase("irradiance");
        io.progress = progress.callback();
        const EnvMap e = irradianceCube(src, io);
        seconds["irradiance"] = clock.lap();
        note(writeEnvMap(convention == Convention::OpenGl ? e : inConvention(e, convention, so.threads), irradiancePath,
                         writeOptionsFor(a, irradiancePath)));
        seconds["write_irradiance"] = clock.lap();
        j["irradiance"] = {{"file", irradiancePath}, {"size", io.size}, {"source_size", io.sourceSize},
                           {"scaling", "E(n)/pi"}, {"convention", std::string(modeName(convention))}};
    } else {
        j["irradiance"] = nullptr;
    }
    if (wantSh) {
        const ShCoefficients three = windowSh(projectSh(src, so.threads), window);
        const ShCoefficients raw = cmgenSh ? condonShortleyPhase(three) : three;
        seconds["sh"] = clock.lap();
        j["sh"] = shJson(raw, cmgenSh ? condonShortleyPhase(shIrradianceCoefficients(three)) : shIrradianceCoefficients(three),
                         window, cmgenSh);
        if (!json) {
            std::ostringstream o;
            o << std::setprecision(9);
            o << "sh (radiance L_lm, " << (cmgenSh ? "cmgen's basis (Condon-Shortley phase)" : "Ramamoorthi-Hanrahan basis")
              << ", window " << modeName(window) << "):\n";
            for (int i = 0; i < 9; ++i)
                o << "  " << i << "  " << raw.c[std::size_t(i)].x << " " << raw.c[std::size_t(i)].y << " "
                  << raw.c[std::size_t(i)].z << "\n";
            std::cout << o.str();
        }
    } else {
        j["sh"] = nullptr;
    }
    // The two 2D tables: the split-sum DFG table and the sheen albedo, on the same axes.
    struct Table {
        const char* key;
        const std::string& path;
        Image (*make)(const DfgOptions&);
        const char* channels;
    };
    for (const Table& t : {Table{"dfg", dfgPath, dfgTable, "R: A (scale of F0), G: B (bias), B: A + B"},
                           Table{"sheen", sheenPath, sheenTable,
                                 "Y: the Charlie sheen's directional albedo (Estevez-Kulla D, Neubelt-Pettineo V)"}}) {
        if (t.path.empty()) {
            j[t.key] = nullptr;
            continue;
        }
        const Image lut = t.make(dop);
        seconds[t.key] = clock.lap();
        note(writeImage(lut, t.path, writeOptionsFor(a, t.path)));
        j[t.key] = {{"file", t.path}, {"size", dop.size}, {"samples", dop.samples}, {"channels", t.channels},
                    {"axes", "x: n.v = (i + 0.5) / size, y: perceptual roughness (j + 0.5) / size, top row first"}};
    }
    progress(1.0);
    progress.finish();
    warnIfGuessed(in, info, src, quiet);
    warnWriteReport(reports, quiet);
    j["files"] = written;
    j["seconds"] = seconds;
    if (json) printJson(j);
    else if (!quiet)
        printWritten(written);
    return kOk;
}

}  // namespace envmap::cli
