// envmap analyze — per-texel solid angle and distortion of a format (envmap/analyze.h).
//
//   envmap analyze --format F --size N [--layout L] [--grid G] [--json] [--maps PREFIX]
//   envmap analyze FILE [--json] [--maps PREFIX]          geometry of the map in FILE
//   envmap analyze --compare --budget TEXELS [--grid G] [--plot FILE.png] [--json]
// The accuracy of the solid angles against a 113-bit reference is measured by
// `envmap-bench solid-angle` (bench/accuracy/).
#include "cli.h"
#include "options.h"

#include <envmap/analyze.h>
#include <envmap/io.h>
#include <envmap/layout.h>
#include <envmap/plot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>


namespace envmap::cli {

namespace {

constexpr double kDeg = 180.0 / kPi<double>;

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"format", true, "format to analyse: " + modeChoices<Format>(), "F"},
        {"size", true, "--size of the map (cube face edge; lat-long width; disk diameter)", "N"},
        {"layout", true, "layout of the maps written by --maps (default: hcross / sidebyside / single)", "L"},
        {"grid", true, "texel grid: cell (GL, default) | node (OpenEXR envmap)", "G"},
        {"maps", true, "write PREFIX_solid_angle.{exr,png} and PREFIX_anisotropy.{exr,png}", "PREFIX"},
        {"compare", false, "every format at the same texel budget (needs --budget)"},
        {"budget", true, "texel budget for --compare", "TEXELS"},
        {"plot", true, "--compare: write the distributions as a PNG plot", "FILE"},
        {"threads", true, "worker threads (0 = all; results do not depend on it)", "N"},
        {"json", false, "print one JSON object"},
        {"quiet", false, "no 'wrote' lines or warnings on the terminal"},
        {"help", false, "this text"},
    };
    for (auto& o : readOptionSpecs()) s.push_back(o);
    return s;
}

Grid gridFrom(const Args& a, Grid fallback = Grid::Cell) {
    if (!a.has("grid")) return fallback;
    return parseGridOrThrow(a.get("grid"), "--grid");
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string num(double v, int prec = 6) {
    if (std::isinf(v)) return "inf";
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", prec, v);
    return b;
}

nlohmann::json statsJson(const SamplingStats& s, Layout layout) {
    nlohmann::json j;
    j["format"] = toString(s.format);
    j["layout"] = toString(layout);
    j["grid"] = toString(s.grid);
    j["size"] = s.size;
    j["face_width"] = s.faceWidth;
    j["face_height"] = s.faceHeight;
    j["faces"] = s.faces;
    j["texels"] = s.texels;
    j["used_texels"] = s.usedTexels;
    j["inside_texels"] = s.insideTexels;
    j["partial_texels"] = s.partialTexels;
    j["total_solid_angle"] = s.totalSolidAngle;
    j["min_solid_angle"] = s.minSolidAngle;
    j["max_solid_angle"] = s.maxSolidAngle;
    j["mean_solid_angle"] = s.meanSolidAngle;
    j["ratio_max_min"] = s.ratioMaxMin;
    j["cv"] = s.cv;
    j["unused_fraction"] = s.unusedFraction;
    j["anisotropy_max"] = finiteOrNull(s.anisotropyMax);
    j["anisotropy_median"] = finiteOrNull(s.anisotropyMedian);
    j["anisotropy_max_in_texel"] = finiteOrNull(s.anisotropyMaxInTexel);  // null: unbounded (a singular point)
    j["max_angular_size_deg"] = s.maxAngularSize * kDeg;
    j["max_angular_size_inside_deg"] = s.maxAngularSizeInside * kDeg;
    j["effective_resolution"] = {
        {"ideal_angular_size_deg", s.idealAngularSize * kDeg},
        {"effective_texels_solid_angle", s.effectiveTexelsSolidAngle},
        {"efficiency_solid_angle", s.efficiencySolidAngle},
        {"effective_texels_angular", s.effectiveTexelsAngular},
        {"efficiency_angular", s.efficiencyAngular},
    };
    return j;
}

void printStats(const SamplingStats& s, Layout layout) {
    std::cout << toString(s.format) << ", size " << s.size << " (" << s.faces << " face" << (s.faces > 1 ? "s" : "")
              << " of " << s.faceWidth << "x" << s.faceHeight << "), grid " << toString(s.grid) << ", layout "
              << toString(layout) << "\n"
              << "  texels              " << s.texels << " (used " << s.usedTexels << ", of which " << s.partialTexels
              << " cut by the rim; unused " << num(100 * s.unusedFraction, 4) << " %)\n"
              << "  total solid angle   " << num(s.totalSolidAngle, 17) << " sr (4 pi = " << num(4 * kPi<double>, 17)
              << ")\n"
              << "  texel solid angle   min " << num(s.minSolidAngle) << "  max " << num(s.maxSolidAngle) << "  mean "
              << num(s.meanSolidAngle) << " sr   (texels wholly inside)\n"
              << "  max / min           " << num(s.ratioMaxMin) << "    cv " << num(s.cv) << "\n"
              << "  anisotropy          max " << num(s.anisotropyMax) << "  median " << num(s.anisotropyMedian)
              << " (texel centres); worst within a texel " << num(s.anisotropyMaxInTexel) << "\n"
              << "  angular size        worst " << num(s.maxAngularSize * kDeg) << " deg per texel (wholly inside: "
              << num(s.maxAngularSizeInside * kDeg) << " deg)\n"
              << "  effective resolution for " << s.texels << " texels (ideal texel " << num(s.idealAngularSize * kDeg)
              << " deg):\n"
              << "    by solid angle    " << num(s.effectiveTexelsSolidAngle) << " uniform texels, efficiency "
              << num(s.efficiencySolidAngle, 4) << "\n"
              << "    by angular size   " << num(s.effectiveTexelsAngular) << " uniform texels, efficiency "
              << num(s.efficiencyAngular, 4) << "\n";
}

Layout mapsLayout(Format f, Layout requested) {
    if (requested != Layout::Auto && requested != Layout::Separate) return requested;
    return defaultLayout(f, ".png");  // one image a format, viewable as it is
}

void writeMaps(Format f, int size, Grid g, Layout requested, const std::string& prefix, int threads, bool quiet) {
    const Layout layout = mapsLayout(f, requested);
    if (!layoutValidFor(f, layout))
        throw Error(Error::Kind::Usage, "--layout " + std::string(toString(layout)) + " does not suit a " +
                                            std::string(toString(f)) + " map");
    const Image sa = packLayout(samplingMap(f, size, g, SamplingQuantity::SolidAngle, threads), layout);
    const Image an = packLayout(samplingMap(f, size, g, SamplingQuantity::Anisotropy, threads), layout);
    const Image cov = packLayout(samplingMap(f, size, g, SamplingQuantity::Coverage, threads), layout);
    const std::vector<std::pair<std::string, std::string>> tags{
        {"envmap:format", std::string(toString(f))},
        {"envmap:layout", std::string(toString(layout))},
        {"envmap:grid", std::string(toString(g))}};
    auto with = [&](const char* quantity) {
        auto t = tags;
        t.push_back({"envmap:quantity", quantity});
        return t;
    };
    std::vector<std::string> written;
    for (const auto& f2 : writeImage(sa, prefix + "_solid_angle.exr", {}, with("texel solid angle [sr]")).files)
        written.push_back(f2);
    for (const auto& f2 : writeImage(an, prefix + "_anisotropy.exr", {}, with("anisotropy at the texel centre")).files)
        written.push_back(f2);

    // colour ranges over the texels holding data
    double lo = std::numeric_limits<double>::infinity(), hi = 0, ahi = 1;
    for (std::size_t i = 0; i < sa.pixels().size(); ++i) {
        if (!(cov.pixels()[i] > 0)) continue;
        const double v = sa.pixels()[i], a = an.pixels()[i];
        if (v > 0) lo = std::min(lo, v);
        hi = std::max(hi, v);
        if (std::isfinite(a)) ahi = std::max(ahi, a);
    }
    if (!(hi > lo)) lo = 0;
    plot::ColourBarOptions o;
    o.title = std::string(toString(f)) + " " + std::to_string(size) + ": texel solid angle";
    o.units = "sr";
    o.lo = lo;
    o.hi = hi;
    for (const auto& f2 : writeImage(plot::falseColour(sa.view(), cov.view(), o), prefix + "_solid_angle.png").files)
        written.push_back(f2);
    o.title = std::string(toString(f)) + " " + std::to_string(size) + ": anisotropy (singular value ratio)";
    o.units = "ratio";
    o.lo = 1;
    o.hi = std::max(2.0, std::min(ahi, 1e3));
    o.logScale = true;
    Image anMask = cov;  // texels whose centre lies outside the disk have no centre value
    for (std::size_t i = 0; i < anMask.pixels().size(); ++i)
        if (!(an.pixels()[i] > 0)) anMask.pixels()[i] = 0;
    for (const auto& f2 : writeImage(plot::falseColour(an.view(), anMask.view(), o), prefix + "_anisotropy.png").files)
        written.push_back(f2);
    if (!quiet)
        printWritten(written);
    if (plot::fontPath().empty()) warn("no TrueType font found (install fonts-dejavu-core): the PNGs carry no labels", quiet);
}

int runCompare(const Args& a) {
    if (!a.has("budget")) throw Error(Error::Kind::Usage, "--compare needs --budget TEXELS");
    const double b = a.getDouble("budget", 0);
    if (!(b >= 1 && b <= 4e12)) throw Error(Error::Kind::Usage, "--budget must be between 1 and 4e12 texels");
    const std::int64_t budget = std::int64_t(b);
    const Grid g = gridFrom(a);
    chargeMemory(kUsage, "a comparison at --budget " + std::to_string(budget) + " texels");
    AnalyzeOptions o;
    o.threads = a.getInt("threads", 0);
    o.histogramBins = 60;
    std::vector<SamplingStats> all;
    for (Format f : kAllFormats) {
        const int n = sizeForBudget(f, budget);
        if (n == 0) continue;
        all.push_back(analyzeSampling(f, n, g, o));
    }
    if (all.empty()) throw Error(Error::Kind::Usage, "--budget " + std::to_string(budget) + " is too small for any format");
    if (a.has("plot")) {
        plot::Panel ps{"texel solid angle (texels wholly inside)", "solid angle / (4 pi / texels)", "fraction of texels", true, {}};
        plot::Panel pa{"anisotropy at texel centres", "singular value ratio", "fraction of texels", true, {}};
        for (std::size_t i = 0; i < all.size(); ++i) {
            auto series = [&](Histogram h) {
                h.normalise();
                plot::Series s{std::string(toString(all[i].format)) + " " + std::to_string(all[i].size), {}, {},
                               plot::seriesColour(int(i))};
                const int n = int(h.counts.size());
                for (int k = 0; k < n; ++k) {
                    s.x.push_back(h.lo * std::pow(h.hi / h.lo, (k + 0.5) / n));
                    s.y.push_back(h.counts[k]);
                }
                return s;
            };
            ps.series.push_back(series(all[i].solidAngleHistogram));
            pa.series.push_back(series(all[i].anisotropyHistogram));
        }
        const Image img = plot::linePlot({ps, pa}, 640, 440,
                                         "every format at a budget of " + std::to_string(budget) + " texels (" +
                                             std::string(toString(g)) + " grid); bins are log-spaced");
        const auto rep = writeImage(img, a.get("plot"));
        if (!a.has("json") && !a.has("quiet"))
            printWritten(rep.files);
    }
    if (a.has("json")) {
        nlohmann::json j;
        j["budget"] = budget;
        j["grid"] = toString(g);
        j["formats"] = nlohmann::json::array();
        for (const auto& s : all) j["formats"].push_back(statsJson(s, mapsLayout(s.format, Layout::Auto)));
        printJson(j);
        return kOk;
    }
    std::cout << "texel budget " << budget << ", grid " << toString(g)
              << " (solid angles over texels wholly inside; angular size over all used texels)\n\n";
    int nameWidth = 11;  // the longest format name ("octahedral-equal-area")
    for (const auto& s : all) nameWidth = std::max(nameWidth, int(toString(s.format).size()));
    std::printf("%-*s %6s %11s %7s %11s %11s %8s %7s %9s %9s %9s %8s %8s\n", nameWidth, "format", "size", "texels", "used%",
                "min sr", "max sr", "max/min", "cv", "aniso max", "aniso med", "max deg", "eff(sr)", "eff(deg)");
    for (const auto& s : all)
        std::printf("%-*s %6d %11lld %7.2f %11.4g %11.4g %8.4g %7.4f %9s %9.4g %9.4g %8.4f %8.4f\n", nameWidth,
                    std::string(toString(s.format)).c_str(), s.size, static_cast<long long>(s.texels),
                    100.0 * double(s.usedTexels) / double(s.texels), s.minSolidAngle, s.maxSolidAngle, s.ratioMaxMin, s.cv,
                    num(s.anisotropyMax, 4).c_str(), s.anisotropyMedian, s.maxAngularSize * kDeg, s.efficiencySolidAngle,
                    s.efficiencyAngular);
    std::cout << "\nideal equal-area texel for this budget: " << num(all[0].idealAngularSize * kDeg, 4)
              << " deg; eff = uniform texels needed to match the coarsest texel / texels\n";
    return kOk;
}

}  // namespace

std::vector<OptionSpec> analyzeOptions() { return spec(); }

int cmdAnalyze(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText(
            "envmap analyze --format F --size N [options] | FILE [options] | --compare --budget TEXELS",
            "Exact per-texel solid angle and distortion of an environment-map format: totals, extremes,\n"
            "coefficient of variation, unused texels, anisotropy (singular value ratio of the mapping's\n"
            "Jacobian), worst angular size per texel and the effective resolution for the texel budget.\n"
            "FILE takes the geometry (format, size, grid, layout) of a map file. --compare puts every format\n"
            "at one texel budget side by side. (envmap-bench solid-angle checks the solid angles against a\n"
            "113-bit reference.)",
            sp);
        return kOk;
    }
    const bool compare = a.has("compare"), file = !a.positional().empty();
    refuseUnless(a, !compare, {"format", "size", "layout", "maps"}, "with --compare (it sets every format's size from --budget)");
    if (compare && file) throw Error(Error::Kind::Usage, "--compare takes no FILE");
    refuseUnless(a, compare, {"budget", "plot"}, "without --compare");
    refuseUnless(a, file, {"from", "in-layout", "in-grid", "in-colorspace", "part"}, "without a FILE to read");
    refuseUnless(a, a.has("maps"), {"layout"}, "without --maps (it is the layout of the maps' files)");
    if (compare) return runCompare(a);

    Format f;
    int size;
    Grid g;
    Layout layout = a.has("layout") ? parseLayoutOrThrow(a.get("layout"), "--layout") : Layout::Auto;
    if (!a.positional().empty()) {
        if (a.positional().size() != 1) throw Error(Error::Kind::Usage, "analyze takes at most one FILE");
        if (a.has("format") || a.has("size"))
            throw Error(Error::Kind::Usage, "give either FILE or --format/--size, not both");
        chargeMemory(kInput, "reading " + a.positional()[0]);
        const EnvMap m = readInput(a.positional()[0], readOptionsFrom(a), a.has("quiet") || a.has("json"));
        f = m.format();
        size = m.size();
        g = gridFrom(a, m.grid());
        if (!a.has("layout")) layout = m.layout();
    } else {
        if (!a.has("format") || !a.has("size"))
            throw Error(Error::Kind::Usage, "analyze needs --format and --size, a FILE or --compare (see --help)");
        f = parseFormatOrThrow(a.get("format"), "--format");
        size = a.getInt("size", 0);
        g = gridFrom(a);
    }
    if (!layoutValidFor(f, layout))
        throw Error(Error::Kind::Usage, "--layout " + std::string(toString(layout)) + " does not suit a " +
                                            std::string(toString(f)) + " map");
    if (layout == Layout::Auto) layout = mapsLayout(f, Layout::Auto);
    chargeMemory(kUsage, "analysing a " + std::string(toString(f)) + " map of size " + std::to_string(size));
    AnalyzeOptions o;
    o.threads = a.getInt("threads", 0);
    const SamplingStats s = analyzeSampling(f, size, g, o);
    if (a.has("maps")) writeMaps(f, size, g, layout, a.get("maps"), o.threads, a.has("json") || a.has("quiet"));
    if (a.has("json")) printJson(statsJson(s, layout));
    else printStats(s, layout);
    return kOk;
}

}  // namespace envmap::cli
