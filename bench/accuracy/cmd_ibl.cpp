// envmap-bench ibl: the error of prefiltered image-based lighting against its run time. For
// each input and specular chain, every level of libenvmap's fast chain (filtered importance
// sampling, at a few sample counts) and of Filament's cmgen (run as a process when installed,
// bench_peers.h) is scored by its relative RMSE against libenvmap's exact chain
// (PrefilterMethod::Exact, ibl.h) on the tool's own texel grid; the irradiance of the SH (ours and
// cmgen's) against the exact irradiance cube. Writes ibl.tsv and ibl.md under --out
// (./bench-results by default: committed results under bench/results are only rewritten when
// --out names them). The math and the methods are in docs/ibl.md.
#include "bench_peers.h"
#include "bench_tool.h"
#include "cli.h"
#include "synthetic.h"

#include <envmap/analyze.h>
#include <envmap/gpu.h>
#include <envmap/ibl.h>
#include <envmap/io.h>
#include <envmap/mapping/latlong.h>
#include <envmap/parallel.h>

#include <sys/utsname.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

namespace envmap::bench {

using namespace cli;

namespace {

// The default --out: a folder in the working directory, never the committed results.
constexpr const char* kDefaultOut = "bench-results";
constexpr const char* kTsvTag = "# envmap bench ibl";

std::vector<OptionSpec> spec() {
    return {
        {"inputs", true, "inputs to run: forest, courtyard, smooth, sun (default all four)", "LIST"},
        {"data", true, "folder holding forest.exr and courtyard.exr (default ./data)", "DIR"},
        {"sizes", true, "face sizes of the specular chains' level 0, powers of two (default 64,128)", "LIST"},
        {"samples", true, "importance samples per texel of the fast chains, and cmgen's --ibl-samples (default 64,256,1024)", "LIST"},
        {"devices", true, "devices of libenvmap's fast prefilter: cpu (default), gpu (headless OpenGL; llvmpipe without a GPU)", "LIST"},
        {"irradiance-size", true, "face size of the irradiance cubes and of the source the exact one sums (default 32)", "N"},
        {"threads", true, "libenvmap's worker threads (default 0 = all cores; cmgen uses all cores)", "N"},
        {"no-cmgen", false, "do not run cmgen"},
        {"small", false, "quick run: inputs smooth,sun, size 32, samples 64,1024, irradiance 8"},
        {"out", true, "folder for ibl.tsv and ibl.md (default ./bench-results)", "DIR"},
        {"quiet", false, "no progress"},
        {"help", false, "this text"},
    };
}

// ---- inputs ------------------------------------------------------------------------------

struct Input {
    std::string name;
    EnvMap map;  // a cell-grid lat-long, what cmgen is given as it is
    std::string about;
};

Input makeInput(const std::string& name, const std::string& dataDir) {
    if (name == "forest" || name == "courtyard") {
        const std::string path = dataDir + "/" + name + ".exr";
        ReadOptions ro;
        ro.format = Format::LatLong;  // the bundled HDRIs carry no tags
        EnvMap m = readEnvMap(path, ro);
        if (m.grid() != Grid::Cell) throw Error(Error::Kind::Input, path + " is not a cell-grid lat-long");
        return {name, std::move(m), path + " (" + std::to_string(m.faceWidth()) + " x " + std::to_string(m.faceHeight()) + ")"};
    }
    if (name == "smooth")
        return {name, makeAnalytic(Format::LatLong, 1024, AnalyticEnv{}),
                "the smooth analytic environment of bench/accuracy/synthetic.h (no lobe), 1024 x 512"};
    if (name == "sun")
        return {name, makeSmallBrightSun(), "a sky of 1 with a 0.5-degree sun of radiance 1e5 in one texel of 1024 x 512"};
    throw Error(Error::Kind::Usage, "--inputs: expected forest, courtyard, smooth or sun, got '" + name + "'");
}

// ---- libenvmap's prefilter, per device ---------------------------------------------------

// The specular prefilters of libenvmap, one per device: the one place a device is added (its
// rows then fill their own `device` column in the TSV and their own columns in the tables).
struct Prefilter {
    std::string device;
    std::string timing;  // what its rows' seconds cover: "kernel" (in-process, no file I/O)
    std::function<SpecularChain(const EnvMap&, const SpecularOptions&)> run;
};

std::vector<Prefilter> prefilters(const std::vector<std::string>& devices) {
    std::vector<Prefilter> v;
    for (const std::string& d : devices) {
        if (d == "cpu") {
            v.push_back({"cpu", "kernel", [](const EnvMap& src, const SpecularOptions& o) { return prefilterSpecular(src, o); }});
        } else if (d == "gpu") {
            // The fast chain only (the exact sum runs on the CPU); a level's seconds are its
            // draws and read-back, the chain's the source cube and pyramid on the CPU too.
            const GpuInfo gi = gpuInfo();
            if (!gi.available) throw Error(Error::Kind::Unsupported, "--devices gpu: no GPU context (" + gi.reason + ")");
            v.push_back({"gpu", "kernel+readback (" + gi.glRenderer + ")",
                         [](const EnvMap& src, const SpecularOptions& o) { return prefilterSpecularGpu(src, o); }});
        } else {
            throw Error(Error::Kind::Usage, "--devices: libenvmap prefilters on cpu and gpu, not '" + d + "'");
        }
    }
    return v;
}

// ---- rows --------------------------------------------------------------------------------

struct Row {
    std::string input;
    std::string quantity;  // specular | irradiance
    int size = 0;          // specular: level 0's faces; irradiance: the cube's faces
    std::string levels;    // specular: "libenvmap" (r = l / (L - 1), down to 4 x 4) or "cmgen" (its levels)
    int level = 0, face = 0;
    double roughness = std::nan(""), alpha = std::nan("");
    std::string tool;    // libenvmap | cmgen
    std::string method;  // exact | fast | sh (libenvmap); ld | sh (cmgen)
    std::string device;  // libenvmap: cpu; cmgen: process
    int samples = 0;       // asked for (fast, cmgen's --ibl-samples); 0 where none
    int levelSamples = 0;  // taken at this level (the fast chain raises them for wide lobes)
    std::string timing;    // kernel (in-process) | process (start, EXR read, all levels, writing)
    double seconds = std::nan("");       // this level alone (kernel timings)
    double chainSeconds = std::nan("");  // the whole chain / cube / process
    double rmse = 0;                     // relative RMSE against the exact reference; 0 for it
    double energy = 0;                   // relative error of the integral over the sphere against it
    std::string options, note;
    std::string column() const {
        // The tables' column of this row.
        std::string c = tool == "cmgen" ? "cmgen" : method + " " + device;
        if (samples) c += " " + std::to_string(samples);
        return c;
    }
};

// ∫ L over the sphere, summed over the channels: the texels times their exact solid angles.
double integral(const EnvMap& m) {
    double s = 0;
    for (int f = 0; f < m.faceCount(); ++f)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const double omega = texelSolidAngle(m.format(), m.grid(), m.size(), f, x, y);
                const float* p = m.face(f).at(x, y);
                for (int k = 0; k < m.channels(); ++k) s += omega * double(p[k]);
            }
    return s;
}

// relativeRmse and the relative error of the integral (the split-sum kernel is normalised,
// so every level keeps the source's integral: docs/ibl.md) of `a` against `ref`.
void score(Row& r, const EnvMap& a, const EnvMap& ref) {
    r.rmse = relativeRmse(a, ref);
    r.energy = integral(a) / integral(ref) - 1.0;
}

// The shortest text that reads back as the same double (as accuracy.tsv keeps them).
std::string exact(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

std::string fmt(double v, int prec = 2) {
    if (!std::isfinite(v)) return "";
    std::ostringstream os;
    os << std::setprecision(prec) << v;
    return os.str();
}

// "40 s", "2.5 min".
std::string duration(double seconds) {
    return seconds < 120 ? fmt(std::max(1.0, std::round(seconds)), 3) + " s" : fmt(seconds / 60.0, 2) + " min";
}

// A relative error as a signed percentage: "+1.2%".
std::string percent(double v) {
    std::ostringstream os;
    os << std::showpos << std::setprecision(2) << 100.0 * v << "%";
    return os.str();
}

std::string machine() {
    struct utsname u {};
    std::string arch = ::uname(&u) == 0 ? u.machine : "unknown";
    if (arch == "x86_64") arch = "x86-64";
    return std::to_string(std::thread::hardware_concurrency()) + " cores " + arch;
}

std::string today() {
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    return date;
}

// One markdown table: a line per (input, size, level) of the rows `keep` selects, a column per
// Row::column in order of appearance, `cell` the text of a row.
std::string table(const std::vector<Row>& rows, const std::function<bool(const Row&)>& keep,
                  const std::function<std::string(const Row&)>& cell) {
    std::vector<std::string> columns;
    std::vector<std::string> lines;
    std::map<std::string, std::map<std::string, std::string>> cells;
    for (const Row& r : rows) {
        if (!keep(r)) continue;
        const std::string col = r.column();
        if (std::find(columns.begin(), columns.end(), col) == columns.end()) columns.push_back(col);
        std::string line = "| " + r.input + " | " + std::to_string(r.size) + " | ";
        line += r.quantity == "specular" ? std::to_string(r.level) + " (" + std::to_string(r.face) + "²) | " + fmt(r.roughness, 3) + " |"
                                         : std::to_string(r.face) + "² |";
        if (std::find(lines.begin(), lines.end(), line) == lines.end()) lines.push_back(line);
        cells[line][col] = cell(r);
    }
    if (lines.empty()) return "";
    const bool specular = lines.front().find("²) |") != std::string::npos;
    std::string md = specular ? "| input | faces | level | r |" : "| input | faces | cube |";
    for (const auto& c : columns) md += " " + c + " |";
    md += "\n|";
    for (std::size_t i = 0; i < columns.size() + (specular ? 4 : 3); ++i) md += "---|";
    md += "\n";
    for (const auto& l : lines) {
        md += l;
        for (const auto& c : columns) md += " " + cells[l][c] + " |";
        md += "\n";
    }
    return md;
}

void writeOutputs(const std::vector<Row>& rows, const std::vector<Input>& inputs, const std::string& dir,
                  const std::string& date, double totalSeconds) {
    std::filesystem::create_directories(dir);
    {
        std::ofstream tsv(dir + "/ibl.tsv.tmp");
        tsv << kTsvTag << ", " << date << ", " << machine() << "\n";
        tsv << "input\tquantity\tsize\tlevels\tlevel\tface\troughness\talpha\ttool\tmethod\tdevice\tsamples\tlevel_samples"
               "\ttiming\tseconds\tchain_seconds\trel_rmse\tenergy_err\toptions\tnote\n";
        for (const Row& r : rows)
            tsv << r.input << '\t' << r.quantity << '\t' << r.size << '\t' << r.levels << '\t' << r.level << '\t' << r.face
                << '\t' << exact(r.roughness) << '\t' << exact(r.alpha) << '\t' << r.tool << '\t' << r.method << '\t'
                << r.device << '\t' << r.samples << '\t' << r.levelSamples << '\t' << r.timing << '\t' << exact(r.seconds)
                << '\t' << exact(r.chainSeconds) << '\t' << exact(r.rmse) << '\t' << exact(r.energy) << '\t' << r.options << '\t' << r.note << '\n';
        if (!tsv) throw Error(Error::Kind::Output, "cannot write " + dir + "/ibl.tsv");
    }
    std::filesystem::rename(dir + "/ibl.tsv.tmp", dir + "/ibl.tsv");

    std::ostringstream md;
    md << "# Prefiltered IBL: error against run time\n\nGenerated by `envmap-bench ibl` on " << date << ", " << machine()
       << " (" << duration(totalSeconds) << " in all). Inputs:\n\n";
    for (const Input& in : inputs) md << "* `" << in.name << "`: " << in.about << "\n";
    md << "\nError: relative RMSE (solid-angle weighted, `relativeRmse`) against libenvmap's exact chain "
          "(`PrefilterMethod::Exact`, the lobe culled at 0.1% of its energy) from the same input, whose source "
          "cube has the chain's level-0 faces (the area filter), level by level. cmgen's levels are moved into "
          "libenvmap's faces and orientation on its own texel grid (learnt from its `--no-mirror --extract` "
          "cube, docs/peers.md), never resampled, and scored against the exact chain computed at cmgen's own "
          "roughness values. Level 0 (r = 0, the mirror: a resampling, not a prefilter) is left out. Times: "
          "`kernel` rows are libenvmap in-process on all cores (the level alone; a chain's total adds the "
          "source cube), cmgen rows a whole process (start, reading the 1024 x 512 EXR, every level, writing "
          "half-float EXRs) on all cores. One run each: the cores are shared with other work, so times vary by "
          "tens of percent.\n\n";
    md << "## Specular, libenvmap's levels (r = l / (L - 1), down to 4 x 4)\n\nEach cell: relative RMSE, seconds "
          "of the level. The fast chain takes more samples than asked where the lobe is wide "
          "(`level_samples` in the TSV), so its error there does not change with the count asked.\n\n";
    md << table(
        rows, [](const Row& r) { return r.quantity == "specular" && r.levels == "libenvmap"; },
        [](const Row& r) { return r.method == "exact" ? fmt(r.seconds) + " s" : fmt(r.rmse) + ", " + fmt(r.seconds) + " s"; });
    md << "\n## Specular, cmgen's levels (`--size` down to 16², r = 1 - sqrt(1 - m / (M - 1)))\n\n"
          "Each cell: relative RMSE, and in brackets the relative error of the level's integral over the sphere "
          "(the kernel is normalised: a level keeps the source's integral); the exact column: seconds of the level. "
          "cmgen's `--ibl-samples` is the count in its column's name.\n\n";
    md << table(
        rows, [](const Row& r) { return r.quantity == "specular" && r.levels == "cmgen"; },
        [](const Row& r) { return r.method == "exact" ? fmt(r.seconds) + " s" : fmt(r.rmse) + " (" + percent(r.energy) + ")"; });
    md << "\n## Whole chains, seconds\n\n";
    {
        // One line per input, size and level set, a column per method.
        std::vector<std::string> columns, lines;
        std::map<std::string, std::map<std::string, std::string>> cells;
        for (const Row& r : rows) {
            if (r.quantity != "specular") continue;
            const std::string col = r.column() + (r.timing == "process" ? " (process)" : "");
            if (std::find(columns.begin(), columns.end(), col) == columns.end()) columns.push_back(col);
            const std::string line = "| " + r.input + " | " + std::to_string(r.size) + " | " + r.levels + " |";
            if (std::find(lines.begin(), lines.end(), line) == lines.end()) lines.push_back(line);
            cells[line][col] = fmt(r.chainSeconds);
        }
        if (!lines.empty()) {
            md << "| input | faces | levels |";
            for (const auto& c : columns) md << " " << c << " |";
            md << "\n|---|---|---|";
            for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
            md << "\n";
            for (const auto& l : lines) {
                md << l;
                for (const auto& c : columns) md << " " << cells[l][c] << " |";
                md << "\n";
            }
        }
    }
    md << "\n## Irradiance (E / pi)\n\nReference: the exact irradiance cube (`irradianceCube`, its source a cube "
          "of the same faces). `sh`: libenvmap's order-2 SH (`projectSh` over the input's texels, then "
          "`irradianceCubeFromSh`); `cmgen`: cmgen's `--sh=3 --sh-window=no --sh-output` coefficients turned into "
          "libenvmap's basis and frame (`condonShortleyPhase`), evaluated the same way. Each cell: relative RMSE, "
          "seconds (cmgen: the process).\n\n";
    md << table(
        rows, [](const Row& r) { return r.quantity == "irradiance"; },
        [](const Row& r) {
            const double s = r.timing == "process" ? r.chainSeconds : r.seconds;
            return r.method == "exact" ? fmt(s) + " s" : fmt(r.rmse) + ", " + fmt(s) + " s";
        });
    md << "\nOptions: libenvmap `fast` is `SpecularOptions{method = Importance, samples = S, lodBias = 1}`, `exact` "
          "`{method = Exact, cutoff = 1e-3}`, both with alpha = r², `sourceSize` = the faces; cmgen runs as `cmgen "
          "-q --format=exr --size=N --no-mirror --ibl-samples=S --ibl-ld=DIR in.exr` (its other options at their "
          "defaults, `--ibl-min-lod-size=16` among them) and `cmgen -q --sh=3 --sh-window=no --sh-output=FILE "
          "in.exr`, on the input written as a float ZIP OpenEXR lat-long.\n";
    {
        std::ofstream f(dir + "/ibl.md.tmp");
        f << md.str();
        if (!f) throw Error(Error::Kind::Output, "cannot write " + dir + "/ibl.md");
    }
    std::filesystem::rename(dir + "/ibl.md.tmp", dir + "/ibl.md");
}

// ---- the run -----------------------------------------------------------------------------

struct Plan {
    std::vector<std::string> inputs;
    std::string dataDir;
    std::vector<int> sizes, samples;
    std::vector<Prefilter> prefilters;
    int irradianceSize = 32, threads = 0;
    bool cmgen = true, quiet = false;
    std::string outDir;
};

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The specular rows of one input, size and level set ("libenvmap" or "cmgen").
void specularRows(const Input& in, int size, const std::string& levels, const Plan& p, std::vector<Row>& rows) {
    SpecularOptions base;
    base.size = size;
    base.threads = p.threads;
    int cmgenLevels = 0;
    if (levels == "cmgen") {
        while ((size >> cmgenLevels) >= 16) ++cmgenLevels;
        if (cmgenLevels < 2) return;  // the mirror alone
        base.levels = cmgenLevels;
        for (int m = 0; m < cmgenLevels; ++m) base.roughness.push_back(cmgenLevelRoughness(m, cmgenLevels));
    }
    auto row = [&](const SpecularLevel& info, std::size_t l) {
        Row r;
        r.input = in.name;
        r.quantity = "specular";
        r.size = size;
        r.levels = levels;
        r.level = int(l);
        r.face = info.size;
        r.roughness = info.roughness;
        r.alpha = info.alpha;
        return r;
    };
    // The reference: the exact chain on the cpu.
    SpecularOptions eo = base;
    eo.method = PrefilterMethod::Exact;
    auto t0 = std::chrono::steady_clock::now();
    const SpecularChain ref = prefilterSpecular(in.map, eo);
    const double refSeconds = since(t0);
    // The rows of one chain of libenvmap's: `samples` 0 for the exact chain (the reference
    // itself, so not scored against itself), else the fast chain at that count.
    auto chainRows = [&](const SpecularChain& c, const std::string& device, const std::string& timing, int samples,
                         double chainSeconds) {
        for (std::size_t l = 0; l < c.levels.size(); ++l) {
            if (c.info[l].alpha == 0) continue;  // the mirror: a resampling
            Row r = row(c.info[l], l);
            r.tool = "libenvmap";
            r.method = samples == 0 ? "exact" : "fast";
            r.device = device;
            r.samples = samples;
            r.levelSamples = c.info[l].samples;
            r.timing = timing;
            r.seconds = c.info[l].seconds;
            r.chainSeconds = chainSeconds;
            if (samples == 0) {
                std::ostringstream os;
                os << "cutoff " << fmt(c.info[l].cutoffAngle * 180 / kPi<double>, 4) << " deg, dropped energy "
                   << c.info[l].droppedEnergy;
                r.note = "the reference; " + os.str();
                r.options = "method=exact cutoff=0.001";
            } else {
                score(r, c.levels[l], ref.levels[l]);
                r.options = "method=importance samples=" + std::to_string(samples) + " lod_bias=1";
            }
            rows.push_back(r);
        }
    };
    // The exact sum runs on the CPU only: its rows, with the cpu's, are the reference's.
    if (std::any_of(p.prefilters.begin(), p.prefilters.end(), [](const Prefilter& pf) { return pf.device == "cpu"; }))
        chainRows(ref, "cpu", "kernel", 0, refSeconds);
    for (const Prefilter& pf : p.prefilters)
        for (int s : p.samples) {
            SpecularOptions o = base;
            o.method = PrefilterMethod::Importance;
            o.samples = s;
            SpecularChain own;
            try {
                t0 = std::chrono::steady_clock::now();
                own = pf.run(in.map, o);
            } catch (const Error& e) {
                if (e.kind() != Error::Kind::Unsupported) throw;
                continue;  // a request this device cannot take (a texture over its limit)
            }
            chainRows(own, pf.device, pf.timing, s, since(t0));
        }
    if (levels != "cmgen" || !p.cmgen) return;
    for (int s : p.samples) {
        CmgenIbl cm;
        try {
            cm = runCmgenIbl(in.map.storage(), size, s);
        } catch (const Error& e) {
            if (e.kind() != Error::Kind::Unsupported) throw;
            std::cerr << "envmap-bench ibl: cmgen rows left out: " << e.what() << "\n";
            return;
        }
        if (cm.levels.size() != ref.levels.size())
            throw Error(Error::Kind::Output, "cmgen wrote " + std::to_string(cm.levels.size()) + " levels at --size " +
                                                 std::to_string(size) + ", not " + std::to_string(ref.levels.size()));
        for (std::size_t l = 0; l < cm.levels.size(); ++l) {
            if (ref.info[l].alpha == 0) continue;
            if (cm.levels[l].grid() != ref.levels[l].grid())
                throw Error(Error::Kind::Output, "cmgen's cube is on the " + std::string(toString(cm.levels[l].grid())) +
                                                     " grid: the exact chain has no level on it to score against");
            Row r = row(ref.info[l], l);
            r.tool = "cmgen";
            r.method = "ld";
            r.device = "process";
            r.samples = s;
            r.levelSamples = s;
            r.timing = "process";
            r.chainSeconds = cm.seconds;
            score(r, cm.levels[l], ref.levels[l]);
            r.options = cm.options;
            std::ostringstream os;
            os << "cmgen r = " << cm.roughness[l] << "; half-float output; cpu/wall " << std::setprecision(2)
               << (cm.seconds > 0 ? cm.cpuSeconds / cm.seconds : 0.0);
            r.note = os.str();
            rows.push_back(r);
        }
    }
}

void irradianceRows(const Input& in, const Plan& p, std::vector<Row>& rows) {
    IrradianceOptions io;
    io.size = p.irradianceSize;
    io.sourceSize = p.irradianceSize;
    io.threads = p.threads;
    auto t0 = std::chrono::steady_clock::now();
    const EnvMap ref = irradianceCube(in.map, io);
    const double refSeconds = since(t0);
    auto row = [&](const std::string& tool, const std::string& method) {
        Row r;
        r.input = in.name;
        r.quantity = "irradiance";
        r.size = r.face = p.irradianceSize;
        r.tool = tool;
        r.method = method;
        r.device = tool == "cmgen" ? "process" : "cpu";
        r.timing = tool == "cmgen" ? "process" : "kernel";
        return r;
    };
    Row e = row("libenvmap", "exact");
    e.seconds = e.chainSeconds = refSeconds;
    e.options = "irradianceCube size=" + std::to_string(io.size) + " source_size=" + std::to_string(io.sourceSize);
    e.note = "the reference";
    rows.push_back(e);

    t0 = std::chrono::steady_clock::now();
    const ShCoefficients sh = projectSh(in.map, p.threads);
    const EnvMap fromSh = irradianceCubeFromSh(sh, p.irradianceSize, p.threads);
    Row s = row("libenvmap", "sh");
    s.seconds = s.chainSeconds = since(t0);
    score(s, fromSh, ref);
    s.options = "projectSh, window none, irradianceCubeFromSh";
    rows.push_back(s);

    if (!p.cmgen) return;
    try {
        const CmgenSh cm = runCmgenSh(in.map.storage());
        Row c = row("cmgen", "sh");
        c.chainSeconds = cm.seconds;
        score(c, irradianceCubeFromSh(cm.radiance, p.irradianceSize, p.threads), ref);
        c.options = cm.options;
        c.note = "its coefficients, condonShortleyPhase, evaluated by irradianceCubeFromSh";
        rows.push_back(c);
    } catch (const Error& err) {
        if (err.kind() != Error::Kind::Unsupported) throw;
        std::cerr << "envmap-bench ibl: cmgen rows left out: " << err.what() << "\n";
    }
}

// Measured on 2 shared cores (x86-64) for one input with the default samples, cmgen included:
// the two level sets at faces 64 take about 7 s, at 128 about 28 s (the exact chain's share
// grows as the faces' texels times the source's), and the exact irradiance of faces 32 about
// 2 s; 2.4 to 3 minutes for the default run.
double estimateSeconds(const Plan& p) {
    double perInput = 1.0 + 2.0 * std::pow(double(p.irradianceSize) / 32.0, 4.0);
    double sampleScale = 0;
    for (int s : p.samples) sampleScale += double(s);
    sampleScale = 0.5 + 0.5 * sampleScale / (64 + 256 + 1024);
    for (int size : p.sizes) perInput += 7.0 * std::pow(double(size) / 64.0, 2.0) * sampleScale;
    return perInput * double(p.inputs.size());
}

}  // namespace

int cmdIbl(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap-bench ibl [--inputs LIST] [--sizes LIST] [--samples LIST] [--out DIR]",
                               "Prefiltered IBL error against run time: libenvmap's fast GGX chain at a few sample counts\n"
                               "and cmgen (when installed) against libenvmap's exact chain, level by level, and the SH\n"
                               "irradiance against the exact irradiance cube. About 3 minutes with the defaults on 2 cores\n"
                               "(it says its estimate first).",
                               sp);
        return kOk;
    }
    if (!a.positional().empty())
        throw Error(Error::Kind::Usage, "ibl takes no positional arguments, got '" + a.positional()[0] + "'");
    const bool small = a.has("small");
    Plan p;
    p.inputs = splitList(a.get("inputs", small ? "smooth,sun" : "forest,courtyard,smooth,sun"));
    p.dataDir = a.get("data", "data");
    p.sizes = intList(a.get("sizes", small ? "32" : "64,128"), "--sizes");
    p.samples = intList(a.get("samples", small ? "64,1024" : "64,256,1024"), "--samples");
    p.prefilters = prefilters(splitList(a.get("devices", "cpu")));
    p.irradianceSize = a.getInt("irradiance-size", small ? 8 : 32);
    p.threads = a.getInt("threads", 0);
    p.cmgen = !a.has("no-cmgen");
    p.quiet = a.has("quiet");
    p.outDir = a.get("out", kDefaultOut);
    for (int s : p.sizes)
        if (s < 4 || (s & (s - 1)) != 0) throw Error(Error::Kind::Usage, "--sizes: each a power of two of at least 4, not " + std::to_string(s));
    for (int s : p.samples)
        if (s < 1) throw Error(Error::Kind::Usage, "--samples must be positive");
    if (p.irradianceSize < 1) throw Error(Error::Kind::Usage, "--irradiance-size must be positive");
    if (p.threads < 0) throw Error(Error::Kind::Usage, "--threads must be 0 (all cores) or positive");
    if (p.inputs.empty()) throw Error(Error::Kind::Usage, "--inputs names no input");
    std::vector<Input> inputs;
    for (const std::string& name : p.inputs) inputs.push_back(makeInput(name, p.dataDir));
    const std::vector<std::string> peers = installedPeers();
    const bool cmgenThere = p.cmgen && std::find(peers.begin(), peers.end(), "cmgen") != peers.end();
    if (!p.quiet)
        std::cerr << "envmap-bench ibl: " << inputs.size() << " inputs x faces " << a.get("sizes", small ? "32" : "64,128")
                  << " x 2 level sets, fast at " << p.samples.size() << " sample counts"
                  << (cmgenThere ? ", cmgen at each" : p.cmgen ? " (cmgen is not installed)" : "")
                  << "; about " << duration(estimateSeconds(p)) << " on 2 cores; results go to " << p.outDir << "/\n";
    const auto start = std::chrono::steady_clock::now();
    const std::string date = today();
    std::vector<Row> rows;
    for (const Input& in : inputs) {
        for (int size : p.sizes)
            for (const char* levels : {"libenvmap", "cmgen"}) specularRows(in, size, levels, p, rows);
        irradianceRows(in, p, rows);
        // Rewritten after every input: a long run that is stopped keeps what it measured.
        writeOutputs(rows, inputs, p.outDir, date, since(start));
        if (!p.quiet) std::cerr << "envmap-bench ibl: " << in.name << " done, " << fmt(since(start), 3) << " s so far\n";
    }
    if (!p.quiet) std::cout << "wrote " << p.outDir << "/ibl.tsv and ibl.md (" << rows.size() << " rows)\n";
    return kOk;
}

}  // namespace envmap::bench
