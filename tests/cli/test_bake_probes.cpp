// `envmap bake --probes`: every probe of a grid or list from one scene load and one BVH; each
// probe's file is the one a bake of its own at that position writes, byte for byte, and the
// JSON reports the setup and the cost per probe after the first.
#include "support/cli_run.h"

#include <envmap/features.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using envmap::test::q;
using envmap::test::readText;
using envmap::test::Result;
using envmap::test::TempDir;
constexpr auto envmapRun = envmap::test::runEnvmap;

const std::string kRoom = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";

}  // namespace

TEST(BakeProbes, EachProbeIsItsOwnBake) {
    if (!envmap::buildFeatures().embree) GTEST_SKIP() << "this build has no Embree";
    TempDir dir;
    setenv("SOURCE_DATE_EPOCH", "1700000000", 1);  // OpenEXR's capDate: equal bytes for equal pixels
    std::ofstream(dir / "list.json") << R"({"positions": [[0, 0.5, 0], [0.5, 1.25, -0.25], [-0.7, 1.0, 0.3]]})";
    const Result r = envmapRun("bake " + q(kRoom) + " " + q(dir / "p{i}.exr") + " --probes " + q(dir / "list.json") +
                                   " --size 16 --to latlong --json",
                               dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = json::parse(r.out);
    ASSERT_EQ(j["probes"].size(), 3u);
    EXPECT_EQ(j["probes"][1]["position"], (json{0.5, 1.25, -0.25}));
    EXPECT_EQ(j["probes"][2]["files"][0], dir / "p2.exr");
    for (const char* key : {"scene_load", "setup", "first_probe", "per_probe_after_first"})
        EXPECT_GE(j["seconds"][key].get<double>(), 0.0) << key;
    const char* at[] = {"0,0.5,0", "0.5,1.25,-0.25", "-0.7,1.0,0.3"};
    for (int i = 0; i < 3; ++i) {
        const std::string n = std::to_string(i);
        const std::string one = dir / ("one" + n + ".exr"), probe = dir / ("p" + n + ".exr");
        ASSERT_EQ(envmapRun("bake " + q(kRoom) + " " + q(one) + " --at " + at[i] + " --size 16 --to latlong --quiet", dir).code, 0);
        EXPECT_EQ(readText(one), readText(probe)) << "probe " << i;
    }
    unsetenv("SOURCE_DATE_EPOCH");
}

TEST(BakeProbes, GridNamesItsCellsAndBadInputIsRefused) {
    if (!envmap::buildFeatures().embree) GTEST_SKIP() << "this build has no Embree";
    TempDir dir;
    std::ofstream(dir / "grid.json") << R"({"grid": {"min": [-1, 0.5, -1], "max": [1, 1.5, 1], "count": [3, 1, 2]}})";
    const Result r = envmapRun("bake " + q(kRoom) + " " + q(dir / "g_{x}_{y}_{z}.exr") + " --probes " + q(dir / "grid.json") +
                                   " --size 8 --json",
                               dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = json::parse(r.out);
    ASSERT_EQ(j["probes"].size(), 6u);
    // x fastest; a count of 1 puts the probes at the middle of min and max.
    EXPECT_EQ(j["probes"][4]["position"], (json{0.0, 1.0, 1.0}));
    EXPECT_EQ(j["probes"][4]["cell"], (json{1, 0, 1}));
    EXPECT_TRUE(fs::exists(dir / "g_2_0_1.exr"));

    const Result same = envmapRun("bake " + q(kRoom) + " " + q(dir / "x.exr") + " --probes " + q(dir / "grid.json"), dir);
    EXPECT_EQ(same.code, 2);
    EXPECT_NE(same.err.find("put {i}"), std::string::npos) << same.err;
    const Result partly = envmapRun("bake " + q(kRoom) + " " + q(dir / "x{x}.exr") + " --probes " + q(dir / "grid.json"), dir);
    EXPECT_EQ(partly.code, 2) << "probes 0 and 3 share {x}";
    EXPECT_NE(partly.err.find("probe 3's file"), std::string::npos) << partly.err;
    const Result both = envmapRun("bake " + q(kRoom) + " " + q(dir / "x{i}.exr") + " --probes " + q(dir / "grid.json") +
                                      " --at 0,1,0",
                                  dir);
    EXPECT_EQ(both.code, 2);
    std::ofstream(dir / "bad.json") << R"({"grid": {"min": [0, 0, 0], "max": [1, 1, 1], "count": [2, 0, 1]}})";
    const Result bad = envmapRun("bake " + q(kRoom) + " " + q(dir / "x{i}.exr") + " --probes " + q(dir / "bad.json"), dir);
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("grid count"), std::string::npos) << bad.err;
    EXPECT_EQ(envmapRun("bake " + q(kRoom) + " " + q(dir / "x{i}.exr") + " --probes " + q(dir / "none.json"), dir).code, 3);
}
