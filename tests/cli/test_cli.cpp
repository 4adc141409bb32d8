// The built `envmap` tool (ENVMAP_CLI) on the bundled sample: conversions to every format and
// layout and back with stated error bounds, layouts moved without loss, `info --json`, exit
// codes, outputs left untouched by failing runs, and `--help` on every command.
#include "support/cli_run.h"

#include <envmap/io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace envmap;
namespace fs = std::filesystem;

namespace {

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

using test::q;
using test::readText;
using test::Result;
using test::TempDir;
constexpr auto envmapRun = test::runEnvmap;

// How far a round-tripped lat-long (cell grid) is from the original: the median and 90th
// percentile of |a - b| / (|b| + 0.01) over all texel channels (robust to the sun, whose
// blur would dominate any mean), and the ratio of the solid-angle weighted means (energy).
struct Diff {
    double median, p90, energy;
};
Diff compare(const EnvMap& a, const EnvMap& b) {
    EXPECT_EQ(a.storage().pixels().size(), b.storage().pixels().size());
    EXPECT_EQ(a.format(), Format::LatLong);
    std::vector<double> rel;
    double ea = 0, eb = 0;
    const int w = b.faceWidth(), h = b.faceHeight(), c = b.channels();
    for (int y = 0; y < h; ++y) {
        const double weight = std::cos(3.14159265358979 * ((y + 0.5) / h - 0.5));
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                const double va = a.face(0).at(x, y)[k], vb = b.face(0).at(x, y)[k];
                rel.push_back(std::abs(va - vb) / (std::abs(vb) + 0.01));
                ea += weight * va;
                eb += weight * vb;
            }
    }
    std::sort(rel.begin(), rel.end());
    return {rel[rel.size() / 2], rel[rel.size() * 9 / 10], ea / eb};
}

// The sample brought to lat-long 128 and back up to 256: a band-limited "original" (a plain
// point-sampled 4:1 reduction of the photograph is mostly aliasing, which any resampling
// would change by 10% per texel).
void makeReference(const TempDir& dir) {
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(dir / "ref128.exr") + " --to latlong --size 128 --grid cell --quiet",
                        dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(dir / "ref128.exr") + " " + q(dir / "ref.exr") +
                            " --to latlong --size 256 --grid cell --quiet",
                        dir).code, 0);
}

}  // namespace

// The sample, first brought to a band-limited lat-long 256 (the "original" here), -> FORMAT/LAYOUT at about
// twice its angular resolution -> lat-long 256 again, against that original: the loss of two
// bilinear resamplings plus file precision. Bounds (relative mean absolute error) are about
// twice the measured values, which are printed.
TEST(Cli, SampleConvertsToEveryFormatAndLayoutAndBack) {
    TempDir dir;
    ASSERT_TRUE(fs::exists(kSample)) << kSample;
    makeReference(dir);
    const EnvMap ref = readEnvMap(dir / "ref.exr");
    struct Case { const char* to; const char* layout; const char* file; const char* size; double median, p90; };
    // Measured: median 0.023-0.028, p90 0.10-0.13, energy within 0.4%; a flipped or
    // misplaced face would give errors of order 1.
    const std::vector<Case> cases{
        {"cube", "exr", "c.exr", "128", 0.05, 0.25},
        {"cube", "hcross", "c_hcross.exr", "128", 0.05, 0.25},
        {"cube", "vcross", "c_vcross.tif", "128", 0.05, 0.25},
        {"cube", "hstrip", "c_hstrip.exr", "128", 0.05, 0.25},
        {"cube", "vstrip", "c_vstrip.hdr", "128", 0.05, 0.25},
        {"cube", "separate", "c_%.exr", "128", 0.05, 0.25},
        {"latlong", "single", "l.hdr", "512", 0.05, 0.25},
        {"sphere", "single", "s.exr", "384", 0.05, 0.25},
        {"paraboloid", "sidebyside", "p.exr", "192", 0.05, 0.25},
        {"paraboloid", "separate", "p_%.tif", "192", 0.05, 0.25},
        {"octahedral-equal-area", "single", "o.exr", "256", 0.05, 0.25},  // read back by its tag
        {"octahedral", "single", "oct.exr", "256", 0.05, 0.25},
        {"eac", "hcross", "e.exr", "128", 0.05, 0.25},        // read back by its tag
        {"eac", "eac3x2", "e3x2.exr", "128", 0.05, 0.25},
        {"eac", "separate", "e_%.exr", "128", 0.05, 0.25},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.to) + "/" + c.layout + " " + c.file);
        const std::string mid = dir / c.file, back = dir / "back.exr";
        const Result r1 = envmapRun("convert " + q(dir / "ref.exr") + " " + q(mid) + " --to " + c.to + " --layout " + c.layout +
                                        " --size " + c.size + " --quiet",
                                    dir);
        ASSERT_EQ(r1.code, 0) << r1.err;
        // .hdr keeps no tags: the vertical strip is found by its 1:6 aspect ratio.
        const Result r2 =
            envmapRun("convert " + q(mid) + " " + q(back) + " --to latlong --size 256 --grid cell --quiet", dir);
        ASSERT_EQ(r2.code, 0) << r2.err;
        const EnvMap b = readEnvMap(back);
        const Diff d = compare(b, ref);
        std::printf("  %-10s %-10s %-14s relative error median %.4f p90 %.4f, energy ratio %.4f\n", c.to, c.layout,
                    c.file, d.median, d.p90, d.energy);
        EXPECT_LT(d.median, c.median);
        EXPECT_LT(d.p90, c.p90);
        EXPECT_NEAR(d.energy, 1.0, 0.01);
    }
}

// 8-bit outputs clip HDR values: compared with the reference clipped to [0, 1].
TEST(Cli, SampleThroughEightBitFilesMatchesTheClippedReference) {
    TempDir dir;
    makeReference(dir);
    EnvMap ref = readEnvMap(dir / "ref.exr");
    for (float& v : ref.storage().pixels()) v = std::clamp(v, 0.0f, 1.0f);
    for (const char* file : {"c.png", "l.jpg"}) {
        SCOPED_TRACE(file);
        const bool cube = std::string(file) == "c.png";
        const Result r1 = envmapRun("convert " + q(dir / "ref.exr") + " " + q(dir / file) + " --to " +
                                        (cube ? "cube --size 128" : "latlong --size 512") + " --json",
                                    dir);
        ASSERT_EQ(r1.code, 0) << r1.err;
        EXPECT_GT(nlohmann::json::parse(r1.out)["clipped_ldr"].get<long>(), 0);  // the sky exceeds 1
        ASSERT_EQ(envmapRun("convert " + q(dir / file) + " " + q(dir / "back.exr") +
                                " --to latlong --size 256 --grid cell --quiet",
                            dir).code, 0);
        const Diff d = compare(readEnvMap(dir / "back.exr"), ref);
        std::printf("  %-6s against the clipped reference: relative error median %.4f p90 %.4f\n", file, d.median, d.p90);
        EXPECT_LT(d.median, 0.05);  // measured 0.020 (png), 0.028 (jpg)
        EXPECT_LT(d.p90, 0.25);     // measured 0.11
    }
}

// Layouts only move texels: cube in one layout -> same size and grid in another, nearest
// filter, gives the same faces exactly.
TEST(Cli, LayoutChangesAreLossless) {
    TempDir dir;
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(dir / "a.exr") + " --to cube --size 64 --layout hcross --quiet",
                        dir).code, 0);
    const EnvMap a = readEnvMap(dir / "a.exr");
    for (const char* l : {"vcross", "hstrip", "vstrip", "separate"}) {
        const std::string out = dir / (std::string("b_") + l + (std::string(l) == "separate" ? "%" : "") + ".exr");
        const Result r = envmapRun("convert " + q(dir / "a.exr") + " " + q(out) + " --to cube --size 64 --filter nearest --layout " +
                                       l + " --quiet",
                                   dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const EnvMap b = readEnvMap(out);
        EXPECT_EQ(b.layout(), std::string(l) == "separate" ? Layout::Separate : *parseLayout(l));
        EXPECT_EQ(b.storage().pixels(), a.storage().pixels()) << l;
    }
}

TEST(Cli, InfoJsonReportsTheFileAndItsStatistics) {
    TempDir dir;
    const Result r = envmapRun("info --json " + q(kSample), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["format"], "latlong");
    EXPECT_EQ(j["layout"], "single");
    EXPECT_EQ(j["size"], 1024);
    EXPECT_EQ(j["face_width"], 1024);
    EXPECT_EQ(j["face_height"], 512);
    EXPECT_EQ(j["faces"], 1);
    EXPECT_EQ(j["channels"], 3);
    EXPECT_EQ(j["grid"], "cell");
    EXPECT_EQ(j["file_format"], "openexr");
    EXPECT_TRUE(j["exr_envmap"].is_null());  // absent: null, not ""
    EXPECT_EQ(j["nan"], 0);
    // Statistics against the pixels read here.
    const Image img = readImage(kSample);
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        double mn = 1e30, mx = -1e30, sum = 0;
        for (std::size_t i = 0; i < img.pixelCount(); ++i) {
            const double v = img.data()[i * 3 + std::size_t(c)];
            mn = std::min(mn, v);
            mx = std::max(mx, v);
            sum += v;
        }
        EXPECT_NEAR(j["stats"][names[c]]["min"].get<double>(), mn, 1e-6 * std::abs(mn) + 1e-9);
        EXPECT_NEAR(j["stats"][names[c]]["max"].get<double>(), mx, 1e-6 * mx);
        EXPECT_NEAR(j["stats"][names[c]]["mean"].get<double>(), sum / double(img.pixelCount()), 1e-9 * sum);
    }
    // An OpenEXR cube shows its envmap attribute and the node grid.
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(dir / "c.exr") + " --to cube --size 32 --quiet", dir).code, 0);
    const auto c = nlohmann::json::parse(envmapRun("info --json " + q(dir / "c.exr"), dir).out);
    EXPECT_EQ(c["format"], "cube");
    EXPECT_EQ(c["layout"], "exr");
    EXPECT_EQ(c["grid"], "node");
    EXPECT_EQ(c["exr_envmap"], "cube");
    EXPECT_EQ(c["faces"], 6);
}

TEST(Cli, ExitCodesAndUntouchedOutputs) {
    TempDir dir;
    const std::string out = dir / "keep.exr";
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(out) + " --to sphere --size 32 --quiet", dir).code, 0);
    const std::string before = readText(out);
    ASSERT_FALSE(before.empty());

    struct Case { std::string args; int code; const char* mentions; };
    std::ofstream(dir / "garbage.exr") << std::string(5000, 'x');
    std::ofstream(dir / "half.exr", std::ios::binary) << before.substr(0, before.size() / 2);
    const std::vector<Case> cases{
        {"convert " + q(kSample) + " " + q(out), 2, "--to"},                                   // missing --to
        {"convert " + q(kSample) + " " + q(out) + " --to cube --bogus", 2, "--bogus"},          // unknown option
        {"convert " + q(kSample) + " " + q(out) + " --to cube --layout sidebyside", 2, "sidebyside"},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --layout exr --grid cell", 2, "node"},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --colorspace nonsense", 2, "nonsense"},
        {"convert " + q(dir / "absent.exr") + " " + q(out) + " --to cube", 3, "absent.exr"},
        {"convert " + q(dir / "garbage.exr") + " " + q(out) + " --to cube", 3, "garbage.exr"},
        {"convert " + q(dir / "half.exr") + " " + q(out) + " --to cube", 3, "half.exr"},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --from cube", 3, "4N x 3N"},        // 2:1 is no cube
        {"info " + q(dir / "absent.exr"), 3, "absent.exr"},
        {"info", 2, "FILE"},
        {"convert " + q(kSample) + " " + q(dir / "no/such/folder/x.exr") + " --to cube --size 8", 4, "folder"},
    };
    for (const Case& c : cases) {
        const Result r = envmapRun(c.args, dir);
        EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(readText(out), before) << "output changed by: " << c.args;
    }
    for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// convert and info here; the other commands' own tests cover their --help.
TEST(Cli, HelpOnConvertAndInfo) {
    TempDir dir;
    for (const char* cmd : {"convert", "info"}) {
        const Result r = envmapRun(std::string(cmd) + " --help", dir);
        EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
        EXPECT_NE(r.out.find(std::string("envmap ") + cmd), std::string::npos) << r.out;
    }
    const Result top = envmapRun("--help", dir);
    EXPECT_EQ(top.code, 0);
    EXPECT_NE(top.out.find("exit codes"), std::string::npos);
}

TEST(Cli, ConvertJsonReportsEveryPhaseAsTheUserWaitsForIt) {
    TempDir dir;
    const Result r = envmapRun("convert " + q(kSample) + " " + q(dir / "c.exr") + " --to cube --size 64 --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto s = nlohmann::json::parse(r.out).at("seconds");
    double sum = 0;
    for (const char* k : {"startup", "read", "convert", "write"}) {
        ASSERT_TRUE(s.contains(k)) << s.dump();
        EXPECT_GE(s[k].get<double>(), 0.0) << k;
        sum += s[k].get<double>();
    }
    EXPECT_GT(s["read"].get<double>(), 0.0);  // a 1024 x 512 float EXR is not read in no time
    EXPECT_GT(s["write"].get<double>(), 0.0);
    EXPECT_NEAR(s["total"].get<double>(), sum, 1e-9);
    EXPECT_LT(s["startup"].get<double>(), 60.0);  // seconds since this process started, not since boot
}

TEST(Cli, JsonCarriesItsSchemaAndErrorsComeAsJsonToo) {
    TempDir dir;
    const Result ok = envmapRun("info --json " + q(kSample), dir);
    ASSERT_EQ(ok.code, 0) << ok.err;
    EXPECT_EQ(nlohmann::json::parse(ok.out).at("schema"), 2);
    const Result bad = envmapRun("convert " + q(dir / "missing.exr") + " " + q(dir / "o.exr") + " --to cube --json", dir);
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("error: "), std::string::npos) << bad.err;  // the text stays on stderr
    const auto j = nlohmann::json::parse(bad.out);
    EXPECT_EQ(j.at("schema"), 2);
    EXPECT_EQ(j.at("error").at("kind"), "input");
    EXPECT_EQ(j.at("error").at("exit_code"), 3);
    EXPECT_NE(j.at("error").at("message").get<std::string>().find("missing.exr"), std::string::npos);
    const Result usage = envmapRun("convert a.exr b.exr --to nowhere --json", dir);
    EXPECT_EQ(usage.code, 2);
    EXPECT_EQ(nlohmann::json::parse(usage.out).at("error").at("kind"), "usage");
    // Without --json nothing goes to stdout on an error.
    EXPECT_TRUE(envmapRun("convert a.exr b.exr --to nowhere", dir).out.empty());
}

// Every command takes --quiet (and -q); every --json object has "warnings", also those that
// --quiet kept off stderr, and null where a value is absent; options that would have no
// effect are refused.
TEST(Cli, QuietWarningsNullsAndOptionsWithoutEffect) {
    TempDir dir;
    for (const char* cmd : {"convert", "info", "analyze", "bake", "preview"})
        EXPECT_NE(envmapRun(std::string(cmd) + " --help", dir).out.find("--quiet"), std::string::npos) << cmd;
    // A half output of values beyond 65504 warns; --quiet keeps stderr clean, --json still has it.
    const std::string hot = dir / "hot.exr";
    {
        EnvMap m(Format::LatLong, 16, 3);
        for (float& v : m.storage().pixels()) v = 1e6f;
        writeEnvMap(m, hot);
    }
    const Result loud = envmapRun("convert " + q(hot) + " " + q(dir / "h.exr") + " --to cube --size 4 --half --json", dir);
    ASSERT_EQ(loud.code, 0) << loud.err;
    EXPECT_NE(loud.err.find("warning: "), std::string::npos);
    const Result quiet = envmapRun("convert " + q(hot) + " " + q(dir / "h.exr") + " --to cube --size 4 --half --json -q", dir);
    ASSERT_EQ(quiet.code, 0) << quiet.err;
    EXPECT_EQ(quiet.err, "");
    const auto w = nlohmann::json::parse(quiet.out).at("warnings");
    ASSERT_EQ(w.size(), 1u) << quiet.out;
    EXPECT_NE(w[0].get<std::string>().find("clamped to the half-float range"), std::string::npos);
    // No warning: an empty list, in every command's object (--from: the untagged sample's
    // format is otherwise a guess from its shape, which warns).
    for (const std::string& cmd : {"info " + q(kSample) + " --from latlong", std::string("analyze --format cube --size 8"),
                                   "convert " + q(kSample) + " " + q(dir / "c.exr") + " --to cube --size 8 --from latlong"}) {
        const Result r = envmapRun(cmd + " --json", dir);
        ASSERT_EQ(r.code, 0) << cmd << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j.at("warnings").is_array() && j.at("warnings").empty()) << cmd;
        EXPECT_EQ(j.at("schema"), 2);
    }
    // Options without effect in the combination given: usage errors naming the option.
    struct Case {
        std::string args, option;
    };
    for (const Case& c : std::vector<Case>{{"analyze --format cube --size 8 --plot " + q(dir / "p.png"), "--plot"},
                                           {"analyze --format cube --size 8 --budget 100", "--budget"},
                                           {"analyze --compare --budget 1000 --size 8", "--size"},
                                           {"analyze --format cube --size 8 --layout vcross", "--layout"},
                                           {"analyze --format cube --size 8 --in-grid node", "--in-grid"}}) {
        const Result r = envmapRun(c.args, dir);
        EXPECT_EQ(r.code, 2) << c.args;
        EXPECT_NE(r.err.find(c.option + " has no effect"), std::string::npos) << c.args << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "p.png"));
    // Short options other than -h and -q are unknown options, not file names.
    const Result x = envmapRun("convert -x " + q(kSample) + " " + q(dir / "x.exr") + " --to cube", dir);
    EXPECT_EQ(x.code, 2);
    EXPECT_NE(x.err.find("unknown option -x"), std::string::npos) << x.err;
}

// Every command that writes files says so in one form: each path on a line of its own (for
// convert, bake and preview nothing else; analyze prints its report besides).
TEST(Cli, EveryCommandPrintsWhatItWroteInOneForm) {
    TempDir dir;
    struct Case {
        std::string args;
        std::vector<std::string> files;
        bool only;
    };
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    for (const Case& c : std::vector<Case>{
             {"convert " + q(kSample) + " " + q(dir / "c.exr") + " --to cube --size 8", {dir / "c.exr"}, true},
             {"bake " + q(room) + " " + q(dir / "b.exr") + " --at 0,1,0 --size 4 --method embree", {dir / "b.exr"}, true},
             {"preview " + q(kSample) + " " + q(dir / "v.png") + " --size 16x16 --device cpu", {dir / "v.png"}, true},
             {"analyze --format cube --size 4 --maps " + q(dir / "m"),
              {dir / "m_solid_angle.exr", dir / "m_solid_angle.png", dir / "m_anisotropy.exr", dir / "m_anisotropy.png"},
              false},
             {"analyze --compare --budget 1000 --plot " + q(dir / "p.png"), {dir / "p.png"}, false}}) {
        const Result r = envmapRun(c.args, dir);
        ASSERT_EQ(r.code, 0) << c.args << r.err;
        std::vector<std::string> lines;
        std::istringstream in(r.out);
        for (std::string l; std::getline(in, l);) {
            EXPECT_NE(l.rfind("wrote ", 0), 0u) << c.args << ": " << l;
            lines.push_back(l);
        }
        for (const std::string& f : c.files)
            EXPECT_NE(std::find(lines.begin(), lines.end(), f), lines.end()) << c.args << ": no line " << f << "\n" << r.out;
        if (c.only) {
            EXPECT_EQ(lines.size(), c.files.size()) << c.args << "\n" << r.out;
        }
    }
}

// 8-bit outputs of HDR maps: clipping is counted and the warning names what avoids it;
// --tone reinhard|aces and --exposure (as preview applies them) keep the values in range, so
// nothing clips; on outputs that store HDR values the two options are usage errors.
TEST(Cli, ExposureAndToneForEightBitOutputs) {
    TempDir dir;
    const std::string hdr = dir / "hdr.exr";
    {
        EnvMap m(Format::LatLong, 64, 3);
        auto& px = m.storage().pixels();
        for (std::size_t i = 0; i < px.size(); ++i) px[i] = float(i % 97) / 12.0f;  // 0 .. 8
        writeEnvMap(m, hdr);
    }
    auto clipped = [&](const std::string& extra, Result* out = nullptr) {
        const Result r = envmapRun("convert " + q(hdr) + " " + q(dir / "o.png") + " --to cube --size 16 --json" + extra, dir);
        EXPECT_EQ(r.code, 0) << extra << r.err;
        if (out) *out = r;
        return nlohmann::json::parse(r.out).at("clipped_ldr").get<long>();
    };
    Result plain;
    EXPECT_GT(clipped("", &plain), 1000);
    EXPECT_NE(plain.err.find("--exposure or --tone"), std::string::npos) << plain.err;
    EXPECT_EQ(clipped(" --tone aces"), 0);
    EXPECT_EQ(clipped(" --tone reinhard"), 0);
    EXPECT_EQ(clipped(" --exposure -3"), 0);  // 8 / 2^3 = 1
    for (const char* opt : {" --tone aces", " --exposure 1"}) {
        const Result r = envmapRun("convert " + q(hdr) + " " + q(dir / "o.exr") + " --to cube --size 16" + opt, dir);
        EXPECT_EQ(r.code, 2) << opt;
        EXPECT_NE(r.err.find("has no effect"), std::string::npos) << r.err;
    }
}

TEST(Cli, HelpCommandEqualsTheCommandsOwnHelp) {
    TempDir dir;
    for (const char* cmd : {"convert", "info", "analyze", "bake", "preview"}) {
        const Result a = envmapRun(std::string("help ") + cmd, dir), b = envmapRun(std::string(cmd) + " --help", dir);
        EXPECT_EQ(a.code, 0) << cmd;
        EXPECT_EQ(a.out, b.out) << cmd;
    }
    EXPECT_EQ(envmapRun("help nosuch", dir).code, 2);
}

TEST(Cli, ExrPixelTypeFollowsTheInputUnlessAsked) {
    TempDir dir;
    const auto p = [&](const char* name) { return q(dir / name); };
    auto channelType = [&](const std::string& name) {
        const Result h = test::runProgram("exrheader", q(dir / name), dir);
        if (h.out.find("16-bit floating-point") != std::string::npos) return std::string("half");
        if (h.out.find("32-bit floating-point") != std::string::npos) return std::string("float");
        return "? " + h.out;
    };
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + p("half.exr") + " --to latlong --size 64 --half", dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + p("float.exr") + " --to latlong --size 64", dir).code, 0);
    EXPECT_EQ(channelType("half.exr"), "half");
    EXPECT_EQ(channelType("float.exr"), "float");
    // half in, half out; float in, float out; --pixel-type (or --half) decides otherwise.
    ASSERT_EQ(envmapRun("convert " + p("half.exr") + " " + p("a.exr") + " --to cube --size 8", dir).code, 0);
    EXPECT_EQ(channelType("a.exr"), "half");
    ASSERT_EQ(envmapRun("convert " + p("float.exr") + " " + p("b.exr") + " --to cube --size 8", dir).code, 0);
    EXPECT_EQ(channelType("b.exr"), "float");
    ASSERT_EQ(envmapRun("convert " + p("half.exr") + " " + p("c.exr") + " --to cube --size 8 --pixel-type float", dir).code, 0);
    EXPECT_EQ(channelType("c.exr"), "float");
    ASSERT_EQ(envmapRun("convert " + p("float.exr") + " " + p("d.exr") + " --to cube --size 8 --pixel-type half", dir).code, 0);
    EXPECT_EQ(channelType("d.exr"), "half");
    // --json names the type it wrote.
    const Result j = envmapRun("convert " + p("half.exr") + " " + p("e.exr") + " --to cube --size 8 --json", dir);
    ASSERT_EQ(j.code, 0) << j.err;
    EXPECT_NE(j.out.find("\"pixel_type\": \"half\""), std::string::npos) << j.out;
    EXPECT_EQ(envmapRun("convert " + p("half.exr") + " " + p("x.exr") + " --to cube --pixel-type int", dir).code, 2);
    EXPECT_EQ(envmapRun("convert " + p("half.exr") + " " + p("x.exr") + " --to cube --pixel-type float --half", dir).code, 2);
    EXPECT_EQ(envmapRun("convert " + p("half.exr") + " " + p("x.png") + " --to cube --pixel-type half", dir).code, 2);
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

TEST(Cli, ExrCompressionLevels) {
    TempDir dir;
    auto write = [&](const std::string& c, const std::string& name) {
        return envmapRun("convert " + q(kSample) + " " + q(dir / name) + " --to cube --size 64 --compression " + c, dir);
    };
    ASSERT_EQ(write("zip:1", "z1.exr").code, 0);
    ASSERT_EQ(write("zip:9", "z9.exr").code, 0);
    ASSERT_EQ(write("zips:0", "z0.exr").code, 0);
    // zlib's levels are lossless: the same pixels, and level 9 is no larger than level 1.
    const EnvMap z1 = readEnvMap(dir / "z1.exr"), z9 = readEnvMap(dir / "z9.exr"), z0 = readEnvMap(dir / "z0.exr");
    EXPECT_EQ(z1.storage().pixels(), z9.storage().pixels());
    EXPECT_EQ(z1.storage().pixels(), z0.storage().pixels());
    EXPECT_LE(fs::file_size(dir / "z9.exr"), fs::file_size(dir / "z1.exr"));
    EXPECT_LT(fs::file_size(dir / "z1.exr"), fs::file_size(dir / "z0.exr"));  // level 0 stores
    // DWAA's level trades size for error: a higher level is smaller and further from the float data.
    ASSERT_EQ(write("dwaa:5", "d5.exr").code, 0);
    ASSERT_EQ(write("dwaa:500", "d500.exr").code, 0);
    EXPECT_LT(fs::file_size(dir / "d500.exr"), fs::file_size(dir / "d5.exr"));
    auto rmsToZip = [&](const std::string& name) {
        const EnvMap m = readEnvMap(dir / name);
        double s = 0;
        for (std::size_t i = 0; i < m.storage().pixels().size(); ++i) {
            const double d = m.storage().pixels()[i] - z1.storage().pixels()[i];
            s += d * d;
        }
        return std::sqrt(s / double(m.storage().pixels().size()));
    };
    EXPECT_LT(rmsToZip("d5.exr"), rmsToZip("d500.exr"));
    for (const char* bad : {"piz:3", "zip:10", "zip:2.5", "zip:x", "zip:", "dwaa:0", "rle:1"}) {
        const Result r = write(bad, "bad.exr");
        EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir / "bad.exr")) << bad;
    }
}

TEST(Cli, ExrCompressionIsTheUsersChoiceAndLosslessOnesAgree) {
    TempDir dir;
    auto write = [&](const std::string& c, const std::string& name) {
        return envmapRun("convert " + q(kSample) + " " + q(dir / name) + " --to cube --size 32 --compression " + c, dir);
    };
    ASSERT_EQ(write("zip", "zip.exr").code, 0);
    const EnvMap ref = readEnvMap(dir / "zip.exr");
    for (const char* c : {"none", "rle", "zips", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
        const std::string name = std::string(c) + ".exr";
        const Result r = write(c, name);
        ASSERT_EQ(r.code, 0) << c << ": " << r.err;
        // The header names the method (exrheader prints e.g. "compression (type compression): piz").
        const Result h = test::runProgram("exrheader", q(dir / name), dir);
        const std::string upper = [&] { std::string u = c; for (char& ch : u) ch = char(std::toupper(ch)); return u; }();
        EXPECT_TRUE(h.out.find(std::string(c)) != std::string::npos || h.out.find(upper) != std::string::npos) << c << h.out;
        const EnvMap m = readEnvMap(dir / name);
        ASSERT_EQ(m.storage().pixels().size(), ref.storage().pixels().size());
        const bool lossless = std::string(c) == "none" || std::string(c) == "rle" || std::string(c) == "zips" ||
                              std::string(c) == "piz";
        if (lossless) {
            EXPECT_EQ(m.storage().pixels(), ref.storage().pixels()) << c;
        }
    }
    const Result bad = write("lzma", "x.exr");
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("none, rle, zips, zip"), std::string::npos) << bad.err;  // lists the valid names
    EXPECT_EQ(envmapRun("convert " + q(kSample) + " " + q(dir / "x.png") + " --to cube --size 8 --compression piz", dir).code, 2);
}

// --mirror and reflection matrices: --mirror x is the matrix diag(-1, 1, 1); on a cube
// (nearest, the same size) mirroring x swaps the +X and -X faces with each face mirrored
// left-right, texel for texel; mirroring twice gives the file back bit for bit; bad axes and
// non-orthonormal matrices are usage errors.
TEST(Cli, MirrorAndReflectionMatricesAreExact) {
    TempDir dir;
    const std::string base = " --to cube --size 16 --filter nearest --layout hstrip --quiet";
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(dir / "c.exr") + base, dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(dir / "c.exr") + " " + q(dir / "m.exr") + base + " --mirror x", dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(dir / "c.exr") + " " + q(dir / "mm.exr") + base + " --matrix -1,0,0,0,1,0,0,0,1", dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(dir / "m.exr") + " " + q(dir / "back.exr") + base + " --mirror X", dir).code, 0);
    const EnvMap c = readEnvMap(dir / "c.exr"), m = readEnvMap(dir / "m.exr"), mm = readEnvMap(dir / "mm.exr"),
                 back = readEnvMap(dir / "back.exr");
    EXPECT_EQ(m.storage().pixels(), mm.storage().pixels());
    EXPECT_EQ(back.storage().pixels(), c.storage().pixels());
    const int n = 16, swapped[6] = {1, 0, 2, 3, 4, 5};
    long mismatches = 0;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                // +-X swap places, and every face is mirrored left-right: u runs along +-X on
                // +-Y and +-Z, and along -+Z on +-X, which the swap turns round.
                const int g = swapped[f];
                const float* got = m.face(f).at(x, y);
                const float* want = c.face(g).at(n - 1 - x, y);
                for (int k = 0; k < 3; ++k) mismatches += got[k] != want[k];
            }
    EXPECT_EQ(mismatches, 0);
    for (const char* bad : {"--mirror w", "--mirror xx", "--mirror ''", "--matrix 1,0,0,0,2,0,0,0,1"}) {
        const Result r = envmapRun("convert " + q(dir / "c.exr") + " " + q(dir / "bad.exr") + base + " " + bad, dir);
        EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir / "bad.exr")) << bad;
    }
}

// --outside alpha: a sphere map PNG with an alpha channel of each texel's coverage of the disk
// (0 in the corners, 1 at the centre, between on the rim), refused where there is no outside.
TEST(Cli, OutsideAlphaGivesDiskOutputsTheirCoverage) {
    TempDir dir;
    const std::string png = dir / "ball.png", exr = dir / "ball.exr";
    const Result r = envmapRun("convert " + q(kSample) + " " + q(png) + " --from latlong --to sphere --size 64 --outside alpha "
                               "--filter area --tone aces",
                               dir);
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(exr) + " --from latlong --to sphere --size 64 --outside alpha", dir).code, 0);
    for (const std::string& out : {png, exr}) {
        const Image img = readImage(out);
        ASSERT_EQ(img.channels(), 4) << out;
        EXPECT_EQ(img.at(0, 0)[3], 0.0f);
        EXPECT_EQ(img.at(0, 0)[0], 0.0f);
        EXPECT_EQ(img.at(32, 32)[3], 1.0f);
        int rim = 0;
        for (int x = 0; x < 64; ++x) rim += img.at(x, 32)[3] > 0 && img.at(x, 32)[3] < 1;
        EXPECT_GE(rim, 2) << out;  // the two ends of the middle row
    }
    const Result cube = envmapRun("convert " + q(kSample) + " " + q(dir / "c.exr") + " --from latlong --to cube --outside alpha", dir);
    EXPECT_EQ(cube.code, 2);
    EXPECT_NE(cube.err.find("no outside"), std::string::npos) << cube.err;
}

// --mips on an OpenEXR output: a tiled mip-mapped file on the cell grid (chosen when --grid is
// not given), its level count in --json; the node grid is refused.
TEST(Cli, MipsOnAnExrOutputWriteATiledMipMappedFile) {
    TempDir dir;
    const std::string out = dir / "m.exr";
    const Result r = envmapRun("convert " + q(kSample) + " " + q(out) + " --from latlong --to latlong --size 64 --mips --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["output"]["grid"], "cell");
    EXPECT_EQ(j["output"]["mip_levels"], 7);  // 64x32 .. 1x1
    const Result info = envmapRun("info " + q(out) + " --json", dir);
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["grid"], "cell");
    const Result node = envmapRun("convert " + q(kSample) + " " + q(dir / "n.exr") + " --from latlong --to latlong --size 64 --mips --grid node", dir);
    EXPECT_EQ(node.code, 2);
    EXPECT_NE(node.err.find("cell grid"), std::string::npos) << node.err;
}

// --exposure and --tone are one thing in convert and bake: a bake written to PNG with them is
// the same bake written to EXR, then converted to PNG with them (a copy: same format, size and
// grid); on an HDR output they are usage errors, before anything is baked.
TEST(Cli, BakeAppliesExposureAndToneAsConvertDoes) {
    TempDir dir;
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    const std::string tone = " --exposure -1.5 --tone aces";
    ASSERT_EQ(envmapRun("bake " + q(room) + " " + q(dir / "b.png") + " --at 0,1,0 --size 8 --method embree" + tone, dir).code, 0);
    ASSERT_EQ(envmapRun("bake " + q(room) + " " + q(dir / "b.exr") + " --at 0,1,0 --size 8 --method embree --grid cell", dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(dir / "b.exr") + " " + q(dir / "c.png") + " --to cube --size 8" + tone, dir).code, 0);
    const Image baked = readImage(dir / "b.png"), converted = readImage(dir / "c.png");
    ASSERT_EQ(baked.width(), converted.width());
    EXPECT_EQ(baked.pixels(), converted.pixels());
    const Image plain = [&] {
        EXPECT_EQ(envmapRun("bake " + q(room) + " " + q(dir / "p.png") + " --at 0,1,0 --size 8 --method embree", dir).code, 0);
        return readImage(dir / "p.png");
    }();
    EXPECT_NE(plain.pixels(), baked.pixels());  // the options did something
    const Result hdr = envmapRun("bake " + q(room) + " " + q(dir / "h.exr") + " --at 0,1,0 --size 8 --method embree" + tone, dir);
    EXPECT_EQ(hdr.code, 2);
    EXPECT_NE(hdr.err.find("--exposure"), std::string::npos) << hdr.err;
}
