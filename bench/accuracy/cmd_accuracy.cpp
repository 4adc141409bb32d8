// envmap-bench accuracy: error against run time for every conversion pair, filter, output
// size, thread count and device, on an analytic HDR environment with known truth; peers
// (exrenvmap, ffmpeg v360, cmgen) run on the same cases when installed (bench_peers.h).
// Writes a TSV, a markdown table and a log-log plot under --out (./bench-results by default:
// committed results under bench/results are only rewritten when --out names them).
#include "bench_peers.h"
#include "bench_score.h"
#include "bench_tool.h"
#include "cli.h"
#include "options.h"
#include "synthetic.h"

#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/gpu.h>
#include <envmap/io.h>
#include <envmap/parallel.h>
#include <envmap/plot.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

namespace envmap::bench {

using namespace cli;

namespace {

// The default --out: a fresh folder in the working directory, never the committed results.
constexpr const char* kDefaultOut = "bench-results";

std::vector<OptionSpec> spec() {
    return {
        {"pairs", true, "conversion pairs, e.g. cube:latlong,latlong:sphere (default: the 10 pairs)", "LIST"},
        {"filters", true, "filters to run (default nearest,bilinear,bicubic,area)", "LIST"},
        {"sizes", true, "output sizes as cube-face equivalents (default 64,256,1024)", "LIST"},
        {"source-size", true, "source size as a cube-face equivalent (default 1024)", "N"},
        {"threads", true, "thread counts, 0 = all cores (default 1,0)", "LIST"},
        {"devices", true, "cpu and/or gpu (default cpu, plus gpu when a context can be made)", "LIST"},
        {"runs", true, "timed runs per case after one warm-up; the median is reported (default 5)", "N"},
        {"case-seconds", true,
         "stop repeating a case once its timed runs add up to S seconds; a warm-up longer than S is "
         "its one timed run (default 10)",
         "S"},
        {"no-peers", false, "do not run exrenvmap, ffmpeg or cmgen"},
        {"no-cli", false, "do not time the envmap CLI as a process beside the peers"},
        {"quick", false, "small smoke run: sizes 16,32, source 64, 3 runs"},
        {"out", true, "folder for accuracy.tsv, accuracy.md, accuracy.png (default ./bench-results)", "DIR"},
        {"replot", true, "no runs: rewrite the table and plot under --out from this accuracy.tsv", "TSV"},
        {"json", false, "print all rows as JSON on stdout"},
        {"quiet", false, "no progress"},
        {"help", false, "this text"},
    };
}

// The test environment: smooth terms plus a 2-degree sun of peak 1000 (HDR).
AnalyticEnv benchEnv() {
    AnalyticEnv env;
    env.lobePeak = 1000.0;
    env.lobeWidthDeg = 2.0;
    return env;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

struct Row {
    // device: cpu or gpu (libenvmap's back-ends, timed in-process: the conversion kernel only),
    // envmap (the CLI) or a peer (timed as processes: start, EXR decode, conversion, encode).
    std::string from, to, filter, device;
    int size = 0, threads = 0, runs = 0;
    std::int64_t texels = 0;
    double seconds = 0, upload = 0, draw = 0, readback = 0;
    double mtexelPerS = 0;  // output texels / seconds / 1e6, kept as measured (a replot does not recompute it)
    Errors err;
    std::string note;
    std::string timing() const { return device == "cpu" || device == "gpu" ? "kernel" : "process"; }
};

// The shortest text that reads back as the same double: the TSV keeps every value exactly, so
// that a replot's table rounds the numbers the run measured, not their 6-digit copies (which
// round differently where a value sits at a rounding boundary).
std::string exact(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

std::string fmt(double v, int prec = 3) {
    std::ostringstream os;
    os << std::setprecision(prec) << v;
    return os.str();
}

struct RunInfo {
    std::string date;  // YYYY-MM-DD (UTC)
    int cores = 0;
    double memcpyGBs = 0;
};

RunInfo thisRun(double memcpyGBs) {
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    return {date, int(std::thread::hardware_concurrency()), memcpyGBs};
}

// The first line of an accuracy.tsv starts with this tag: a fixed format tag, so that every
// accuracy.tsv, those under bench/results included, replots.
constexpr const char* kTsvTag = "# envmap bench accuracy";

// Rows of an accuracy.tsv written by writeOutputs, and the run it came from (its first line),
// for --replot. Columns are found by their header names.
std::vector<Row> readTsv(const std::string& path, RunInfo& info) {
    std::ifstream in(path);
    if (!in) throw Error(Error::Kind::Input, "--replot: cannot read " + path);
    std::string first, header, line;
    std::getline(in, first);
    std::getline(in, header);
    {
        // "# envmap bench accuracy, DATE, N cores, memcpy X GB/s" (kTsvTag)
        std::vector<std::string> parts = splitList(first);
        if (parts.size() < 4 || first.rfind(kTsvTag, 0) != 0)
            throw Error(Error::Kind::Input, "--replot: " + path + " is not an accuracy.tsv of envmap-bench");
        // Fields: " DATE", " N cores", " memcpy X GB/s" (leading spaces; atoi/atof skip them).
        const std::size_t d = parts[1].find_first_not_of(' ');
        info.date = d == std::string::npos ? std::string() : parts[1].substr(d);
        info.cores = std::atoi(parts[2].c_str());
        const std::size_t m = parts[3].find("memcpy");
        info.memcpyGBs = m == std::string::npos ? 0.0 : std::atof(parts[3].c_str() + m + 6);
    }
    std::vector<std::string> names;
    {
        std::stringstream ss(header);
        for (std::string n; std::getline(ss, n, '\t');) names.push_back(n);
    }
    std::vector<Row> rows;
    int lineNo = 2;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty()) continue;
        std::map<std::string, std::string> f;
        std::stringstream ss(line);
        std::size_t i = 0;
        for (std::string v; std::getline(ss, v, '\t') && i < names.size(); ++i) f[names[i]] = v;
        auto num = [&](const char* k) {
            try {
                return std::stod(f.at(k));
            } catch (const std::exception&) {
                throw Error(Error::Kind::Input, "--replot: " + path + " line " + std::to_string(lineNo) + ": no number in column " + k);
            }
        };
        Row r;
        r.from = f["from"];
        r.to = f["to"];
        r.filter = f["filter"];
        r.device = f["device"];
        r.size = int(num("size"));
        r.threads = int(num("threads"));
        r.runs = int(num("runs"));
        r.texels = std::int64_t(num("texels"));
        r.mtexelPerS = num("mtexel_per_s");
        r.seconds = num("seconds");
        r.upload = num("upload_s");
        r.draw = num("draw_s");
        r.readback = num("readback_s");
        r.err.rmseAvg = num("rmse_avg");
        r.err.maxRelAvg = num("max_rel_avg");
        r.err.rmsePoint = num("rmse_point");
        r.err.maxRelPoint = num("max_rel_point");
        r.err.lobeEnergy = num("lobe_energy_err");
        r.err.energy = num("energy_err");
        r.note = f["note"];
        rows.push_back(r);
    }
    return rows;
}

void writeOutputs(const std::vector<Row>& rows, const std::string& dir, const RunInfo& run) {
    std::filesystem::create_directories(dir);
    const int cores = run.cores;
    const double memcpyGBs = run.memcpyGBs;
    const char* date = run.date.c_str();
    {
        std::ofstream tsv(dir + "/accuracy.tsv.tmp");
        tsv << kTsvTag << ", " << date << ", " << cores << " cores, memcpy " << fmt(memcpyGBs) << " GB/s\n";
        tsv << "from\tto\tfilter\tdevice\ttiming\tsize\tthreads\ttexels\truns\tseconds\tmtexel_per_s\tupload_s\tdraw_s\treadback_s"
               "\trmse_avg\tmax_rel_avg\trmse_point\tmax_rel_point\tlobe_energy_err\tenergy_err\tnote\n";
        for (const Row& r : rows)
            tsv << r.from << '\t' << r.to << '\t' << r.filter << '\t' << r.device << '\t' << r.timing() << '\t' << r.size << '\t'
                << r.threads << '\t' << r.texels << '\t' << r.runs << '\t' << exact(r.seconds) << '\t'
                << exact(r.mtexelPerS) << '\t' << exact(r.upload) << '\t' << exact(r.draw) << '\t' << exact(r.readback)
                << '\t' << exact(r.err.rmseAvg) << '\t' << exact(r.err.maxRelAvg) << '\t' << exact(r.err.rmsePoint)
                << '\t' << exact(r.err.maxRelPoint) << '\t' << exact(r.err.lobeEnergy) << '\t' << exact(r.err.energy)
                << '\t' << r.note << '\n';
    }
    std::filesystem::rename(dir + "/accuracy.tsv.tmp", dir + "/accuracy.tsv");
    {
        std::ofstream md(dir + "/accuracy.md.tmp");
        md << "# Error against run time\n\nGenerated by `envmap-bench accuracy` on " << date << ", " << cores
           << " cores (memcpy " << fmt(memcpyGBs) << " GB/s). Environment: smooth terms plus a 2-degree sun of peak "
              "1000; the source holds texel averages at the source size. Errors are solid-angle weighted and "
              "relative: `rmse avg` against the true texel averages, `rmse point` against the value at texel "
              "centres, `sun` the error of the energy within 10 degrees of the sun, `energy` over the sphere. "
              "Every output is scored on its own texel grid (the truth at its texel centres and over its texels), "
              "never resampled. Time: median of the runs after a warm-up (`runs`: how many; fewer than asked "
              "where a case's runs passed the per-case budget); `timing` says what it covers: `kernel` is "
              "libenvmap's conversion in-process (devices cpu and gpu), `process` a whole process with its EXR "
              "file I/O (the `envmap` CLI and the peers). Mtexel/s counts output texels.\n\n";
        md << "| from | to | filter | device | timing | size | threads | runs | ms | Mtexel/s | rmse avg | max rel avg | "
              "rmse point | sun | energy | note |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (const Row& r : rows)
            md << "| " << r.from << " | " << r.to << " | " << r.filter << " | " << r.device << " | " << r.timing() << " | "
               << r.size << " | "
               << r.threads << " | " << r.runs << " | " << fmt(r.seconds * 1e3) << " | " << fmt(r.mtexelPerS) << " | "
               << fmt(r.err.rmseAvg) << " | " << fmt(r.err.maxRelAvg) << " | " << fmt(r.err.rmsePoint) << " | "
               << fmt(r.err.lobeEnergy) << " | " << fmt(r.err.energy) << " | " << r.note << " |\n";
    }
    std::filesystem::rename(dir + "/accuracy.md.tmp", dir + "/accuracy.md");

    // Log-log scatter: one panel per output size, one point per conversion pair and method;
    // y is -log10 of the rmse against texel averages (digits of accuracy: higher is better), x
    // the time on a log scale. One colour per filter (ours and each peer's), filled squares for
    // the CPU with all threads and the peers, outlined ones for the GPU; the one-thread CPU
    // rows are in the table, not the plot.
    std::vector<int> sizes;
    for (const Row& r : rows)
        if (std::find(sizes.begin(), sizes.end(), r.size) == sizes.end()) sizes.push_back(r.size);
    int maxThreads = 1;
    for (const Row& r : rows)
        if (r.device == "cpu") maxThreads = std::max(maxThreads, r.threads);
    std::map<std::string, int> peerThreads;  // each peer's widest variant: the one plotted
    for (const Row& r : rows)
        if (r.device != "cpu" && r.device != "gpu")
            peerThreads[r.device + " " + r.filter] = std::max(peerThreads[r.device + " " + r.filter], r.threads);
    std::vector<std::string> colourKeys;  // filter + peer: a colour each, the same in every panel
    std::vector<plot::Panel> panels;
    for (int size : sizes) {
        plot::Panel p;
        p.title = "output " + std::to_string(size) + " (cube-face equivalent)";
        p.xLabel = "time per conversion (s)";
        p.yLabel = "digits: -log10 rmse vs texel averages";
        p.logX = true;
        p.legendWidth = 210;
        std::vector<std::string> keys;
        for (const Row& r : rows) {
            if (r.size != size || (r.device == "cpu" && r.threads != maxThreads)) continue;
            const bool ours = r.device == "cpu" || r.device == "gpu";
            const std::string family = r.filter + (ours ? "" : " " + r.device);
            const std::string key = ours ? r.filter + " " + r.device : family + " t" + std::to_string(r.threads);
            if (!ours && r.threads != peerThreads[r.device + " " + r.filter]) continue;
            auto it = std::find(keys.begin(), keys.end(), key);
            if (it == keys.end()) {
                auto ck = std::find(colourKeys.begin(), colourKeys.end(), family);
                if (ck == colourKeys.end()) ck = colourKeys.insert(colourKeys.end(), family);
                plot::Series series{key, {}, {}, plot::seriesColour(int(ck - colourKeys.begin())), true};
                series.hollow = r.device == "gpu";
                keys.push_back(key);
                p.series.push_back(series);
                it = keys.end() - 1;
            }
            plot::Series& s = p.series[std::size_t(it - keys.begin())];
            s.x.push_back(r.seconds);
            s.y.push_back(-std::log10(std::max(r.err.rmseAvg, 1e-12)));
        }
        panels.push_back(p);
    }
    if (!panels.empty())
        writeImage(plot::linePlot(panels, 760, 460,
                                  "envmap-bench accuracy, " + std::string(date) + ", " + std::to_string(cores) +
                                      " cores: each point one conversion pair; filled: CPU (" +
                                      std::to_string(maxThreads) + " threads) and peers (their widest variant), outlined: GPU"),
                   dir + "/accuracy.png");
}

// The matrix of cases a run measures, from the options.
struct Matrix {
    std::vector<std::pair<Format, Format>> pairs;
    std::vector<Filter> filters;
    std::vector<int> sizes, threads;
    std::vector<std::string> devices;
    int sourceSize = 0, runs = 0;
    double caseSeconds = 0;
    bool peers = true, cli = true;
    std::string outDir;
    // libenvmap's cases (kernels per thread count and device, plus the CLI per filter).
    std::size_t caseCount() const {
        std::size_t perFilter = 0;
        for (const auto& d : devices) perFilter += d == "gpu" ? 1 : threads.size();
        return pairs.size() * filters.size() * sizes.size() * (perFilter + (cli ? 1 : 0));
    }
};

std::vector<std::pair<Format, Format>> pairsFrom(const Args& a) {
    std::vector<std::pair<Format, Format>> pairs;
    if (a.has("pairs")) {
        for (const auto& p : splitList(a.get("pairs"))) {
            auto colon = p.find(':');
            if (colon == std::string::npos) throw Error(Error::Kind::Usage, "--pairs: expected FROM:TO, got '" + p + "'");
            pairs.push_back({parseFormatOrThrow(p.substr(0, colon), "--pairs"), parseFormatOrThrow(p.substr(colon + 1), "--pairs")});
        }
        return pairs;
    }
    const std::pair<Format, Format> base[] = {{Format::Cube, Format::LatLong}, {Format::Cube, Format::Sphere},
                                              {Format::Cube, Format::Paraboloid}, {Format::LatLong, Format::Sphere},
                                              {Format::LatLong, Format::Paraboloid}};
    for (auto [x, y] : base) {
        pairs.push_back({x, y});
        pairs.push_back({y, x});
    }
    return pairs;
}

Matrix matrixFrom(const Args& a) {
    const bool quick = a.has("quick");
    Matrix m;
    m.pairs = pairsFrom(a);
    for (const auto& f : splitList(a.get("filters", "nearest,bilinear,bicubic,area"))) m.filters.push_back(parseFilterOrThrow(f));
    m.sizes = intList(a.get("sizes", quick ? "16,32" : "64,256,1024"), "--sizes");
    m.sourceSize = a.getInt("source-size", quick ? 64 : 1024);
    m.threads = intList(a.get("threads", "1,0"), "--threads");
    m.runs = a.getInt("runs", quick ? 3 : 5);
    m.caseSeconds = a.getDouble("case-seconds", 10.0);
    if (!(m.caseSeconds > 0)) throw Error(Error::Kind::Usage, "--case-seconds must be positive");
    if (m.runs < 1 || m.sourceSize < 1) throw Error(Error::Kind::Usage, "--runs and --source-size must be positive");
    for (int s : m.sizes)
        if (s < 1) throw Error(Error::Kind::Usage, "--sizes must be positive");
    m.devices = splitList(a.get("devices", gpuAvailable() ? "cpu,gpu" : "cpu"));
    for (const auto& d : m.devices)
        if (d != "cpu" && d != "gpu") throw Error(Error::Kind::Usage, "--devices: expected cpu or gpu, got '" + d + "'");
    m.peers = !a.has("no-peers");
    m.cli = !a.has("no-cli");
    m.outDir = a.get("out", kDefaultOut);
    return m;
}

// memcpy bandwidth in this run, for the distance to the memory limit.
double memcpyBandwidthGBs() {
    std::vector<float> x(std::size_t(1) << 24, 1.0f), y(x.size());
    std::vector<double> t;
    for (int i = 0; i < 5; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        std::copy(x.begin(), x.end(), y.begin());
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return double(x.size() * sizeof(float)) / median(t) * 1e-9;
}

// One case of libenvmap: `src` converted by `o` on `device`, timed by the repetition rule and
// measured against `truth`. Nothing when the device does not offer the case (e.g. a filter
// the GPU path lacks).
std::optional<Row> runOurCase(const EnvMap& src, const ConvertOptions& o, const std::string& device, int size,
                              const EnvMap& truth, const AnalyticEnv& env, const Matrix& m) {
    Row r{std::string(toString(src.format())), std::string(toString(o.to)), std::string(toString(o.filter)),
          device, size, device == "gpu" ? 0 : resolveThreads(o.threads)};
    std::vector<double> t, up, dr, rb;
    EnvMap out;
    try {
        // The warm-up also compiles the GPU's shaders.
        GpuTimings gt;
        double dt = 0;
        budgetedRuns(
            m.runs, m.caseSeconds,
            [&] {
                const auto t0 = std::chrono::steady_clock::now();
                gt = {};
                out = device == "gpu" ? convertGpu(src, o, &gt) : convert(src, o);
                dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                return dt;
            },
            [&] {
                t.push_back(dt);
                up.push_back(gt.upload);
                dr.push_back(gt.draw);
                rb.push_back(gt.readback);
            });
    } catch (const Error& e) {
        if (e.kind() != Error::Kind::Unsupported) throw;
        return std::nullopt;
    }
    r.seconds = median(t);
    r.runs = int(t.size());
    r.upload = median(up);
    r.draw = median(dr);
    r.readback = median(rb);
    r.texels = std::int64_t(out.texelCount());
    r.mtexelPerS = double(r.texels) / r.seconds * 1e-6;
    r.err = measure(out, truth, env);
    return r;
}

// A process row (the envmap CLI or a peer), scored on the output's own texel grid against the
// truth of quadrature order k there.
Row processRow(const EnvMap& src, Format to, int size, int k, const PeerRun& pr, const AnalyticEnv& env) {
    Row r{std::string(toString(src.format())), std::string(toString(to)), pr.filter, pr.peer, size, pr.threads};
    r.seconds = pr.seconds;
    r.runs = pr.runs;
    r.texels = std::int64_t(pr.output.texelCount());
    r.mtexelPerS = double(r.texels) / r.seconds * 1e-6;
    r.err = scoreOnOwnGrid(pr.output, env, k);
    r.note = pr.note;
    return r;
}

// The peers on the same case (they take lat-long or cube sources). `k` is the truth's
// quadrature order.
// `regridded` caches the source on other grids, for every size of the pair.
void addPeerRows(const EnvMap& src, Format to, int size, int outSize, int k, const AnalyticEnv& env, const Matrix& m,
                 std::map<Grid, EnvMap>& regridded, std::vector<Row>& rows) {
    // A peer that reads its input on another grid gets the truth's texel averages on that grid.
    const auto sourceOn = [&](Grid g) {
        auto it = regridded.find(g);
        if (it == regridded.end()) it = regridded.emplace(g, averagedTruth(src.format(), src.size(), g, env, 4)).first;
        return it->second;
    };
    for (const PeerRun& pr : runPeers(src, to, outSize, m.runs, {}, m.caseSeconds, sourceOn))
        rows.push_back(processRow(src, to, size, k, pr, env));
}

// Every case of the matrix, pair by pair; the outputs are rewritten after every pair, so a
// long run that is stopped keeps what it measured.
std::vector<Row> runMatrix(const Matrix& m, const AnalyticEnv& env, double memcpyGBs, bool quiet) {
    std::vector<Row> rows;
    std::size_t caseIndex = 0;
    Progress progress("bench", !quiet);
    const auto start = std::chrono::steady_clock::now();
    std::size_t pairsDone = 0;
    for (auto [from, to] : m.pairs) {
        // Source: texel averages of the environment at the source size.
        const EnvMap src = averagedTruth(from, defaultSize(Format::Cube, m.sourceSize, from), Grid::Cell, env, 4);
        std::map<Grid, EnvMap> regridded;  // the source on the grid a peer reads, where that is not cell
        for (int size : m.sizes) {
            const int outSize = defaultSize(Format::Cube, size, to);
            const int k = std::clamp(int(std::ceil(512.0 / size)), 2, 8);
            const EnvMap truth = averagedTruth(to, outSize, Grid::Cell, env, k);
            for (Filter filter : m.filters)
                for (const auto& device : m.devices)
                    for (int threads : device == "gpu" ? std::vector<int>{0} : m.threads) {
                        progress(double(caseIndex++) / double(m.caseCount()));
                        ConvertOptions o;
                        o.to = to;
                        o.size = outSize;
                        o.filter = filter;
                        o.threads = threads;
                        if (auto r = runOurCase(src, o, device, size, truth, env, m)) rows.push_back(*r);
                    }
            if (m.cli)
                for (Filter filter : m.filters) {
                    progress(double(caseIndex++) / double(m.caseCount()));
                    try {
                        const PeerRun pr = runEnvmapCli(src, to, outSize, filter, 0, m.runs, m.caseSeconds);
                        rows.push_back(processRow(src, to, size, k, pr, env));
                    } catch (const Error& e) {
                        if (e.kind() != Error::Kind::Unsupported) throw;
                        std::cerr << "envmap-bench: the envmap CLI rows are left out: " << e.what() << "\n";
                    }
                }
            if (m.peers) addPeerRows(src, to, size, outSize, k, env, m, regridded, rows);
        }
        writeOutputs(rows, m.outDir, thisRun(memcpyGBs));
        ++pairsDone;
        if (!quiet && pairsDone < m.pairs.size()) {
            const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::cerr << "\renvmap-bench accuracy: " << pairsDone << " of " << m.pairs.size() << " pairs in "
                      << fmt(spent / 60.0, 2) << " min; about "
                      << fmt(spent / double(pairsDone) * double(m.pairs.size() - pairsDone) / 60.0, 2) << " min left\n";
        }
    }
    progress.finish();
    return rows;
}

void printRowsJson(const std::vector<Row>& rows) {
    nlohmann::json j = nlohmann::json::array();
    for (const Row& r : rows)
        j.push_back({{"from", r.from}, {"to", r.to}, {"filter", r.filter}, {"device", r.device}, {"size", r.size},
                     {"threads", r.threads}, {"texels", r.texels}, {"runs", r.runs}, {"seconds", r.seconds},
                     {"mtexel_per_s", r.mtexelPerS}, {"upload_s", r.upload}, {"draw_s", r.draw},
                     {"readback_s", r.readback}, {"rmse_avg", r.err.rmseAvg}, {"max_rel_avg", r.err.maxRelAvg},
                     {"rmse_point", r.err.rmsePoint}, {"max_rel_point", r.err.maxRelPoint},
                     {"lobe_energy_err", r.err.lobeEnergy}, {"energy_err", r.err.energy}, {"note", r.note}});
    printJson(j);
}

int replot(const Args& a, bool quiet) {
    RunInfo info;
    const std::vector<Row> old = readTsv(a.get("replot"), info);
    const std::string outDir = a.get("out", kDefaultOut);
    writeOutputs(old, outDir, info);
    if (!quiet) std::cout << "rewrote " << outDir << "/accuracy.{tsv,md,png} from " << old.size() << " rows\n";
    return kOk;
}

}  // namespace

int cmdAccuracy(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap-bench accuracy [options]",
                               "Error against run time for conversion pairs x filters x sizes x threads x devices\n"
                               "on an analytic HDR environment; peers run on the same cases when installed.",
                               sp);
        return kOk;
    }
    if (!a.positional().empty())
        throw Error(Error::Kind::Usage, "accuracy takes no positional arguments, got '" + a.positional()[0] + "'");
    const bool json = a.has("json"), quiet = a.has("quiet") || json;
    if (a.has("replot")) return replot(a, quiet);

    const Matrix m = matrixFrom(a);
    if (!quiet) {
        // How long it will run: every case stops repeating once its timed runs pass
        // --case-seconds, so the timed runs take at most about cases x S; each case adds one
        // warm-up run, and each pair and size the truth's quadrature.
        std::size_t peerCases = 0;
        if (m.peers)
            for (auto [from, to] : m.pairs)
                for (int size : m.sizes) peerCases += peerCaseCount(from, to, defaultSize(Format::Cube, size, to));
        const std::size_t cases = m.caseCount() + peerCases;
        std::cerr << "envmap-bench accuracy: " << cases << " cases (" << m.caseCount() << " of libenvmap, " << peerCases
                  << " of peers); each repeats until its timed runs pass " << fmt(m.caseSeconds)
                  << " s after one warm-up run, so the run takes at least " << fmt(double(cases) * m.caseSeconds / 60.0, 2)
                  << " min, more where one run is longer than that (the time left is said after each pair); results go to "
                  << m.outDir << "/\n";
    }
    const AnalyticEnv env = benchEnv();
    const double memcpyGBs = memcpyBandwidthGBs();
    const std::vector<Row> rows = runMatrix(m, env, memcpyGBs, quiet);
    writeOutputs(rows, m.outDir, thisRun(memcpyGBs));
    if (json) printRowsJson(rows);
    else if (!a.has("quiet")) std::cout << "wrote " << m.outDir << "/accuracy.tsv and accuracy.md (" << rows.size() << " rows)\n";
    return kOk;
}

}  // namespace envmap::bench
