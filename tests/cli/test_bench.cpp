// `envmap-bench accuracy` end to end on a small matrix: the TSV's rows and columns, errors
// that order the filters as they must on a 4:1 reduction, the markdown table and plot, and
// --replot rewriting them from the TSV alone; `envmap-bench solid-angle`; and `envmap` itself
// without the benchmark commands; `envmap-bench budget` on tiny budgets.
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

std::vector<std::map<std::string, std::string>> readRows(const std::string& tsv) {
    std::istringstream in(readText(tsv));
    std::string line, header;
    std::getline(in, line);  // "# envmap bench accuracy, DATE, N cores, memcpy X GB/s"
    EXPECT_EQ(line.rfind("# envmap bench accuracy, ", 0), 0u) << line;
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
    return rows;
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
