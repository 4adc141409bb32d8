// envmap convert --convention / --in-convention and info's report (convention.h,
// docs/conventions.md "Conventions"): for every convention and format it defines, a direction
// map written in the convention and read back with it is the map it was made from, bit for bit
// with the nearest filter wherever the convention permutes the format's texels; the file's
// envmap:convention tag says the same without the option; the convention's layout, grid and
// face names are an output's defaults.
#include "support/cli_run.h"
#include "support/directions.h"

#include <envmap/convention.h>
#include <envmap/convert.h>
#include <envmap/io.h>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace envmap;
using test::runEnvmap;
using test::TempDir;

EnvMap directions(Format f, int size, Grid g = Grid::Cell) { return test::directionMap(f, size, g); }

bool sameInDomain(const EnvMap& a, const EnvMap& b) { return test::sameTexelsInDomain(a, b); }

TEST(CliConvention, EveryConventionReadsBackExactly) {
    TempDir dir;
    int exact = 0;
    for (const ConventionFacts& c : conventions())
        for (const ConventionFormat& r : c.formats) {
            const std::string name = std::string(modeName(c.id)), format = std::string(toString(r.format));
            SCOPED_TRACE(name + " " + format);
            const Grid g = c.grid.value_or(Grid::Cell);
            const int size = r.format == Format::LatLong ? 64 : 16;
            const EnvMap src = directions(r.format, size, g);
            WriteOptions wo;
            wo.layout = r.format == Format::Cube ? Layout::VStrip : Layout::Auto;
            writeEnvMap(src, dir / "src.exr", wo);
            const std::string common = " --to " + format + " --size " + std::to_string(size) + " --grid " +
                                       std::string(modeName(g)) + " --filter nearest --quiet";
            const auto w = runEnvmap("convert '" + (dir / "src.exr") + "' '" + (dir / "conv.exr") + "'" + common +
                                         " --convention " + name,
                                     dir);
            ASSERT_EQ(w.code, 0) << w.err;
            const auto info = runEnvmap("info '" + (dir / "conv.exr") + "' --json", dir);
            ASSERT_EQ(info.code, 0) << info.err;
            EXPECT_NE(info.out.find("\"convention\": \"" + name + "\""), std::string::npos) << info.out;
            // Read back by its tag, and with the option: the same texels.
            for (const std::string& in : {std::string(), " --in-convention " + name}) {
                const auto b = runEnvmap("convert '" + (dir / "conv.exr") + "' '" + (dir / "back.exr") + "'" + common + in, dir);
                ASSERT_EQ(b.code, 0) << b.err;
                const EnvMap back = readEnvMap(dir / "back.exr");
                EXPECT_EQ(back.convention(), Convention::OpenGl);
                // ffmpeg's octahedron is another unfolding of the sphere: resampled both ways.
                if (c.id == Convention::Ffmpeg && r.format == Format::Octahedral) continue;
                EXPECT_TRUE(sameInDomain(back, src));
                exact += in.empty();
            }
            // Read as opengl, the texels are the convention's, not ours (but for the conventions
            // whose row is ours).
            if (r.texel.matrix() != Mat3d(1.0)) {
                const auto b = runEnvmap("convert '" + (dir / "conv.exr") + "' '" + (dir / "back.exr") + "'" + common +
                                             " --in-convention opengl",
                                         dir);
                ASSERT_EQ(b.code, 0) << b.err;
                EXPECT_FALSE(sameInDomain(readEnvMap(dir / "back.exr"), src));
            }
        }
    EXPECT_GT(exact, 25);
}

TEST(CliConvention, TheConventionSetsLayoutGridAndFaceNamesItsOptionsDoNotSay) {
    TempDir dir;
    const std::string in = " --from latlong --quiet";
    const std::string forest = std::string(ENVMAP_SOURCE_DIR) + "/data/forest.exr";
    auto convert = [&](const std::string& out, const std::string& args) {
        const auto r = runEnvmap("convert '" + forest + "' '" + (dir / out) + "' --size 16" + in + " " + args, dir);
        EXPECT_EQ(r.code, 0) << r.err;
        return r;
    };
    convert("three_%.png", "--to cube --convention three");
    for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"})
        EXPECT_TRUE(std::filesystem::exists(dir / ("three_" + std::string(f) + ".png"))) << f;
    convert("three_%.exr", "--to cube --convention three --face-names long");
    EXPECT_TRUE(std::filesystem::exists(dir / "three_posx.exr"));
    convert("ff.exr", "--to cube --convention ffmpeg");
    const EnvMap ff = readEnvMap(dir / "ff.exr");
    EXPECT_EQ(ff.layout(), Layout::HStrip);
    EXPECT_EQ(ff.grid(), Grid::Cell);
    EXPECT_EQ(ff.convention(), Convention::Ffmpeg);
    convert("ll.exr", "--to latlong --convention blender");
    EXPECT_EQ(readEnvMap(dir / "ll.exr").grid(), Grid::Cell);
    convert("ll_gl.exr", "--to latlong");
    EXPECT_EQ(readEnvMap(dir / "ll_gl.exr").grid(), Grid::Node);  // OpenEXR's envmap, as before
    convert("exr.png", "--to cube --convention openexr");
    EXPECT_EQ(readEnvMap(dir / "exr.png").layout(), Layout::ExrCube);

    // A format the convention does not define is a usage error naming what it has.
    const auto bad = runEnvmap("convert '" + forest + "' '" + (dir / "x.exr") + "' --to latlong --convention unreal" + in, dir);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("convention unreal defines no latlong maps (it has: cube)"), std::string::npos) << bad.err;
    const auto unknown = runEnvmap("convert '" + forest + "' '" + (dir / "x.exr") + "' --to cube --convention maya" + in, dir);
    EXPECT_EQ(unknown.code, 2);
    EXPECT_NE(unknown.err.find("unknown convention 'maya'; expected opengl, opengl-ktx"), std::string::npos) << unknown.err;
    // analyze takes a file's geometry only: no convention option.
    EXPECT_EQ(runEnvmap("analyze '" + (dir / "ff.exr") + "' --in-convention ffmpeg", dir).code, 2);
}

TEST(CliConvention, InfoSaysHowTheConventionWasDecided) {
    TempDir dir;
    const std::string forest = std::string(ENVMAP_SOURCE_DIR) + "/data/forest.exr";
    ASSERT_EQ(runEnvmap("convert '" + forest + "' '" + (dir / "u.exr") + "' --from latlong --to cube --size 16 --convention unity -q", dir).code, 0);
    const auto tagged = runEnvmap("info '" + (dir / "u.exr") + "'", dir);
    EXPECT_NE(tagged.out.find("convention by tag (envmap:convention)"), std::string::npos) << tagged.out;
    EXPECT_NE(tagged.out.find("holds our direction (-x, y, z)"), std::string::npos) << tagged.out;
    const auto option = runEnvmap("info '" + (dir / "u.exr") + "' --in-convention three", dir);
    EXPECT_NE(option.out.find("convention by --in-convention"), std::string::npos) << option.out;
    const auto plain = runEnvmap("info '" + forest + "' --from latlong", dir);
    EXPECT_EQ(plain.out.find("convention"), std::string::npos) << plain.out;
}


// The README's line per engine runs as written (at a small size): each names a convention,
// format and file type that go together.
TEST(CliConvention, TheReadmesEngineLinesRun) {
    TempDir dir;
    std::ifstream readme(std::string(ENVMAP_SOURCE_DIR) + "/README.md");
    std::string line;
    int run = 0;
    while (std::getline(readme, line)) {
        const std::string head = "envmap convert data/forest.exr ";
        if (line.rfind(head, 0) != 0 || line.find("--convention") == std::string::npos) continue;
        std::string args = line.substr(head.size(), line.find('#') - head.size());
        const std::size_t size = args.find("--size ");
        if (size == std::string::npos) {
            args += " --size 16";
        } else {
            const std::size_t end = args.find(' ', size + 7);
            args.replace(size, end == std::string::npos ? std::string::npos : end - size, "--size 16");
        }
        SCOPED_TRACE(line);
        const std::size_t space = args.find(' ');
        const std::string out = args.substr(0, space);  // into the test's folder
        const auto r = runEnvmap("convert '" + std::string(ENVMAP_SOURCE_DIR) + "/data/forest.exr' '" + (dir / out) + "'" +
                                     args.substr(space) + " --from latlong --quiet",
                                 dir);
        EXPECT_EQ(r.code, 0) << r.err;
        ++run;
    }
    EXPECT_GE(run, 12);
}


// Consumers sample a map in libenvmap's frame: a bake written with --convention is the opengl
// bake converted into it texel for texel, and the preview of a map in another convention is
// the preview of the same environment in opengl, pixel for pixel.
TEST(CliConvention, BakeWritesAndPreviewReadsInTheConvention) {
    TempDir dir;
    const std::string room = std::string(ENVMAP_SOURCE_DIR) + "/data/scenes/room/room.obj";
    const std::string forest = std::string(ENVMAP_SOURCE_DIR) + "/data/forest.exr";
    // Off-centre, with the sample as the background the room's openings show: no symmetry.
    const std::string bake = "bake '" + room + "' '%s' --at 0.3,1,0.2 --size 16 --grid cell --background '" + forest + "' --quiet";
    auto run = [&](const std::string& args) {
        const auto r = runEnvmap(args, dir);
        EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
        return r.code == 0;
    };
    auto withOut = [&](const std::string& out) {
        std::string s = bake;
        s.replace(s.find("%s"), 2, dir / out);
        return s;
    };
    ASSERT_TRUE(run(withOut("gl.exr")));
    ASSERT_TRUE(run(withOut("three.exr") + " --convention three"));
    ASSERT_TRUE(run("convert '" + (dir / "gl.exr") + "' '" + (dir / "gl_three.exr") +
                    "' --to cube --convention three --filter nearest --quiet"));
    const EnvMap baked = readEnvMap(dir / "three.exr"), converted = readEnvMap(dir / "gl_three.exr");
    EXPECT_EQ(baked.convention(), Convention::Three);
    EXPECT_EQ(baked.grid(), converted.grid());
    EXPECT_TRUE(sameInDomain(baked, converted));
    EXPECT_FALSE(sameInDomain(baked, readEnvMap(dir / "gl.exr")));

    const std::string preview = " --size 24 --device cpu --quiet";
    ASSERT_TRUE(run("preview '" + (dir / "gl.exr") + "' '" + (dir / "p_gl.exr") + "'" + preview));
    ASSERT_TRUE(run("preview '" + (dir / "three.exr") + "' '" + (dir / "p_three.exr") + "'" + preview));
    const Image a = readImage(dir / "p_gl.exr"), b = readImage(dir / "p_three.exr");
    ASSERT_EQ(a.pixels().size(), b.pixels().size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.pixels().size() * sizeof(float)), 0);
    // Read as opengl (the option over the tag), it is another environment.
    ASSERT_TRUE(run("preview '" + (dir / "three.exr") + "' '" + (dir / "p_wrong.exr") + "' --in-convention opengl" + preview));
    const Image c = readImage(dir / "p_wrong.exr");
    EXPECT_NE(std::memcmp(a.data(), c.data(), a.pixels().size() * sizeof(float)), 0);
}

}  // namespace
