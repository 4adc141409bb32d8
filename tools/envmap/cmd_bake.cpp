// envmap bake SCENE OUT --at x,y,z: bake a cube map at a point of a glTF/OBJ scene, by
// ray tracing (Embree) or rasterising six 90-degree cameras (GPU), then write it in any
// cube layout or convert it to another format (docs/baking.md).
#include "cli.h"
#include "options.h"

#include <envmap/bake.h>
#include <envmap/convert.h>
#include <envmap/io.h>
#include <envmap/parallel.h>
#include <envmap/scene.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace envmap::cli {

namespace {

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"at", true, "probe position x,y,z (world units)", "X,Y,Z"},
        {"probe", true, "probe at a named node: glTF node origin, OBJ object's bounding-box centre", "NAME"},
        {"probes", true, "many probes from one scene load and BVH: a JSON file holding {\"grid\": {\"min\": [x,y,z], "
                         "\"max\": [x,y,z], \"count\": [nx,ny,nz]}} or {\"positions\": [[x,y,z], ...]}; OUT names "
                         "each probe's file with {i} (its index) or {x} {y} {z} (its grid cell)", "FILE"},
        {"size", true, "cube face edge in texels (default 256)", "N"},
        {"method", true, "embree (CPU ray tracing, default) | raster (GPU, six 90-degree cameras)", "M"},
        {"spp", true, "samples per texel, a square: 1, 4, 9, 16, ... (default 1)", "N"},
        {"jitter", false, "embree: jitter samples within their strata (deterministic, --seed)"},
        {"seed", true, "jitter seed (default 0)", "S"},
        {"shadows", false, "embree: trace shadow rays to the lights (not part of the common model)"},
        {"near", true, "near plane distance (default 0.001)", "D"},
        {"background", true, "environment map that rays hitting nothing see (overrides the scene's)", "FILE"},
        {"no-scene-background", false, "ignore a background named inside the scene"},
        {"light", true, "add lights: dir:X,Y,Z:R,G,B (X,Y,Z = direction the light travels, RGB in lux) or "
                        "point:X,Y,Z:R,G,B (position, candela); several separated by ';'", "SPEC"},
        {"no-textures", false, "ignore textures (factors only)"},
        {"confine-scene", false, "refuse files the scene names outside its folder (buffers, images, material "
                                 "libraries, textures, its background): for scenes from untrusted sources"},
        {"max-triangles", true, "the most triangles the scene may hold once glTF nodes instance their meshes "
                                "(default 20000000; 0: no limit)", "N"},
        {"to", true, "convert the baked cube to this format: " + modeChoices<Format>(), "F"},
        {"to-size", true, "size of the converted map (default: matched to the cube)", "N"},
        {"threads", true, "embree: worker threads (default 0 = all cores); output identical for any count", "N"},
        {"json", false, "print the result as JSON on stdout"},
        {"quiet", false, "no progress bar or warnings"},
        {"help", false, "this text"},
    };
    s.push_back(memoryOptionSpec());
    for (auto& o : outputOptionSpecs()) s.push_back(o);
    for (auto& o : toneOptionSpecs()) s.push_back(o);
    return s;
}

std::vector<std::string> splitOn(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep))
        if (!item.empty()) out.push_back(item);
    return out;
}

Vec3f parseTriple(const std::string& s, const std::string& what) {
    const auto parts = splitOn(s, ',');
    if (parts.size() != 3) throw Error(Error::Kind::Usage, what + ": expected three numbers x,y,z, got '" + s + "'");
    Vec3f v;
    for (int i = 0; i < 3; ++i) {
        try {
            std::size_t pos = 0;
            v[i] = std::stof(parts[std::size_t(i)], &pos);
            if (pos != parts[std::size_t(i)].size() || !std::isfinite(v[i])) throw std::invalid_argument(s);
        } catch (const std::exception&) {
            throw Error(Error::Kind::Usage, what + ": '" + parts[std::size_t(i)] + "' is not a finite number");
        }
    }
    return v;
}

std::vector<SceneLight> parseLights(const std::string& specs) {
    std::vector<SceneLight> lights;
    for (const auto& one : splitOn(specs, ';')) {
        const auto f = splitOn(one, ':');
        if (f.size() != 3 || (f[0] != "dir" && f[0] != "point"))
            throw Error(Error::Kind::Usage, "--light: expected dir:X,Y,Z:R,G,B or point:X,Y,Z:R,G,B, got '" + one + "'");
        SceneLight l;
        l.name = "--light " + one;
        l.color = parseTriple(f[2], "--light colour");
        if (f[0] == "dir") {
            l.type = LightType::Directional;
            auto d = safeNormalize(parseTriple(f[1], "--light direction"));
            if (!d) throw Error(Error::Kind::Usage, "--light: the direction must not be zero");
            l.direction = *d;
        } else {
            l.type = LightType::Point;
            l.position = parseTriple(f[1], "--light position");
        }
        lights.push_back(l);
    }
    return lights;
}

// The bake options the command line sets; the grid and the probe position are decided later.
BakeOptions bakeOptionsFrom(const Args& a) {
    BakeOptions bo;
    bo.method = parseModeOrThrow<BakeMethod>(a.get("method", "embree"), "--method");
    bo.size = a.getInt("size", 256);
    bo.spp = a.getInt("spp", 1);
    bo.jitter = a.has("jitter");
    bo.seed = std::uint32_t(a.getInt("seed", 0));
    bo.shadows = a.has("shadows");
    bo.nearPlane = a.getDouble("near", 1e-3);
    bo.threads = a.getInt("threads", 0);
    return bo;
}

// The scene file with the --light lights added.
Scene loadBakeScene(const Args& a, const std::string& path, SceneReport& sr) {
    SceneOptions so;
    so.background = a.get("background");
    so.sceneBackground = !a.has("no-scene-background");
    so.textures = !a.has("no-textures");
    so.confine = a.has("confine-scene");
    if (a.has("max-triangles")) {
        const double n = a.getDouble("max-triangles", 0);
        if (!(n >= 0 && n <= 9e18) || n != std::floor(n))
            throw Error(Error::Kind::Usage, "--max-triangles must be a whole number >= 0 (0: no limit), got '" +
                                                a.get("max-triangles") + "'");
        so.maxTriangles = std::int64_t(n);
    }
    Scene scene = loadScene(path, so, &sr);
    if (a.has("light"))
        for (auto& l : parseLights(a.get("light"))) scene.lights.push_back(l);
    return scene;
}

// One probe of --probes: its position, index and grid cell (for a list: its index, 0, 0).
struct ProbeSpot {
    Vec3d position;
    int index = 0;
    int cell[3] = {0, 0, 0};
};

Vec3d tripleOf(const nlohmann::json& v, const std::string& where) {
    if (!v.is_array() || v.size() != 3)
        throw Error(Error::Kind::Input, where + ": expected three numbers [x, y, z], got " + v.dump());
    Vec3d out;
    for (int i = 0; i < 3; ++i) {
        if (!v[std::size_t(i)].is_number() || !std::isfinite(v[std::size_t(i)].get<double>()))
            throw Error(Error::Kind::Input, where + ": " + v[std::size_t(i)].dump() + " is not a finite number");
        out[i] = v[std::size_t(i)].get<double>();
    }
    return out;
}

// The probes of a --probes file: a grid (x fastest, then y, then z; count 1 on an axis puts its
// probes at the middle of min and max) or a list of positions.
std::vector<ProbeSpot> readProbes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(Error::Kind::Input, path + ": cannot open the probe file");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw Error(Error::Kind::Input, path + ": not valid JSON: " + e.what());
    }
    std::vector<ProbeSpot> spots;
    if (j.is_object() && j.contains("grid") && !j.contains("positions")) {
        const auto& g = j["grid"];
        if (!g.is_object() || !g.contains("min") || !g.contains("max") || !g.contains("count"))
            throw Error(Error::Kind::Input, path + ": \"grid\" needs \"min\", \"max\" and \"count\"");
        const Vec3d lo = tripleOf(g["min"], path + ": grid min"), hi = tripleOf(g["max"], path + ": grid max");
        int n[3];
        const auto& c = g["count"];
        for (int i = 0; i < 3; ++i) {
            if (!c.is_array() || c.size() != 3 || !c[std::size_t(i)].is_number_integer() || c[std::size_t(i)].get<long long>() < 1 ||
                c[std::size_t(i)].get<long long>() > 4096)
                throw Error(Error::Kind::Input, path + ": grid count must be three integers [nx, ny, nz] in 1..4096, got " +
                                                    c.dump());
            n[i] = c[std::size_t(i)].get<int>();
        }
        if (double(n[0]) * n[1] * n[2] > 1e6)
            throw Error(Error::Kind::Input, path + ": the grid has more than a million probes");
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x) {
                    ProbeSpot s;
                    const int k[3] = {x, y, z};
                    for (int a = 0; a < 3; ++a) {
                        const double t = n[a] == 1 ? 0.5 : double(k[a]) / double(n[a] - 1);
                        s.position[a] = lo[a] + (hi[a] - lo[a]) * t;
                        s.cell[a] = k[a];
                    }
                    s.index = int(spots.size());
                    spots.push_back(s);
                }
    } else if (j.is_object() && j.contains("positions") && !j.contains("grid")) {
        const auto& list = j["positions"];
        if (!list.is_array() || list.empty()) throw Error(Error::Kind::Input, path + ": \"positions\" must be a non-empty array");
        for (std::size_t i = 0; i < list.size(); ++i) {
            ProbeSpot s;
            s.position = tripleOf(list[i], path + ": positions[" + std::to_string(i) + "]");
            s.index = int(i);
            s.cell[0] = int(i);
            spots.push_back(s);
        }
    } else {
        throw Error(Error::Kind::Input, path + ": a probe file is {\"grid\": {\"min\", \"max\", \"count\"}} or "
                                               "{\"positions\": [[x, y, z], ...]}");
    }
    return spots;
}

// OUT with {i} (the probe's index) and {x} {y} {z} (its grid cell) replaced.
std::string probePath(const std::string& pattern, const ProbeSpot& s) {
    std::string out;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] == '{' && i + 2 < pattern.size() && pattern[i + 2] == '}') {
            const char key = pattern[i + 1];
            const int value = key == 'i' ? s.index : key == 'x' ? s.cell[0] : key == 'y' ? s.cell[1] : key == 'z' ? s.cell[2] : -1;
            if (value >= 0) {
                out += std::to_string(value);
                i += 2;
                continue;
            }
        }
        out += pattern[i];
    }
    return out;
}

void printBakeJson(const std::string& scenePath, const Scene& scene, const SceneReport& sr, const BakeOptions& bo,
                   const BakeReport& br, const WriteReport& wr, const EnvMap& written, const WriteOptions& wo,
                   const ConvertStats& cs) {
    nlohmann::json j;
    j["scene"] = {{"path", scenePath},
                  {"meshes", scene.meshes.size()},
                  {"triangles", scene.triangleCount()},
                  {"materials", scene.materials.size()},
                  {"textures_decoded", sr.texturesDecoded},
                  {"textures_missing", sr.texturesMissing},
                  {"lights", scene.lights.size()},
                  {"background", scene.backgroundPath},
                  {"dropped_nonfinite", sr.droppedNonFinite},
                  {"dropped_degenerate", sr.droppedDegenerate},
                  {"warnings", sr.warnings}};
    j["probe"] = {bo.position.x, bo.position.y, bo.position.z};
    j["bake"] = {{"method", br.method},
                 {"device", br.device},
                 {"size", bo.size},
                 {"spp", br.spp},
                 {"grid", toString(bo.grid)},
                 {"shadows", bo.shadows},
                 {"ambient", {br.ambient.x, br.ambient.y, br.ambient.z}},
                 {"primary_rays", br.primaryRays},
                 {"shadow_rays", br.shadowRays},
                 {"samples", br.samples},
                 {"miss_samples", br.missSamples},
                 {"backface_samples", br.backfaceSamples},
                 {"setup_seconds", br.setupSeconds},
                 {"render_seconds", br.renderSeconds},
                 {"mrays_per_second", br.mraysPerSecond},
                 {"frames_per_second", br.framesPerSecond},
                 {"warnings", br.warnings}};
    j["output"] = {{"files", wr.files},       {"format", toString(written.format())},
                   {"layout", toString(wo.layout)}, {"size", written.size()},
                   {"grid", toString(written.grid())}, {"convert_seconds", cs.seconds}};
    printJson(j);
}

// The baked cube as OUT gets it: converted to `to` when that is not the cube, then written.
struct Written {
    EnvMap converted;  // empty for a cube
    ConvertStats stats;
    WriteReport report;
};
Written writeBaked(const Args& a, const EnvMap& cube, Format to, Grid outGrid, int threads, const std::string& out,
                   const WriteOptions& wo, bool quiet) {
    Written w;
    // The bake is in libenvmap's frame; another convention is a conversion (for a cube on its
    // own size and grid, with nearest: a texel permutation).
    const Convention convention =
        a.has("convention") ? parseModeOrThrow<Convention>(a.get("convention"), "--convention") : Convention::OpenGl;
    const bool converted = to != Format::Cube || convention != Convention::OpenGl;
    if (converted) {
        ConvertOptions co;
        co.to = to;
        co.size = to == Format::Cube ? cube.size() : a.getInt("to-size", 0);
        co.grid = outGrid;
        co.threads = threads;
        co.convention = convention;
        if (to == Format::Cube) co.filter = Filter::Nearest;
        w.converted = convert(cube, co, &w.stats);
    }
    // Exposure and tone curve for outputs that clip to [0, 1], as convert and preview apply them.
    const ToneOptions tone = toneOptionsFrom(a, out);
    const EnvMap& baked = converted ? w.converted : cube;
    if (tone.active()) {
        EnvMap toned = baked;
        toneMap(toned.storage(), tone.exposure, tone.tone);
        w.report = writeEnvMap(toned, out, wo);
    } else {
        w.report = writeEnvMap(baked, out, wo);
    }
    warnWriteReport(w.report, quiet, kClipHint);
    return w;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// --probes: one ProbeBaker (the scene loaded and its BVH built once) for every probe; each
// probe's file is written as it is done.
int bakeProbes(const Args& a, const std::string& scenePath, const Scene& scene, const SceneReport& sr, const BakeOptions& bo,
               const std::vector<ProbeSpot>& spots, double loadSeconds, Format to, Grid outGrid, const std::string& out,
               const WriteOptions& wo, bool json, bool quiet) {
    const auto t0 = std::chrono::steady_clock::now();
    ProbeBaker baker(scene, bo);
    const double setup = secondsSince(t0);
    nlohmann::json probes = nlohmann::json::array();
    BakeReport br;
    std::vector<double> seconds;
    Progress progress("baking probes", !json && !quiet);
    for (const ProbeSpot& spot : spots) {
        const auto t1 = std::chrono::steady_clock::now();
        const std::string path = probePath(out, spot);
        EnvMap cube = baker.bake(spot.position, &br);
        for (const auto& w : br.warnings) warn("probe " + std::to_string(spot.index) + ": " + w, quiet || json);
        const Written w = writeBaked(a, cube, to, outGrid, bo.threads, path, wo, quiet || json);
        seconds.push_back(secondsSince(t1));
        probes.push_back({{"index", spot.index},
                          {"position", {spot.position.x, spot.position.y, spot.position.z}},
                          {"cell", {spot.cell[0], spot.cell[1], spot.cell[2]}},
                          {"files", w.report.files},
                          {"render_seconds", br.renderSeconds},
                          {"seconds", seconds.back()}});
        if (!json && !quiet) printWritten(w.report.files);
        progress(double(seconds.size()) / double(spots.size()));
    }
    progress.finish();
    double rest = 0;
    for (std::size_t i = 1; i < seconds.size(); ++i) rest += seconds[i];
    const double perProbe = seconds.size() > 1 ? rest / double(seconds.size() - 1) : seconds[0];
    if (json) {
        nlohmann::json j;
        j["scene"] = {{"path", scenePath}, {"meshes", scene.meshes.size()}, {"triangles", scene.triangleCount()},
                      {"lights", scene.lights.size()}, {"warnings", sr.warnings}};
        j["bake"] = {{"method", br.method}, {"device", br.device}, {"size", bo.size}, {"spp", br.spp},
                     {"grid", toString(bo.grid)}, {"shadows", bo.shadows}};
        j["probes"] = probes;
        j["seconds"] = {{"scene_load", loadSeconds}, {"setup", setup}, {"first_probe", seconds[0]},
                        {"per_probe_after_first", perProbe}, {"total", loadSeconds + setup + seconds[0] + rest}};
        printJson(j);
    } else if (!quiet) {
        char b[200];
        std::snprintf(b, sizeof b, "envmap bake: %zu probes from one scene load (%.3f s) and setup (%.3f s): the first %.3f s, "
                                   "then %.3f s a probe", spots.size(), loadSeconds, setup, seconds[0], perProbe);
        std::cerr << b << std::endl;
    }
    return kOk;
}

}  // namespace

std::vector<OptionSpec> bakeOptions() { return spec(); }

int cmdBake(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap bake SCENE OUT (--at X,Y,Z | --probe NAME | --probes FILE) [options]",
                               "Bake the cube map seen from a point of SCENE (.gltf, .glb, .obj) and write OUT.\n"
                               "--probes bakes every probe of FILE with one scene load and one BVH; OUT holds {i} or {x} {y} {z}.\n"
                               "Shading (both methods): emissive + baseColour x (sum of lights E max(N.L,0)/pi + mean of the\n"
                               "background), two-sided, no shadows unless --shadows (embree only). See docs/baking.md.",
                               sp);
        return kOk;
    }
    if (a.positional().size() != 2) throw Error(Error::Kind::Usage, "bake needs SCENE and OUT (see --help)");
    const bool many = a.has("probes");
    if (int(a.has("at")) + int(a.has("probe")) + int(many) != 1)
        throw Error(Error::Kind::Usage, "bake needs exactly one of --at X,Y,Z, --probe NAME or --probes FILE");
    const std::string& scenePath = a.positional()[0];
    const std::string& out = a.positional()[1];
    const bool json = a.has("json"), quiet = a.has("quiet");

    BakeOptions bo = bakeOptionsFrom(a);
    const Format to = a.has("to") ? parseFormatOrThrow(a.get("to"), "--to") : Format::Cube;
    const OutputTarget target = outputTargetFrom(a, to, out);
    (void)toneOptionsFrom(a, out);  // its usage errors before the scene is baked
    const WriteOptions& wo = target.write;
    const Grid outGrid = target.grid;
    // A cube is baked directly on its output grid; other formats are converted from a cell-grid cube.
    bo.grid = to == Format::Cube ? outGrid : Grid::Cell;
    std::vector<ProbeSpot> spots;
    if (many) {
        spots = readProbes(a.get("probes"));
        std::set<std::string> paths;
        for (const ProbeSpot& spot : spots)
            if (!paths.insert(probePath(out, spot)).second)
                throw Error(Error::Kind::Usage, "--probes: OUT '" + out + "' names probe " + std::to_string(spot.index) +
                                                    "'s file as an earlier one's: put {i} (or {x} {y} {z} for a grid) in it");
    }
    checkOutput(many ? probePath(out, spots[0]) : out, wo);  // before the scene is loaded and baked

    SceneReport sr;
    chargeMemory(kInput, "loading " + scenePath);
    const auto loadStart = std::chrono::steady_clock::now();
    const Scene scene = loadBakeScene(a, scenePath, sr);
    const double loadSeconds = secondsSince(loadStart);
    if (many) bo.position = spots[0].position;
    else if (a.has("at")) bo.position = Vec3d(parseTriple(a.get("at"), "--at"));
    else bo.position = findNode(scene, a.get("probe"));
    for (const auto& w : sr.warnings) warn(w, quiet || json);

    const std::string request = "a bake of --size " + std::to_string(bo.size) +
                                (a.has("to-size") ? " and --to-size " + a.get("to-size") : "");
    {
        const double cube = mapTexels(Format::Cube, bo.size);
        const int toSize = a.getInt("to-size", 0);
        if (a.has("to-size") && toSize <= 0) throw Error(Error::Kind::Usage, "--to-size must be positive");
        if (a.has("to-size") && to == Format::Cube)
            throw Error(Error::Kind::Usage, "--to-size sizes the map of --to FORMAT; the cube's size is --size");
        const double converted = to == Format::Cube ? 0.0 : mapTexels(to, toSize > 0 ? toSize : defaultSize(Format::Cube, bo.size, to));
        const double written = to == Format::Cube ? cube : converted;
        checkMemory(a, request, {{"the cube", floatBytes(cube, 3)}, {"the converted map", floatBytes(converted, 3)},
                                 {"writing it", writePeakBytes(written, 3, wo.layout, out)}});
    }
    chargeMemory(kUsage, request);
    if (many) return bakeProbes(a, scenePath, scene, sr, bo, spots, loadSeconds, to, outGrid, out, wo, json, quiet);
    Progress progress("baking", !json && !quiet);
    bo.progress = progress.callback();
    BakeReport br;
    EnvMap cube = bake(scene, bo, &br);
    progress.finish();
    for (const auto& w : br.warnings) warn(w, quiet || json);

    const Written w = writeBaked(a, cube, to, outGrid, bo.threads, out, wo, quiet);
    if (json) printBakeJson(scenePath, scene, sr, bo, br, w.report, w.converted.empty() ? cube : w.converted, wo, w.stats);
    else if (!quiet)
        printWritten(w.report.files);
    return kOk;
}

}  // namespace envmap::cli
