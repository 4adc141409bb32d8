// envmap-bench solid-angle: how accurate the library's exact texel solid angles are, against
// the binary128 reference of solid_angle_reference.h (measureSolidAngleAccuracy), and how much
// the textbook formulas lose in double and float. docs/sampling.md quotes its table.
#include "bench_tool.h"
#include "cli.h"
#include "options.h"
#include "solid_angle_accuracy.h"

#include <cstdio>
#include <iostream>
#include <iterator>

namespace envmap::bench {

using namespace cli;

namespace {

std::vector<OptionSpec> spec() {
    return {
        {"format", true, "format to check: " + modeChoices<Format>() + " (default: all)", "F"},
        {"grid", true, "texel grid: cell | node (default: both)", "G"},
        {"sizes", true, "comma-separated sizes (default 1,16,256,4096,65536)", "LIST"},
        {"threads", true, "worker threads (0 = all; results do not depend on it)", "N"},
        {"json", false, "print one JSON object"},
        {"help", false, "this text"},
    };
}

}  // namespace

int cmdSolidAngle(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText("envmap-bench solid-angle [--format F] [--grid G] [--sizes N,N,...] [--json]",
                               "The library's texel solid angles (envmap/analyze.h) against a 113-bit reference, and\n"
                               "the textbook formulas in double and float against the same reference.",
                               sp);
        return kOk;
    }
    std::vector<Format> formats;
    if (a.has("format")) formats.push_back(parseFormatOrThrow(a.get("format"), "--format"));
    else formats.assign(std::begin(kAllFormats), std::end(kAllFormats));
    std::vector<Grid> grids;
    if (a.has("grid")) grids.push_back(parseGridOrThrow(a.get("grid"), "--grid"));
    else grids = {Grid::Cell, Grid::Node};
    const std::vector<int> sizes = intList(a.get("sizes", "1,16,256,4096,65536"), "--sizes");
    const int threads = a.getInt("threads", 0);
    nlohmann::json rows = nlohmann::json::array();
    if (!a.has("json"))
        std::printf("%-11s %-5s %6s %8s %8s %12s %12s %12s %12s\n", "format", "grid", "size", "texels", "rim", "library",
                    "rim texels", "textbook f64", "textbook f32");
    for (Format f : formats)
        for (Grid g : grids)
            for (int n : sizes) {
                if (f == Format::LatLong && (n < 2 || n % 2)) continue;
                const SolidAngleAccuracy r = measureSolidAngleAccuracy(f, g, n, 4096, threads);
                if (a.has("json")) {
                    rows.push_back({{"format", toString(f)},
                                    {"grid", toString(g)},
                                    {"size", n},
                                    {"texels_checked", r.texelsChecked},
                                    {"all_texels", r.allTexels},
                                    {"rim_texels_checked", r.partialChecked},
                                    {"max_rel_error", r.maxRelError},
                                    {"max_rel_error_rim", r.maxRelErrorPartial},
                                    {"max_rel_error_textbook_double", r.maxRelErrorNaiveDouble},
                                    {"max_rel_error_textbook_float", r.maxRelErrorNaiveFloat}});
                } else {
                    std::printf("%-11s %-5s %6d %8lld %8lld %12.3g %12.3g %12.3g %12.3g\n", std::string(toString(f)).c_str(),
                                std::string(toString(g)).c_str(), n, static_cast<long long>(r.texelsChecked),
                                static_cast<long long>(r.partialChecked), r.maxRelError, r.maxRelErrorPartial,
                                r.maxRelErrorNaiveDouble, r.maxRelErrorNaiveFloat);
                }
            }
    if (a.has("json")) printJson({{"accuracy", rows}});
    else
        std::cout << "\nworst relative error per texel against a binary128 reference (one face: all texels up to 4096,\n"
                     "else a 64x64 grid of texels plus every rim texel of the sampled rows). textbook: cube four-corner\n"
                     "atan antiderivative (eac: the same at s = tan(pi a / 4)), lat-long sine difference, disks Green's theorem on the clipped texel,\n"
                     "equal-area 4 pi x the texel's (u, v) area, octahedral a fan of van Oosterom-Strackee triangles\n"
                     "between normalised corners of the texel's pieces on each octahedron face.\n";
    return kOk;
}

}  // namespace envmap::bench
