// envmap ibl: the files and the --json report of a run, and the usage errors that refuse a
// request before the input is read.
#include "support/analytic_env.h"
#include "support/cli_run.h"

#include <envmap/convert.h>
#include <envmap/gpu.h>
#include <envmap/io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace envmap;
using test::q;
using test::TempDir;

namespace {

std::string smallInput(const TempDir& dir) { return test::writeSmallLobeInput(dir / "in.exr"); }

}  // namespace

TEST(CliIbl, WritesEveryOutputAndReportsEachLevel) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.ktx2") + " --irradiance " + q(dir / "i.exr") +
                                       " --dfg " + q(dir / "d.exr") + " --sh --size 16 --levels 3 --error --dfg-size 8 "
                                       "--dfg-samples 64 --irradiance-size 8 --irradiance-source 16 --json",
                                   dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(std::filesystem::exists(dir / "s.ktx2"));
    const auto& levels = j["specular"]["levels"];
    ASSERT_EQ(levels.size(), 3u);
    EXPECT_EQ(levels[1]["size"], 8);
    EXPECT_DOUBLE_EQ(levels[1]["roughness"].get<double>(), 0.5);
    EXPECT_EQ(levels[0]["rmse_fast_vs_exact"].get<double>(), 0.0);  // both resample the mirror level
    for (int l = 1; l < 3; ++l) {
        EXPECT_GT(levels[l]["rmse_fast_vs_exact"].get<double>(), 0.0) << l;
        EXPECT_LT(levels[l]["rmse_fast_vs_exact"].get<double>(), 0.05) << l;
        EXPECT_TRUE(levels[l]["dropped_energy"].is_null()) << l;  // the written chain is the fast one
    }
    ASSERT_EQ(j["sh"]["coefficients"].size(), 9u);
    EXPECT_EQ(j["sh"]["coefficients"][0].size(), 3u);
    EXPECT_NE(j["sh"]["basis"].get<std::string>().find("Ramamoorthi"), std::string::npos);
    const EnvMap irr = readEnvMap(dir / "i.exr");
    EXPECT_EQ(irr.format(), Format::Cube);
    EXPECT_EQ(irr.faceWidth(), 8);
    const Image lut = readImage(dir / "d.exr");
    EXPECT_EQ(lut.width(), 8);
}

TEST(CliIbl, ExactChainReportsItsDroppedEnergy) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.dds") + " --size 8 --levels 3 --exact --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["specular"]["method"], "exact");
    EXPECT_GT(j["specular"]["levels"][1]["dropped_energy"].get<double>(), 0.0);
    EXPECT_LE(j["specular"]["levels"][1]["dropped_energy"].get<double>(), 1.001e-3);
}

TEST(CliIbl, UsageErrorsBeforeReading) {
    TempDir dir;
    const std::string missing = dir / "missing.exr";
    // Each is refused with exit 2 although the input does not exist (it is never read).
    // (arguments, what the message names)
    const std::vector<std::pair<std::string, std::string>> requests{
        {"", "writes nothing"},
        {" --specular " + q(dir / "s.png"), ".exr, .ktx2 or .dds"},
        {" --specular " + q(dir / "s.ktx2") + " --size 24", "power of two"},
        {" --sh --samples 8", "--samples"},
        {" --sh --sh-window box", "SH window"},
        {" --specular " + q(dir / "s.ktx2") + " --exact --device gpu", "--exact runs on the CPU only"},
        {" --specular " + q(dir / "s.ktx2") + " --device tpu", "device"},
        {" --sh --device gpu", "--device"}};
    for (const auto& [args, what] : requests) {
        const auto r = test::runEnvmap("ibl " + q(missing) + args, dir);
        EXPECT_EQ(r.code, 2) << args << ": " << r.err;
        EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
    }
}

TEST(CliIbl, DeviceGpuRunsTheFastChainOnTheGpu) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    TempDir dir;
    const std::string in = smallInput(dir);
    nlohmann::json run[2];
    for (int k = 0; k < 2; ++k) {
        const std::string device = k == 0 ? "cpu" : "gpu";
        const auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / (device + ".ktx2")) +
                                           " --size 16 --levels 3 --error --json --device " + device, dir);
        ASSERT_EQ(r.code, 0) << r.err;
        run[k] = nlohmann::json::parse(r.out);
        EXPECT_TRUE(std::filesystem::exists(dir / (device + ".ktx2")));
    }
    const auto& cpu = run[0]["specular"];
    const auto& gpu = run[1]["specular"];
    EXPECT_EQ(cpu["device"], "cpu");
    EXPECT_FALSE(cpu.contains("gpu"));
    EXPECT_EQ(gpu["device"], "gpu");
    EXPECT_EQ(gpu["gpu"]["renderer"], gpuInfo().glRenderer);
    EXPECT_EQ(gpu["timings"]["passes"], 12);  // 6 faces of each level of roughness > 0
    ASSERT_EQ(gpu["levels"].size(), 3u);
    EXPECT_EQ(gpu["levels"][0]["device"], "cpu");  // the mirror level: the source resampled on the CPU
    for (int l = 0; l < 3; ++l) {
        EXPECT_EQ(cpu["levels"][l]["device"], "cpu") << l;
        if (l > 0) {
            EXPECT_EQ(gpu["levels"][l]["device"], "gpu") << l;
        }
        EXPECT_EQ(gpu["levels"][l]["samples"], cpu["levels"][l]["samples"]) << l;
        // The same chain to float rounding (tests/unit/test_ibl_gpu.cpp: 1e-6 relative RMSE),
        // so the same error against the exact chain.
        const double ec = cpu["levels"][l]["rmse_fast_vs_exact"].get<double>();
        const double eg = gpu["levels"][l]["rmse_fast_vs_exact"].get<double>();
        EXPECT_NEAR(eg, ec, 1e-4) << l;
    }
}

TEST(CliIbl, CpuRunLoadsNoGlDriverAndGpuRunDoes) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    TempDir dir;
    const std::string in = smallInput(dir);
    // The dynamic loader's own log (glibc's LD_DEBUG=libs, into LD_DEBUG_OUTPUT.PID) of every
    // library initialised, dlopen'ed ones included, for the shell and envmap of each run.
    auto loaded = [&](const std::string& name, const std::string& args) {
        const std::string prefix = name + "-ld";
        EXPECT_EQ(setenv("LD_DEBUG", "libs", 1), 0);
        EXPECT_EQ(setenv("LD_DEBUG_OUTPUT", (dir / prefix).c_str(), 1), 0);
        const auto r = test::runEnvmap(args, dir);
        unsetenv("LD_DEBUG");
        unsetenv("LD_DEBUG_OUTPUT");
        EXPECT_EQ(r.code, 0) << r.err;
        std::string log;
        for (const auto& e : std::filesystem::directory_iterator(dir.path()))
            if (e.path().filename().string().rfind(prefix + ".", 0) == 0) log += test::readText(e.path().string());
        return log;
    };
    const std::string cpu = loaded("cpu", "ibl " + q(in) + " --specular " + q(dir / "c.ktx2") + " --size 16 --levels 3 --quiet");
    const std::string gpu = loaded("gpu", "ibl " + q(in) + " --specular " + q(dir / "g.ktx2") + " --size 16 --levels 3 --quiet "
                                          "--device gpu");
    EXPECT_NE(cpu.find("libc.so"), std::string::npos) << "no loader log";
    EXPECT_EQ(cpu.find("libEGL.so"), std::string::npos) << "envmap ibl without --device gpu loaded libEGL";
    EXPECT_NE(gpu.find("libEGL.so"), std::string::npos) << "the log does not show libEGL for --device gpu";
}

TEST(CliIbl, DeviceGpuWithoutAContextIsUnsupported) {
    TempDir dir;
    const std::string in = smallInput(dir);
    // glvnd's libEGL with no vendor library: no EGL display can be made (exit 5, kUnsupported,
    // before the input is read); --device auto falls back to the CPU with a warning.
    ASSERT_EQ(setenv("__EGL_VENDOR_LIBRARY_FILENAMES", (dir / "none.json").c_str(), 1), 0);
    const auto gpu = test::runEnvmap("ibl " + q(dir / "missing.exr") + " --specular " + q(dir / "g.ktx2") + " --device gpu", dir);
    const auto autoRun = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "a.ktx2") + " --size 8 --levels 2 "
                                         "--device auto --json", dir);
    unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES");
    EXPECT_EQ(gpu.code, 5) << gpu.err;
    EXPECT_NE(gpu.err.find("--device gpu: no GPU context"), std::string::npos) << gpu.err;
    ASSERT_EQ(autoRun.code, 0) << autoRun.err;
    EXPECT_EQ(nlohmann::json::parse(autoRun.out)["specular"]["device"], "cpu");
    EXPECT_NE(autoRun.err.find("--device auto: the specular chain runs on the CPU"), std::string::npos) << autoRun.err;
}

TEST(CliIbl, BatchJobFindsItsOutputsAndSkipsThemWhenDone) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string manifest = dir / "m.jsonl", log = dir / "log.jsonl";
    const nlohmann::json job = {{"id", "light"},
                                {"args", {"ibl", in, "--specular", dir / "s.ktx2", "--dfg", dir / "d.exr", "--size", "8",
                                          "--levels", "2", "--dfg-size", "4", "--dfg-samples", "16"}}};
    {
        std::ofstream(manifest) << job.dump() << "\n";
    }
    const auto first = test::runEnvmap("batch " + q(manifest) + " --log " + q(log), dir);
    ASSERT_EQ(first.code, 0) << first.err;
    const auto line = [&](std::size_t i) {
        std::istringstream s(test::readText(log));
        std::string l;
        for (std::size_t k = 0; k <= i; ++k) std::getline(s, l);
        return nlohmann::json::parse(l);
    };
    EXPECT_EQ(line(0)["status"], "ok");
    EXPECT_EQ(line(0)["outputs"].size(), 2u);  // the specular chain and the DFG table
    const auto again = test::runEnvmap("batch " + q(manifest) + " --log " + q(log), dir);
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_EQ(line(1)["status"], "skipped");
}

TEST(CliIbl, ShInCmgensConventionMatchesCmgen) {
    if (std::system("command -v cmgen > /dev/null 2>&1") != 0) GTEST_SKIP() << "cmgen (libfilament-tools) not on PATH";
    TempDir dir;
    // Every one of the nine functions with its own weight, so that each sign is seen.
    EnvMap m(Format::LatLong, 512, 3, Grid::Node);
    for (int y = 0; y < m.faceHeight(); ++y)
        for (int x = 0; x < m.faceWidth(); ++x) {
            const Vec3d d = faceToDirection(Format::LatLong, 0, gridCentre<double>(Grid::Node, x, m.faceWidth()),
                                            gridCentre<double>(Grid::Node, y, m.faceHeight()));
            const double v = 2 + 0.3 * d.x + 0.5 * d.y + 0.7 * d.z + 0.2 * d.x * d.y + 0.25 * d.y * d.z +
                             0.15 * (3 * d.z * d.z - 1) + 0.35 * d.x * d.z + 0.45 * (d.x * d.x - d.y * d.y);
            std::fill_n(m.face(0).at(x, y), 3, float(v));
        }
    const std::string in = dir / "poly.exr";  // OpenEXR's lat-long (node grid, ZIP): what cmgen reads
    writeEnvMap(m, in);
    const auto r = test::runEnvmap("ibl " + q(in) + " --sh --sh-convention cmgen --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto ours = nlohmann::json::parse(r.out)["sh"]["coefficients"];
    const std::string txt = dir / "sh.txt";
    ASSERT_EQ(std::system(("cmgen -q --sh=3 --sh-window=no --sh-output=" + q(txt) + " " + q(in) + " > /dev/null 2>&1").c_str()), 0);
    std::istringstream lines(test::readText(txt));
    std::string line;
    int i = 0;
    while (std::getline(lines, line) && i < 9) {
        if (line.empty() || line[0] != '(') continue;
        const double theirs = std::stod(line.substr(1));
        // cmgen's own quadrature is off by 0.1% to 2% (its L00 of a constant 1 is 3.5587, not
        // sqrt(4 pi)); a sign in the wrong convention would be off by twice the value (>= 0.36).
        EXPECT_NEAR(ours[std::size_t(i)][0].get<double>(), theirs, 0.02 * std::abs(theirs) + 0.005) << "coefficient " << i;
        ++i;
    }
    EXPECT_EQ(i, 9);
}

TEST(CliIbl, TargetErrorChoosesTheSamplesAndReportsTheEstimate) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.exr") +
                                       " --size 16 --levels 3 --target-error 0.01 --error --json",
                                   dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_DOUBLE_EQ(j["specular"]["target_error"].get<double>(), 0.01);
    EXPECT_TRUE(j["specular"]["samples"].is_null());
    const auto& levels = j["specular"]["levels"];
    EXPECT_TRUE(levels[0]["estimated_error"].is_null());  // the mirror level samples nothing
    for (int l = 1; l < 3; ++l) {
        const double estimate = levels[l]["estimated_error"].get<double>(), measured = levels[l]["rmse_fast_vs_exact"].get<double>();
        EXPECT_GT(levels[l]["samples"].get<int>(), 0) << l;
        if (levels[l]["target_met"].get<bool>()) {
            EXPECT_LE(estimate, 0.01) << l;
        }
        EXPECT_LT(std::abs(std::log(estimate / measured)), std::log(2.0)) << l;
    }
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "t.exr") + " --target-error 0.01 --exact", dir).code, 2);
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "t.exr") + " --target-error 2", dir).code, 2);
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "t.exr") + " --probes 64", dir).code, 2);
}

TEST(CliIbl, ConventionStoresTheCubesForAnotherEngine) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string common = " --size 16 --levels 3 --irradiance-size 8 --irradiance-source 16 --json";
    const auto ours = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "gl.exr") + " --irradiance " +
                                          q(dir / "gl_i.exr") + common,
                                      dir);
    ASSERT_EQ(ours.code, 0) << ours.err;
    const auto three = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "three.exr") + " --irradiance " +
                                           q(dir / "three_i.exr") + " --convention three" + common,
                                       dir);
    ASSERT_EQ(three.code, 0) << three.err;
    EXPECT_EQ(nlohmann::json::parse(three.out)["specular"]["convention"], "three");
    // The files say their convention, and read back into libenvmap's frame they are the
    // opengl chain's texels, permuted (three.js samples cube faces with x flipped).
    for (const char* name : {"three.exr", "three_i.exr"}) {
        const EnvMap stored = readEnvMap(dir / name);
        EXPECT_EQ(stored.convention(), Convention::Three) << name;
        const EnvMap back = inConvention(stored, Convention::OpenGl);
        const EnvMap gl = readEnvMap(dir / (std::string(name) == "three.exr" ? "gl.exr" : "gl_i.exr"));
        bool same = true, differsAsStored = false;
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < gl.faceHeight(); ++y)
                for (int x = 0; x < gl.faceWidth(); ++x)
                    for (int c = 0; c < 3; ++c) {
                        same = same && back.face(f).at(x, y)[c] == gl.face(f).at(x, y)[c];
                        differsAsStored = differsAsStored || stored.face(f).at(x, y)[c] != gl.face(f).at(x, y)[c];
                    }
        EXPECT_TRUE(same) << name;
        EXPECT_TRUE(differsAsStored) << name;
    }
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --sh --convention three", dir).code, 2);
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "x.exr") + " --convention nonsense", dir).code, 2);
}

TEST(CliIbl, DfgAndSheenTablesMatchCmgensClothTable) {
    if (std::system("command -v cmgen > /dev/null 2>&1") != 0) GTEST_SKIP() << "cmgen (libfilament-tools) not on PATH";
    TempDir dir;
    const std::string in = smallInput(dir);
    const auto r = test::runEnvmap("ibl " + q(in) + " --dfg " + q(dir / "d.exr") + " --sheen " + q(dir / "s.exr") +
                                       " --dfg-size 32 --json",
                                   dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["sheen"]["size"], 32);
    const std::string theirs = dir / "cmgen_dfg.exr";
    ASSERT_EQ(std::system(("cd " + q(dir.path()) + " && cmgen -q --size=32 --ibl-dfg=" + q(theirs) +
                           " --ibl-dfg-cloth > /dev/null 2>&1")
                              .c_str()),
              0);
    const Image dfg = readImage(dir / "d.exr"), sheen = readImage(dir / "s.exr"), cm = readImage(theirs);
    ASSERT_EQ(cm.width(), 32);
    ASSERT_EQ(cm.channels(), 3);
    ASSERT_EQ(sheen.channels(), 1);
    // cmgen's row y holds perceptual roughness (32 - y + 0.5) / 32, clamped to 1 (measured:
    // bottom row first and one texel off), so its row y is our row 32 - y (roughness
    // (j + 0.5) / 32, top row first). Its sampling (uniform half vectors for the sheen) is
    // noisier where the lobe is narrow: from roughness 0.25 on, its sheen is within 3% of
    // ours and its A and B within 0.03; a misread axis or lobe is off by tens of percent.
    double worstSheen = 0, worstDfg = 0;
    for (int y = 1; y < 32; ++y) {
        const int j = 32 - y;
        if ((j + 0.5) / 32 < 0.25) continue;
        for (int i = 0; i < 32; ++i) {
            const float* c = cm.at(i, y);
            const float* d = dfg.at(i, j);
            const double s = sheen.at(i, j)[0];
            worstDfg = std::max({worstDfg, double(std::abs(c[0] - d[0])), double(std::abs(c[1] - d[1]))});
            if (s > 0.01) worstSheen = std::max(worstSheen, std::abs(c[2] - s) / s);
        }
    }
    EXPECT_LT(worstSheen, 0.03);
    EXPECT_LT(worstDfg, 0.03);
}

TEST(CliIbl, SunIsReportedAndTakenOutOfTheOutputs) {
    TempDir dir;
    // A sky of 1 with a disk sun (radius 1 degree, radiance 1e4) on a 512-wide lat-long.
    EnvMap m(Format::LatLong, 512, 3);
    const Vec3d sun = glm::normalize(Vec3d(-0.3, 0.5, 0.8));
    for (int y = 0; y < m.faceHeight(); ++y)
        for (int x = 0; x < m.faceWidth(); ++x) {
            const Vec3d d = faceToDirection(Format::LatLong, 0, (x + 0.5) / 512, (y + 0.5) / 256);
            std::fill_n(m.face(0).at(x, y), 3, glm::dot(d, sun) >= std::cos(kPi<double> / 180) ? 1e4f + 1.0f : 1.0f);
        }
    const std::string in = dir / "sun.exr";
    writeEnvMap(m, in);
    const auto r = test::runEnvmap("ibl " + q(in) + " --sun --irradiance " + q(dir / "i.exr") +
                                       " --irradiance-size 8 --irradiance-source 16 --sh --json",
                                   dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j["sun"]["found"].get<bool>());
    EXPECT_TRUE(j["sun"]["removed"].get<bool>());
    const auto& d = j["sun"]["direction"];
    EXPECT_GT(d[0].get<double>() * sun.x + d[1].get<double>() * sun.y + d[2].get<double>() * sun.z, std::cos(0.2 * kPi<double> / 180));
    EXPECT_NEAR(j["sun"]["angular_radius_degrees"].get<double>(), 1.0, 0.1);
    EXPECT_NEAR(j["sun"]["radiance"][0].get<double>(), 1e4, 100.0);
    // What remains is the sky: the irradiance cube and L00 are those of a constant 1.
    const EnvMap irr = readEnvMap(dir / "i.exr");
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) EXPECT_NEAR(irr.face(f).at(x, y)[0], 1.0f, 2e-3f);
    EXPECT_NEAR(j["sh"]["coefficients"][0][0].get<double>(), std::sqrt(4 * kPi<double>), 1e-4);
    // --keep-sun reports it and leaves it in.
    const auto kept = test::runEnvmap("ibl " + q(in) + " --sun --keep-sun --sh --json", dir);
    ASSERT_EQ(kept.code, 0) << kept.err;
    const auto k = nlohmann::json::parse(kept.out);
    EXPECT_FALSE(k["sun"]["removed"].get<bool>());
    EXPECT_GT(k["sh"]["coefficients"][0][0].get<double>(), std::sqrt(4 * kPi<double>) + 1.0);
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --sh --keep-sun", dir).code, 2);
    EXPECT_EQ(test::runEnvmap("ibl " + q(in) + " --sun --sun-radius 90", dir).code, 2);
}

// The specular chain in a packed float: a KTX2 of E5B9G9R9 texels (VkFormat 123) that reads back
// as the cube of level 0; the packed floats are refused for an output that is not a container.
TEST(CliIbl, PackedFloatChainsGoToTextureContainers) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string out = dir / "s.ktx2";
    const auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(out) + " --size 8 --levels 3 --pixel-type e5b9g9r9", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream f(out, std::ios::binary);
    unsigned char h[16];
    ASSERT_TRUE(f.read(reinterpret_cast<char*>(h), 16));
    EXPECT_EQ(h[12] | h[13] << 8, 123);
    const EnvMap back = readEnvMap(out);
    EXPECT_EQ(back.format(), Format::Cube);
    EXPECT_EQ(back.faceWidth(), 8);
    const auto bad = test::runEnvmap("ibl " + q(in) + " --irradiance " + q(dir / "i.exr") + " --pixel-type b10g11r11", dir);
    EXPECT_EQ(bad.code, 2) << bad.err;
}
