// Robustness of the `envmap` tool: a conversion killed (SIGKILL) while it writes
// leaves the earlier output byte-identical; bad inputs and options give one error line that
// names the file, the problem and what was expected, with the documented exit code and
// never a stack trace, an internal error or an uncaught exception; --half and --nan report
// their counts.
#include "support/cli_run.h"

#include <envmap/io.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

using namespace envmap;
namespace fs = std::filesystem;

namespace {

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

using test::q;
using test::readText;
using test::Result;
using test::TempDir;
constexpr auto run = test::runEnvmap;

std::vector<std::string> tempsIn(const fs::path& dir) {
    std::vector<std::string> t;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp") != std::string::npos) t.push_back(e.path().filename().string());
    return t;
}

}  // namespace

// The output is written to a hidden temporary in the same folder (".NAME.tmpPID-N.ext") and
// renamed over NAME only when complete. A SIGKILL cannot be caught: the partial temporary
// stays, under its hidden .tmp name that no reader takes for the output; NAME keeps its old
// bytes. A later write of NAME removes the leftover once its process is gone and it is 10
// minutes old (a live writer on a shared file system is never touched), and says so.
TEST(Atomic, ConversionKilledMidWriteLeavesTheExistingOutputIntact) {
    TempDir dir;
    const std::string out = dir / "out.exr";
    ASSERT_EQ(run("convert " + q(kSample) + " " + q(out) + " --to cube --size 16 --quiet", dir).code, 0);
    const std::string before = readText(out);
    ASSERT_FALSE(before.empty());

    // A large output (lat-long 4096: 25 Mi floats, zip-compressed EXR) so that writing takes
    // long enough to be caught in the act.
    const std::vector<std::string> args{ENVMAP_CLI, "convert", kSample, out, "--to", "latlong",
                                        "--size", "4096", "--quiet", "--threads", "2"};
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, ENVMAP_CLI, nullptr, nullptr, argv.data(), environ), 0);

    bool caught = false, exited = false;
    int status = 0;
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < std::chrono::seconds(300)) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
            exited = true;
            break;
        }
        const auto t = tempsIn(dir.path());
        if (!t.empty() && fs::file_size(dir.path() / t.front()) > 0) {
            kill(pid, SIGKILL);
            caught = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!exited) {
        ASSERT_EQ(waitpid(pid, &status, 0), pid);
    }
    ASSERT_TRUE(caught) << "the conversion finished before its temporary file was seen (exit "
                        << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ")";
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    EXPECT_EQ(readText(out), before) << "the earlier output changed";
    EXPECT_EQ(readEnvMap(out).format(), Format::Cube);
    // What is left: the partial temporary, hidden, never under the output's name.
    const auto left = tempsIn(dir.path());
    ASSERT_EQ(left.size(), 1u);
    EXPECT_EQ(left[0][0], '.') << left[0];
    EXPECT_EQ(left[0].rfind(".out.exr.tmp", 0), 0u) << left[0];
    std::cout << "[ atomic ] killed mid-write; left behind: " << left[0] << " ("
              << fs::file_size(dir.path() / left[0]) << " bytes), " << fs::path(out).filename().string()
              << " unchanged\n";
    // A later run to the same output still succeeds and replaces it. The leftover is fresh:
    // it stays (its writer might be alive elsewhere).
    ASSERT_EQ(run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 64 --quiet", dir).code, 0);
    EXPECT_EQ(readEnvMap(out).format(), Format::LatLong);
    ASSERT_EQ(tempsIn(dir.path()), left);
    // Once 10 minutes old, the next write of out.exr removes it and warns; a leftover of
    // another output and one whose process is alive (ours) stay.
    const fs::path stale = dir.path() / left[0];
    const fs::path otherOutput = dir.path() / (".other.exr.tmp" + std::to_string(pid) + "-0.exr");
    const fs::path alive = dir.path() / (".out.exr.tmp" + std::to_string(getpid()) + "-0.exr");
    std::ofstream(otherOutput.string()) << "x";
    std::ofstream(alive.string()) << "x";
    for (const fs::path& p : {stale, otherOutput, alive})
        fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(1));
    const Result r = run("convert " + q(kSample) + " " + q(out) + " --to cube --size 8", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(otherOutput));
    EXPECT_TRUE(fs::exists(alive));
    EXPECT_NE(r.err.find("removed " + stale.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("killed"), std::string::npos) << r.err;
}

namespace {

// One error line: "envmap CMD: error: ..." naming what it must, without internals.
void expectCleanError(const Result& r, int code, const std::vector<std::string>& mentions, const std::string& what) {
    EXPECT_EQ(r.code, code) << what << "\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << what << "\n" << r.err;
    for (const char* bad : {"terminate called", "what():", "Assertion", "Aborted", "#0 ", "Segmentation", "std::", "basic_string"})
        EXPECT_EQ(r.err.find(bad), std::string::npos) << what << ": '" << bad << "' in\n" << r.err;
    EXPECT_NE(r.err.find(": error: "), std::string::npos) << what << "\n" << r.err;
    // One line of ours. libpng prints its own "libpng error: ..." line to stderr before
    // OpenImageIO reports the failure (not ours to silence): tolerated, nothing else is.
    int ours = 0;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("envmap ", 0) == 0 && line.find(": error: ") != std::string::npos) ++ours;
        else EXPECT_EQ(line.rfind("libpng ", 0), 0u) << what << ": unexpected line '" << line << "'";
    }
    EXPECT_EQ(ours, 1) << what << ": expected one error line\n" << r.err;
    for (const std::string& m : mentions) EXPECT_NE(r.err.find(m), std::string::npos) << what << ": no '" << m << "' in\n" << r.err;
}

}  // namespace

TEST(Errors, BadInputsNameTheFileTheProblemAndWhatWasExpected) {
    TempDir dir;
    const std::string out = dir / "o.exr";
    std::ofstream(dir / "empty.exr").close();
    fs::create_directories(dir / "folder.exr");
    writeImage(Image(5, 3, 3, 0.5f), dir / "odd.png");
    {
        writeImage(Image(64, 32, 3, 0.5f), dir / "good.png");
        const std::string png = readText(dir / "good.png");
        std::ofstream(dir / "cut.png", std::ios::binary) << png.substr(0, png.size() / 2);
    }
    std::ofstream(dir / "text.hdr") << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999999 +X 99999999\n";
    std::ofstream(dir / "broken.gltf") << "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [";
    std::ofstream(dir / "badindex.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    struct Case {
        std::string args;
        int code;
        std::vector<std::string> mentions;
    };
    const std::vector<Case> cases{
        {"convert " + q(dir / "empty.exr") + " " + q(out) + " --to cube", 3, {"empty.exr", "empty"}},
        {"convert " + q(dir / "folder.exr") + " " + q(out) + " --to cube", 3, {"folder.exr", "directory"}},
        {"convert " + q(dir / "odd.png") + " " + q(out) + " --to cube", 3, {"odd.png", "5x3", "not an environment map", "2N x N", "4N x 3N"}},
        {"convert " + q(dir / "odd.png") + " " + q(out) + " --to cube --from cube", 3, {"odd.png", "5x3", "4N x 3N"}},
        {"convert " + q(dir / "cut.png") + " " + q(out) + " --to cube", 3, {"cut.png"}},
        {"convert " + q(dir / "text.hdr") + " " + q(out) + " --to cube", 3, {"text.hdr"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --size abc", 2, {"--size", "integer", "abc"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --size 99999999999", 2, {"--size", "99999999999"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --size 2000000000", 2, {"2000000000", "too large"}},
        {"convert " + q(kSample) + " " + q(out) + " --to latlong --size 3", 2, {"3", "even"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --filter sharp", 2, {"sharp", "expected", "bilinear"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --nan ignore", 2, {"ignore", "expected"}},
        {"convert " + q(kSample) + " " + q(out) + " --to sphere --outside wrap", 2, {"wrap", "expected"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cubemap3", 2, {"cubemap3", "expected"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --rotate 1,2", 2, {"--rotate"}},
        {"convert " + q(kSample) + " " + q(dir / "x.notaformat") + " --to cube --size 4", 4, {"x.notaformat", "expected"}},
        {"info " + q(dir / "folder.exr"), 3, {"folder.exr", "directory"}},
        {"bake " + q(dir / "broken.gltf") + " " + q(out) + " --at 0,0,0 --size 4", 3, {"broken.gltf"}},
        {"bake " + q(dir / "badindex.obj") + " " + q(out) + " --at 0,0,0 --size 4", 3, {"badindex.obj", "out of bounds", "line 3"}},
        {"bake " + q(dir / "absent.obj") + " " + q(out) + " --at 0,0,0 --size 4", 3, {"absent.obj"}},
    };
    for (const Case& c : cases) expectCleanError(run(c.args, dir), c.code, c.mentions, c.args);
    EXPECT_FALSE(fs::exists(out)) << "a failing run wrote its output";
    EXPECT_TRUE(tempsIn(dir.path()).empty());
}

// --half clamps to the half range and the warning counts the clamped values exactly;
// --nan error names the count; the default repair reports it.
TEST(Errors, HalfClampAndNanPolicyReportTheirCounts) {
    TempDir dir;
    EnvMap m(Format::LatLong, 16, 3);
    for (float& v : m.storage().pixels()) v = 1.0f;
    float* p = m.storage().data();
    p[0] = 1e5f;     // clamped
    p[4] = -7e4f;    // clamped
    p[8] = 65504.f;  // the largest half: kept
    p[20] = 1e30f;   // clamped
    writeEnvMap(m, dir / "in.exr");
    // Same format, size and grid with the nearest filter: every output texel is its source texel.
    const std::string common = " --to latlong --size 16 --grid cell --filter nearest";
    Result r = run("convert " + q(dir / "in.exr") + " " + q(dir / "h.exr") + common + " --half --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"clamped_half\": 3"), std::string::npos) << r.out;
    r = run("convert " + q(dir / "in.exr") + " " + q(dir / "h.exr") + common + " --half", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: 3 values were clamped to the half-float range"), std::string::npos) << r.err;
    const EnvMap h = readEnvMap(dir / "h.exr");
    EXPECT_EQ(h.storage().data()[0], 65504.f);
    EXPECT_EQ(h.storage().data()[4], -65504.f);
    EXPECT_EQ(h.storage().data()[20], 65504.f);

    p[1] = std::numeric_limits<float>::quiet_NaN();
    p[2] = INFINITY;
    writeEnvMap(m, dir / "nan.exr");
    r = run("convert " + q(dir / "nan.exr") + " " + q(dir / "n.exr") + common + " --nan error", dir);
    expectCleanError(r, 6, {"2 NaN/Inf", "--nan"}, "--nan error");
    r = run("convert " + q(dir / "nan.exr") + " " + q(dir / "n.exr") + common, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: 2 NaN/Inf values in"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("set to 0"), std::string::npos) << r.err;
    const EnvMap n = readEnvMap(dir / "n.exr");
    EXPECT_EQ(n.storage().data()[1], 0.0f);
    EXPECT_EQ(n.storage().data()[2], 0.0f);
}
