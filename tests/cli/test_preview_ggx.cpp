// envmap preview --material ggx: the chain written by envmap ibl --specular read back with
// its roughness, against the chain the preview computes itself, and the usage errors.
#include "support/analytic_env.h"
#include "support/cli_run.h"

#include <envmap/io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

using namespace envmap;
using test::q;
using test::TempDir;

namespace {

std::string smallInput(const TempDir& dir) { return test::writeSmallLobeInput(dir / "in.exr"); }

double maxDiff(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.pixels().size(); ++i) m = std::max(m, double(std::abs(a.pixels()[i] - b.pixels()[i])));
    return m;
}

}  // namespace

TEST(CliPreviewGgx, ChainWrittenByIblGivesThePictureOfTheChainComputedInProcess) {
    TempDir dir;
    const std::string in = smallInput(dir);
    // A float chain of faces 16, 8, 4 at r = 0, 0.5, 1 (ibl's defaults for --size 16).
    auto r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.exr") + " --size 16 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string base = "preview " + q(in) + " ";
    const std::string opts = " --material ggx:0.4 --device cpu --size 32 --json";
    r = test::runEnvmap(base + q(dir / "computed.exr") + opts + " --specular-size 16", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["ggx"]["chain"], "computed from ENV");
    EXPECT_EQ(j["ggx"]["level_roughness"], nlohmann::json({0.0, 0.5, 1.0}));
    EXPECT_NEAR(j["ggx"]["lod"].get<double>(), 0.8, 1e-12);
    r = test::runEnvmap(base + q(dir / "read.exr") + opts + " --specular " + q(dir / "s.exr"), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["ggx"]["chain"], "read (--specular)");
    EXPECT_EQ(j["glossy_levels"], 3);
    const Image computed = readImage(dir / "computed.exr"), read = readImage(dir / "read.exr");
    EXPECT_EQ(maxDiff(computed, read), 0.0);

    // cmgen's roughness: level 1 at 1 - sqrt(1/2) = 0.293, so r = 0.4 reads further up the chain.
    r = test::runEnvmap(base + q(dir / "filament.exr") + opts + " --specular " + q(dir / "s.exr") +
                            " --specular-roughness filament",
                        dir);
    ASSERT_EQ(r.code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["ggx"]["level_roughness"][1].get<double>(), 1.0 - std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(j["ggx"]["lod"].get<double>(), 1.0 + (0.4 - (1.0 - std::sqrt(0.5))) / std::sqrt(0.5), 1e-12);
    EXPECT_GT(maxDiff(readImage(dir / "filament.exr"), read), 1e-3);

    // The levels as separate cube files, with the roughness listed.
    for (int l = 0; l < 3; ++l) {
        const std::vector<EnvMap> levels = readCubeMipChain(dir / "s.exr");
        writeEnvMap(levels[std::size_t(l)], dir / ("l" + std::to_string(l) + ".exr"));
    }
    r = test::runEnvmap(base + q(dir / "list.exr") + opts + " --specular " + q(dir / "l0.exr") + "," + q(dir / "l1.exr") +
                            "," + q(dir / "l2.exr") + " --specular-roughness 0,0.5,1",
                        dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(maxDiff(readImage(dir / "list.exr"), read), 0.0);

    // The chain as KTX2 (ibl's default there: half floats) and DDS (float): the same picture
    // within half's rounding, and bit for bit.
    r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.ktx2") + " --size 16 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    r = test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.dds") + " --size 16 --pixel-type float --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    r = test::runEnvmap(base + q(dir / "ktx2.exr") + opts + " --specular " + q(dir / "s.ktx2"), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const double half = maxDiff(readImage(dir / "ktx2.exr"), read);
    EXPECT_GT(half, 0.0);
    EXPECT_LT(half, 2e-3 * 30);  // relative 2^-11 of values up to the lobe's peak 30
    r = test::runEnvmap(base + q(dir / "dds.exr") + opts + " --specular " + q(dir / "s.dds"), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(maxDiff(readImage(dir / "dds.exr"), read), 0.0);
}

TEST(CliPreviewGgx, UsageErrors) {
    TempDir dir;
    const std::string in = smallInput(dir);
    ASSERT_EQ(test::runEnvmap("ibl " + q(in) + " --specular " + q(dir / "s.exr") + " --size 16 --quiet", dir).code, 0);
    const std::string base = "preview " + q(in) + " " + q(dir / "p.png") + " --device cpu --size 8 ";
    struct Case {
        std::string args, says;
    };
    for (const Case& c : {Case{"--specular " + q(dir / "s.exr"), "without --material ggx"},
                          Case{"--material glossy --brdf dfg", "without --material ggx"},
                          Case{"--material ggx --f0 0.5", "without --brdf dfg"},
                          Case{"--material ggx --specular-roughness filament", "without --specular"},
                          Case{"--material ggx --specular " + q(dir / "s.exr") + " --specular-roughness 0,1", "3 levels"},
                          Case{"--material ggx --specular " + q(dir / "s.exr") + " --specular-roughness 0,0.5,0.5",
                               "must increase"},
                          Case{"--material ggx --specular " + q(dir / "s.exr") + " --specular-size 16", "--specular-size"},
                          Case{"--material ggx --specular-size 12", "power of two"},
                          Case{"--material ggx --specular " + q(in), "not a mip-mapped OpenEXR cube"},
                          Case{"--material ggx --specular " + q(dir / "none.ktx2"), "none.ktx2"},
                          Case{"--material ggx --brdf lambert", "--brdf"}}) {
        const auto r = test::runEnvmap(base + c.args, dir);
        EXPECT_NE(r.code, 0) << c.args;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "p.png"));
}
