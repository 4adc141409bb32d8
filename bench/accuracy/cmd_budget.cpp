// envmap-bench budget: every format at the same texel budget, compared on what it is for:
// how well a map stored in it reconstructs the environment, and how long the conversion into
// it takes. docs/sampling.md quotes its table and plot.
//
//   analytic  the smooth analytic environment (synthetic.h) sampled at the format's texel
//             centres, looked up at 200,000 random directions (the same ones for every format)
//             with each point filter: the mean and 99.9th percentile of |lookup - truth| / truth.
//   HDRI      a bundled lat-long photograph converted into the format (each filter; area for
//             reductions) and back onto its own grid (bilinear), against itself: the median of
//             |a - b| / (|b| + 0.01) over every texel channel (robust to the sun, whose blur
//             would dominate a mean) and the solid-angle-weighted energy ratio. The round trip
//             charges the format twice, the same for every format. Budgets above a photograph's
//             own texel count are not measured on it (an enlargement and its reduction back
//             come out nearly exact and measure nothing).
//   time      the conversion from the photograph into the format (in process, kernel only, no
//             file I/O; the median of 3 runs on all threads), in milliseconds.
#include "bench_tool.h"
#include "cli.h"
#include "options.h"
#include "synthetic.h"

#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/io.h>
#include <envmap/plot.h>
#include <envmap/sampler.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

namespace envmap::bench {

using namespace cli;

namespace {

std::vector<OptionSpec> spec() {
    return {
        {"budgets", true, "comma-separated texel budgets (default 24576,98304,393216,1572864: the cube's 6 x 64^2 .. 6 x 512^2)", "LIST"},
        {"hdri", true, "comma-separated lat-long files, '' for none (default: data/forest.exr,data/courtyard.exr, from the source tree)", "FILES"},
        {"samples", true, "random directions of the analytic lookups (default 200000)", "N"},
        {"threads", true, "worker threads (0 = all)", "N"},
        {"out", true, "write budget.md, budget.tsv and budget.png into this folder (default: print only)", "DIR"},
        {"json", false, "print one JSON object"},
        {"help", false, "this text"},
    };
}

constexpr Filter kPointFilters[] = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic};
constexpr Filter kAllFilters[] = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area};

struct AnalyticError {
    double mean = 0, p999 = 0;
};

AnalyticError analyticError(const EnvMap& m, Filter filter, const AnalyticEnv& env, const std::vector<Vec3d>& dirs) {
    const EnvSampler s(m, filter);
    std::vector<double> rel;
    rel.reserve(dirs.size() * 3);
    float out[3];
    for (const Vec3d& d : dirs) {
        s.sample(d, out);
        for (int k = 0; k < 3; ++k) rel.push_back(std::abs(out[k] - env(d, k)) / std::abs(env(d, k)));
    }
    AnalyticError e;
    for (double r : rel) e.mean += r / double(rel.size());
    std::nth_element(rel.begin(), rel.begin() + std::ptrdiff_t(rel.size() * 999 / 1000), rel.end());
    e.p999 = rel[rel.size() * 999 / 1000];
    return e;
}

struct RoundTrip {
    double median = 0, energy = 1, seconds = 0, mtexelsPerSecond = 0;
};

// a and b on the same lat-long grid.
RoundTrip compareLatLong(const EnvMap& a, const EnvMap& b) {
    std::vector<double> rel;
    double ea = 0, eb = 0;
    const int w = b.faceWidth(), h = b.faceHeight(), c = std::min(3, b.channels());
    for (int y = 0; y < h; ++y) {
        const double weight = texelSolidAngle(Format::LatLong, b.grid(), w, 0, 0, y);
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                const double va = a.face(0).at(x, y)[k], vb = b.face(0).at(x, y)[k];
                rel.push_back(std::abs(va - vb) / (std::abs(vb) + 0.01));
                ea += weight * va;
                eb += weight * vb;
            }
    }
    std::nth_element(rel.begin(), rel.begin() + std::ptrdiff_t(rel.size() / 2), rel.end());
    RoundTrip r;
    r.median = rel[rel.size() / 2];
    r.energy = ea / eb;
    return r;
}

RoundTrip roundTrip(const EnvMap& src, Format f, int size, Filter filter, int threads) {
    ConvertOptions o;
    o.to = f;
    o.size = size;
    o.filter = filter;
    o.threads = threads;
    EnvMap mid;
    std::vector<double> times;
    for (int i = 0; i < 3; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        mid = convert(src, o);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    ConvertOptions back;
    back.to = Format::LatLong;
    back.size = src.size();
    back.grid = src.grid();
    back.threads = threads;
    RoundTrip r = compareLatLong(convert(mid, back), src);
    r.seconds = times[1];
    r.mtexelsPerSecond = double(mid.texelCount()) / r.seconds * 1e-6;
    return r;
}

std::string g3(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

std::string fixed5(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.5f", v);
    return b;
}

}  // namespace

int cmdBudget(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap-bench budget [--budgets LIST] [--hdri FILES] [--out DIR] [--json]",
                               "Every format at the same texel budgets: reconstruction error on the analytic environment\n"
                               "(each point filter), round-trip error on bundled photographs (each filter) and conversion\n"
                               "time. About 6 minutes with the default budgets on 2 cores (it says its estimate first).",
                               sp);
        return kOk;
    }
    std::vector<std::int64_t> budgets;
    for (int b : intList(a.get("budgets", "24576,98304,393216,1572864"), "--budgets")) {
        if (b < 64) throw Error(Error::Kind::Usage, "--budgets: each budget must be at least 64 texels");
        budgets.push_back(b);
    }
    std::vector<std::string> hdris = splitList(a.get("hdri", "data/forest.exr,data/courtyard.exr"));
    const int samples = a.getInt("samples", 200000), threads = a.getInt("threads", 0);
    if (samples < 1000) throw Error(Error::Kind::Usage, "--samples must be at least 1000");
    const std::string out = a.get("out", "");

    std::vector<EnvMap> photos;
    for (const auto& p : hdris) {
        EnvMap m = readEnvMap(p);
        if (m.format() != Format::LatLong) throw Error(Error::Kind::Usage, "--hdri: " + p + " is not a lat-long map");
        photos.push_back(std::move(m));
    }
    // Measured on 2 cores: about 40 s plus 0.3 s per thousand texels for a budget that the
    // photographs are reduced to (four filters, timed three times, both ways), and 10 s plus
    // 0.01 s per thousand for the analytic lookups alone.
    double estimate = 0;
    for (std::int64_t b : budgets) {
        bool photo = false;
        for (const EnvMap& p : photos) photo |= double(p.texelCount()) >= double(b);
        estimate += photo ? 40 + 0.3 * double(b) / 1000 * double(photos.size()) / 2 : 10 + 0.01 * double(b) / 1000;
    }
    std::cerr << "envmap-bench budget: " << budgets.size() << " budgets x " << kAllFormats.size() << " formats, "
              << photos.size() << " photographs; about " << int(std::lround(estimate)) << " s on 2 cores\n";
    const AnalyticEnv env;
    std::vector<Vec3d> dirs;
    std::mt19937_64 rng(2026);
    std::normal_distribution<double> nd(0.0, 1.0);
    for (int i = 0; i < samples; ++i) dirs.push_back(glm::normalize(Vec3d(nd(rng), nd(rng), nd(rng))));

    nlohmann::json rows = nlohmann::json::array();
    std::string md = "| budget | format | size | texels | analytic mean rel. (nearest / bilinear / bicubic) | analytic 99.9% "
                     "(bilinear) | photo median rel. (nearest / bilinear / bicubic / area) | photo energy (area) | "
                     "ms (bilinear / area) |\n|---|---|---|---|---|---|---|---|---|\n";
    std::string tsv = "budget\tformat\tsize\ttexels\tfilter\tanalytic_mean\tanalytic_p999\tphoto_median\tphoto_energy\tmtexels_per_s\n";
    // The plot: the analytic mean error against the budget as digits (-log10; higher is
    // better), bilinear and bicubic, one line per format.
    plot::Panel panels[2] = {{"analytic environment, bilinear lookups", "texel budget", "-log10 mean relative error", true, {}, 170},
                             {"analytic environment, bicubic lookups", "texel budget", "-log10 mean relative error", true, {}, 170}};
    for (plot::Panel& panel : panels)
        for (std::size_t fi = 0; fi < kAllFormats.size(); ++fi)
            panel.series.push_back({std::string(toString(kAllFormats[fi])), {}, {}, plot::seriesColour(int(fi))});
    for (std::int64_t budget : budgets)
        for (std::size_t fi = 0; fi < kAllFormats.size(); ++fi) {
            const Format f = kAllFormats[fi];
            const int size = sizeForBudget(f, budget);
            if (size == 0) continue;
            const EnvMap m = makeAnalytic(f, size, env);
            AnalyticError ae[3];
            for (int i = 0; i < 3; ++i) ae[i] = analyticError(m, kPointFilters[i], env, dirs);
            RoundTrip rt[4];
            std::vector<const EnvMap*> reduced;  // the photographs this budget reduces
            for (const EnvMap& p : photos)
                if (double(p.texelCount()) >= double(budget)) reduced.push_back(&p);
            for (int i = 0; i < 4; ++i) {
                RoundTrip sum;
                sum.median = sum.energy = sum.seconds = sum.mtexelsPerSecond = 0;
                for (const EnvMap* pp : reduced) {
                    const EnvMap& p = *pp;
                    const RoundTrip r = roundTrip(p, f, size, kAllFilters[i], threads);
                    sum.median += r.median / double(reduced.size());
                    sum.energy += r.energy / double(reduced.size());
                    sum.seconds += r.seconds / double(reduced.size());
                    sum.mtexelsPerSecond += r.mtexelsPerSecond / double(reduced.size());
                }
                rt[i] = sum;
            }
            const bool photo = !reduced.empty();
            auto ph = [&](const std::string& v) { return photo ? v : std::string("—"); };
            const std::int64_t texels = texelCount(f, size);
            for (int i = 0; i < 2; ++i) {
                panels[i].series[fi].x.push_back(double(texels));
                panels[i].series[fi].y.push_back(-std::log10(ae[1 + i].mean));
            }
            md += "| " + std::to_string(budget) + " | " + std::string(toString(f)) + " | " + std::to_string(size) + " | " +
                  std::to_string(texels) + " | " + g3(ae[0].mean) + " / " + g3(ae[1].mean) + " / " + g3(ae[2].mean) + " | " +
                  g3(ae[1].p999) + " | " +
                  ph(g3(rt[0].median) + " / " + g3(rt[1].median) + " / " + g3(rt[2].median) + " / " + g3(rt[3].median)) +
                  " | " + ph(fixed5(rt[3].energy)) + " | " + ph(g3(1e3 * rt[1].seconds) + " / " + g3(1e3 * rt[3].seconds)) +
                  " |\n";
            for (int i = 0; i < 4; ++i) {
                const bool point = i < 3;
                nlohmann::json row = {{"budget", budget},
                                      {"format", toString(f)},
                                      {"size", size},
                                      {"texels", texels},
                                      {"filter", toString(kAllFilters[i])},
                                      {"analytic_mean_rel", point ? nlohmann::json(ae[i].mean) : nlohmann::json(nullptr)},
                                      {"analytic_p999_rel", point ? nlohmann::json(ae[i].p999) : nlohmann::json(nullptr)},
                                      {"photo_median_rel", photo ? nlohmann::json(rt[i].median) : nlohmann::json(nullptr)},
                                      {"photo_energy_ratio", photo ? nlohmann::json(rt[i].energy) : nlohmann::json(nullptr)},
                                      {"seconds", photo ? nlohmann::json(rt[i].seconds) : nlohmann::json(nullptr)},
                                      {"mtexels_per_second", photo ? nlohmann::json(rt[i].mtexelsPerSecond) : nlohmann::json(nullptr)}};
                rows.push_back(row);
                tsv += std::to_string(budget) + "\t" + std::string(toString(f)) + "\t" + std::to_string(size) + "\t" +
                       std::to_string(texels) + "\t" + std::string(toString(kAllFilters[i])) + "\t" +
                       (point ? g3(ae[i].mean) : "") + "\t" + (point ? g3(ae[i].p999) : "") + "\t" + (photo ? g3(rt[i].median) : "") + "\t" +
                       (photo ? g3(rt[i].energy) : "") + "\t" + (photo ? g3(rt[i].mtexelsPerSecond) : "") + "\n";
            }
            if (!a.has("json"))
                std::cerr << "  " << budget << " " << toString(f) << " " << size << ": bilinear " << g3(ae[1].mean) << "\n";
        }
    if (!out.empty()) {
        auto save = [&](const std::string& name, const std::string& text) {
            std::ofstream f(out + "/" + name);
            f << text;
            if (!f) throw Error(Error::Kind::Output, "cannot write " + out + "/" + name);
        };
        save("budget.md", md);
        save("budget.tsv", tsv);
        const Image img = plot::linePlot({panels[0], panels[1]}, 720, 460, "every format at equal texel budgets (cell grid)");
        writeImage(img, out + "/budget.png");
    }
    if (a.has("json")) printJson({{"budget", rows}});
    else std::cout << md;
    return kOk;
}

}  // namespace envmap::bench
