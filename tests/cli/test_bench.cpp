// `envmap-bench accuracy` end to end on a small matrix: the TSV's rows and columns, errors
// that order the filters as they must on a 4:1 reduction, the markdown table and plot, and
// --replot rewriting them from the TSV alone; `envmap-bench solid-angle`; and `envmap` itself
// without the benchmark commands; `envmap-bench budget` on tiny budgets; `envmap-bench ibl` on
// its small matrix, with cmgen where it is installed.
#include "support/cli_run.h"

#include <envmap/formats.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace envmap::test;
namespace fs = std::filesystem;

namespace {

// Runs `envmap-bench ARGS`.
Result runBench(const std::string& args, const TempDir& dir) { return runProgram(ENVMAP_BENCH_TOOL, args, dir); }

// The rows of a TSV of envmap-bench whose first line starts with `tag` (then its header).
std::vector<std::map<std::string, std::string>> readRows(const std::string& tsv,
                                                         const std::string& tag = "# envmap bench accuracy, ",
                                                         std::vector<std::string>* columns = nullptr) {
    std::istringstream in(readText(tsv));
    std::string line, header;
    std::getline(in, line);  // e.g. "# envmap bench accuracy, DATE, N cores, memcpy X GB/s"
    EXPECT_EQ(line.rfind(tag, 0), 0u) << line;
    std::getline(in, header);
    std::vector<std::string> names;
    std::istringstream h(header);
    for (std::string n; std::getline(h, n, '\t');) names.push_back(n);
    std::vector<std::map<std::string, std::string>> rows;
    while (std::getline(in, line)) {
        std::istringstream l(line);
        std::map<std::string, std::string> r;
        std::size_t i = 0;
        for (std::string v; std::getline(l, v, '\t') && i < names.size(); ++i) r[names[i]] = v;
        rows.push_back(r);
    }
    if (columns) *columns = names;
    return rows;
}

// Every file under `dir` with its contents.
std::map<std::string, std::string> filesUnder(const fs::path& dir) {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) m[e.path().string()] = readText(e.path().string());
    return m;
}

}  // namespace

TEST(BenchAccuracy, SmallMatrixWritesOrderedErrorsAndReplots) {
    TempDir dir;
    const std::string out = dir / "results";
    // Sources of 64 (cube-face equivalent) to outputs of 16 and 32: reductions of 4:1 and 2:1.
    const Result r = runBench("accuracy --quick --no-peers --devices cpu --pairs latlong:cube,cube:sphere "
                               "--filters nearest,bilinear,area --threads 1,2 --quiet --out " + q(out),
                               dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rows = readRows(out + "/accuracy.tsv");
    // pairs x sizes x filters x (thread counts + the CLI as a process)
    ASSERT_EQ(rows.size(), 2u * 2 * 3 * (2 + 1));
    std::map<std::string, double> rmse, energy, cliRmse;
    for (const auto& row : rows) {
        // Which time is which: libenvmap's kernels in-process, the CLI as a whole process.
        EXPECT_EQ(row.at("timing"), row.at("device") == "envmap" ? "process" : "kernel") << row.at("device");
        const int runs = std::stoi(row.at("runs"));
        EXPECT_GE(runs, 1);
        EXPECT_LE(runs, 3);
        EXPECT_GT(std::stod(row.at("seconds")), 0.0);
        EXPECT_GT(std::stod(row.at("mtexel_per_s")), 0.0);
        const double e = std::stod(row.at("rmse_avg"));
        EXPECT_TRUE(e > 0 && std::isfinite(e)) << e;
        const std::string key = row.at("from") + ">" + row.at("to") + " " + row.at("size") + " " + row.at("filter");
        if (row.at("device") == "envmap") {
            // Scored on its own grid: node for an OpenEXR cube (or a lat-long in .exr), cell
            // for a sphere map.
            const bool node = row.at("to") == "cube" || row.at("to") == "latlong";
            EXPECT_NE(row.at("note").find(node ? "node grid" : "cell grid"), std::string::npos) << row.at("note");
            cliRmse[key.substr(0, key.find(" (default)"))] = e;
        } else if (row.at("threads") == "1") {
            rmse[key] = e;
            energy[key] = std::abs(std::stod(row.at("energy_err")));
        } else {
            EXPECT_EQ(rmse.at(key), e) << key << ": results differ between thread counts";
        }
    }
    // On the 4:1 reduction the area filter is the most accurate and keeps the energy best. (At
    // these tiny sizes the 2-degree sun spans about one texel, so the truth's own quadrature
    // limits the energy to ~3e-4; the 1e-4 bound is the filter tests' business.)
    for (const std::string pair : {"latlong>cube 16 ", "cube>sphere 16 "}) {
        EXPECT_LT(rmse.at(pair + "area"), 0.5 * rmse.at(pair + "bilinear")) << pair;
        EXPECT_LT(rmse.at(pair + "area"), 0.5 * rmse.at(pair + "nearest")) << pair;
        EXPECT_LT(energy.at(pair + "area"), 0.1 * energy.at(pair + "bilinear")) << pair;
        EXPECT_LT(energy.at(pair + "area"), 1e-3) << pair;
    }
    // The CLI's errors on its node grid are of the kernel's order on the cell grid (the same
    // filter, the same reduction; the grids' texels differ by half a texel).
    for (const auto& [key, e] : cliRmse) {
        ASSERT_TRUE(rmse.count(key)) << key;
        EXPECT_LT(e, 3 * rmse.at(key)) << key;
        EXPECT_GT(e, rmse.at(key) / 3) << key;
    }
    const std::string md = readText(out + "/accuracy.md");
    EXPECT_NE(md.find("| latlong | cube | area | cpu | kernel | 16 | 1 |"), std::string::npos) << md.substr(0, 2000);
    EXPECT_NE(md.find("| latlong | cube | bilinear (default) | envmap | process | 16 |"), std::string::npos)
        << md.substr(0, 2000);
    ASSERT_TRUE(fs::exists(out + "/accuracy.png"));

    // --replot: the table and plot come back from the TSV alone; the TSV is unchanged.
    const std::string tsv = readText(out + "/accuracy.tsv");
    fs::remove(out + "/accuracy.md");
    fs::remove(out + "/accuracy.png");
    const Result rp = runBench("accuracy --replot " + q(out + "/accuracy.tsv") + " --quiet --out " + q(out), dir);
    ASSERT_EQ(rp.code, 0) << rp.err;
    EXPECT_EQ(readText(out + "/accuracy.tsv"), tsv);
    EXPECT_EQ(readText(out + "/accuracy.md"), md);
    EXPECT_TRUE(fs::exists(out + "/accuracy.png"));

    // A file that is not such a TSV is an input error (exit 3), and nothing is written.
    std::ofstream(dir / "bad.tsv") << "hello\n";
    const Result bad = runBench("accuracy --replot " + q(dir / "bad.tsv") + " --out " + q(dir / "none"), dir);
    EXPECT_EQ(bad.code, 3) << bad.err;
    EXPECT_NE(bad.err.find("not an accuracy.tsv"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "none"));
}

// The solid-angle check: one row per size with the reference's verdict, the same JSON keys as
// before it left `envmap analyze`.
TEST(BenchSolidAngle, ReportsTheLibraryWithinAFewUlpsOfTheReference) {
    TempDir dir;
    const Result r = runBench("solid-angle --format cube --grid cell --sizes 1,16 --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* key : {"\"accuracy\"", "\"texels_checked\"", "\"all_texels\"", "\"rim_texels_checked\"",
                            "\"max_rel_error\"", "\"max_rel_error_rim\"", "\"max_rel_error_textbook_double\"",
                            "\"max_rel_error_textbook_float\""})
        EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
    const Result t = runBench("solid-angle --format sphere --sizes 16", dir);
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_NE(t.out.find("textbook f64"), std::string::npos) << t.out;
    EXPECT_EQ(runBench("solid-angle --sizes x", dir).code, 2);
}

// The shipped tool carries no benchmark: `envmap bench` and `envmap analyze --accuracy` are
// usage errors, and its help does not list them.
TEST(BenchSolidAngle, EnvmapHasNoBenchmarkCommands) {
    TempDir dir;
    EXPECT_EQ(runEnvmap("bench accuracy --quick", dir).code, 2);
    EXPECT_EQ(runEnvmap("analyze --accuracy", dir).code, 2);
    const Result help = runEnvmap("--help", dir);
    EXPECT_EQ(help.code, 0);
    EXPECT_EQ(help.out.find("bench"), std::string::npos) << help.out;
    const Result bench = runBench("--help", dir);
    EXPECT_EQ(bench.code, 0);
    EXPECT_NE(bench.out.find("solid-angle"), std::string::npos) << bench.out;
}

// envmap-bench budget: every format at the budget, the analytic errors ordered as the
// filters' orders of accuracy (nearest > bilinear on a smooth environment), the photo columns
// measured only where the photograph is reduced, and files only with --out.
TEST(BenchBudget, EveryFormatAtTheBudgetWithOrderedErrors) {
    TempDir dir;
    // A 64 x 32 lat-long photograph (2048 texels): measured at budget 600, not at 6000.
    ASSERT_EQ(runEnvmap("convert " + q(ENVMAP_SOURCE_DIR "/data/forest.exr") + " " + q(dir / "p.exr") +
                            " --to latlong --size 64 --grid cell --quiet --from latlong",
                        dir).code, 0);
    const Result r = runBench("budget --budgets 600,6000 --samples 2000 --json --hdri " + q(dir / "p.exr"), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    std::map<std::string, int> perFormat;
    for (const auto& row : j["budget"]) {
        const std::string f = row["format"], filter = row["filter"];
        ++perFormat[f];
        const bool photo = row["budget"] == 600;
        EXPECT_EQ(row["photo_median_rel"].is_null(), !photo) << row.dump();
        if (photo) {
            EXPECT_GT(row["photo_median_rel"].get<double>(), 0.0) << row.dump();
            // The area filter keeps the energy (the point filters need not: a sun texel or two).
            if (filter == "area") {
                EXPECT_NEAR(row["photo_energy_ratio"].get<double>(), 1.0, 0.05) << row.dump();
            }
        }
        EXPECT_EQ(row["analytic_mean_rel"].is_null(), filter == "area") << row.dump();
    }
    EXPECT_EQ(perFormat.size(), envmap::kAllFormats.size());
    for (const auto& [f, n] : perFormat) EXPECT_EQ(n, 8) << f;  // 2 budgets x 4 filters
    for (const auto& a : j["budget"])
        for (const auto& b : j["budget"])
            if (a["format"] == b["format"] && a["budget"] == b["budget"] && a["filter"] == "nearest" && b["filter"] == "bilinear") {
                EXPECT_GT(a["analytic_mean_rel"].get<double>(), 2 * b["analytic_mean_rel"].get<double>()) << a["format"];
            }
    EXPECT_FALSE(fs::exists(dir / "budget.md"));
}

// envmap-bench ibl --small, without --out: ibl.tsv and ibl.md in ./bench-results of the working
// directory, nothing under the committed bench/results changed. Each level of the fast chain and of
// cmgen scored against the exact chain: finite, positive errors, the fast one falling with the
// samples at the narrowest lobe; cmgen's rows there exactly when cmgen is installed, its levels
// at its own roughness values, its SH in libenvmap's frame (close to ours on a smooth map).
TEST(BenchIbl, SmallMatrixScoresEveryLevelAgainstTheExactChain) {
    TempDir dir;
    const fs::path results = fs::path(ENVMAP_SOURCE_DIR) / "bench" / "results";
    const auto before = filesUnder(results);
    // env -C: the benchmark's working directory is the test's folder.
    const Result r = runProgram("/usr/bin/env", "-C " + q(dir.path().string()) + " " + q(ENVMAP_BENCH_TOOL) + " ibl --small", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("about "), std::string::npos) << r.err;  // how long it will run, said first
    EXPECT_EQ(filesUnder(results), before);
    const std::string out = dir / "bench-results";
    std::vector<std::string> columns;
    const auto rows = readRows(out + "/ibl.tsv", "# envmap bench ibl, ", &columns);
    EXPECT_EQ(columns, (std::vector<std::string>{"input", "quantity", "size", "levels", "level", "face", "roughness", "alpha",
                                                 "tool", "method", "device", "samples", "level_samples", "timing", "seconds",
                                                 "chain_seconds", "rel_rmse", "energy_err", "options", "note"}));
    const bool cmgen = std::system("command -v cmgen > /dev/null 2>&1") == 0;
    // Per input: libenvmap's levels 1 to 3 (16, 8, 4) and cmgen's level 1 (16, r = 1) for the
    // exact chain and the fast one at 64 and 1024 samples, cmgen at both counts on its level;
    // irradiance exact and from the SH, ours and cmgen's.
    std::map<std::string, int> count;
    std::map<std::string, double> fastRmse;
    std::map<std::string, int> fastSamples;
    for (const auto& row : rows) {
        const std::string key = row.at("input") + " " + row.at("quantity") + " " + row.at("levels") + " " + row.at("tool") +
                                " " + row.at("method");
        ++count[key];
        const double e = std::stod(row.at("rel_rmse")), chain = std::stod(row.at("chain_seconds"));
        EXPECT_TRUE(std::isfinite(chain) && chain > 0) << key << " " << chain;
        if (row.at("tool") == "libenvmap") {
            EXPECT_EQ(row.at("device"), "cpu") << key;
            EXPECT_EQ(row.at("timing"), "kernel") << key;
            EXPECT_GT(std::stod(row.at("seconds")), 0.0) << key;
        } else {
            EXPECT_EQ(row.at("timing"), "process") << key;
        }
        if (row.at("method") == "exact") {
            EXPECT_EQ(e, 0.0) << key;  // the reference
        } else {
            EXPECT_TRUE(std::isfinite(e) && e > 0) << key << " " << e;
        }
        if (row.at("quantity") == "specular") {
            EXPECT_GT(std::stod(row.at("roughness")), 0.0) << key;  // the mirror is left out
        }
        if (row.at("tool") == "cmgen" && row.at("quantity") == "specular") {
            // cmgen's level 1 of 2 (32 and 16): r = 1 - sqrt(1 - 1 / 1).
            EXPECT_EQ(row.at("face"), "16") << key;
            EXPECT_EQ(std::stod(row.at("roughness")), 1.0) << key;
            EXPECT_NE(row.at("options").find("--no-mirror --ibl-samples=" + row.at("samples")), std::string::npos) << row.at("options");
            if (row.at("input") == "smooth" && row.at("samples") == "1024") {
                EXPECT_LT(e, 0.1) << key;
            }
        }
        if (row.at("tool") == "cmgen" && row.at("quantity") == "irradiance" && row.at("input") == "smooth") {
            EXPECT_LT(e, 0.01) << "cmgen's SH in libenvmap's basis and frame";
        }
        if (row.at("method") == "fast" && row.at("levels") == "libenvmap" && row.at("level") == "1") {
            fastRmse[row.at("input") + " " + row.at("samples")] = e;
            fastSamples[row.at("input") + " " + row.at("samples")] = std::stoi(row.at("level_samples"));
        }
    }
    for (const std::string in : {"smooth", "sun"}) {
        EXPECT_EQ(count[in + " specular libenvmap libenvmap exact"], 3) << in;
        EXPECT_EQ(count[in + " specular libenvmap libenvmap fast"], 6) << in;
        EXPECT_EQ(count[in + " specular cmgen libenvmap exact"], 1) << in;
        EXPECT_EQ(count[in + " specular cmgen libenvmap fast"], 2) << in;
        EXPECT_EQ(count[in + " specular cmgen cmgen ld"], cmgen ? 2 : 0) << in;
        EXPECT_EQ(count[in + " irradiance  libenvmap exact"], 1) << in;
        EXPECT_EQ(count[in + " irradiance  libenvmap sh"], 1) << in;
        EXPECT_EQ(count[in + " irradiance  cmgen sh"], cmgen ? 1 : 0) << in;
        // Level 1 (r = 1/3 on 16 x 16 faces), the narrowest lobe: more samples taken, less error.
        EXPECT_GT(fastSamples.at(in + " 1024"), fastSamples.at(in + " 64")) << in;
        EXPECT_LT(fastRmse.at(in + " 1024"), 0.8 * fastRmse.at(in + " 64")) << in;
    }
    std::size_t expected = 2 * (3 + 6 + 1 + 2 + 2 + (cmgen ? 3 : 0));
    EXPECT_EQ(rows.size(), expected);
    const std::string md = readText(out + "/ibl.md");
    EXPECT_NE(md.find("| input | faces | level | r | exact cpu | fast cpu 64 | fast cpu 1024 |"), std::string::npos) << md;
    EXPECT_NE(md.find("## Irradiance"), std::string::npos) << md;
    EXPECT_EQ(md.find("| cmgen 64 |") != std::string::npos, cmgen) << md;

    // Usage errors before any work: a device that is not cpu or gpu, a size cmgen and the
    // chain refuse.
    EXPECT_EQ(runBench("ibl --small --devices tpu --out " + q(dir / "x"), dir).code, 2);
    EXPECT_EQ(runBench("ibl --small --sizes 48 --out " + q(dir / "x"), dir).code, 2);
    EXPECT_FALSE(fs::exists(dir / "x"));
    if (!cmgen) GTEST_SKIP() << "cmgen (libfilament-tools) not on PATH: its rows were checked absent";
}
