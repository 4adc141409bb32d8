// OpenImageIO is loaded only when a request needs it (src/oiio/api.h): an EXR-only conversion
// or info never maps it (the dynamic linker's LD_DEBUG=files log of the real `envmap` lists
// every object it loads), a PNG does, a missing module is a clear unsupported-request error
// that leaves EXR work alone, and --version still names OpenImageIO's version.
#include "support/cli_run.h"

#include <gtest/gtest.h>

#include <string>

namespace {

using envmap::test::q;
using envmap::test::Result;
using envmap::test::runProgram;
using envmap::test::TempDir;

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

// `envmap ARGS` with environment assignments `env` (through env(1), so only envmap sees them).
Result runWith(const std::string& env, const std::string& args, const TempDir& dir) {
    return runProgram("/usr/bin/env", env + " " + q(ENVMAP_CLI) + " " + args, dir);
}

bool mapsOpenImageIO(const Result& r) { return r.err.find("libOpenImageIO") != std::string::npos; }

}  // namespace

TEST(OiioModule, ExrOnlyWorkNeverLoadsOpenImageIO) {
    TempDir dir;
    const std::string cube = dir / "cube.exr";
    Result r = runWith("LD_DEBUG=files", "convert " + q(kSample) + " " + q(cube) + " --to cube --size 32 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err.substr(0, 2000);
    EXPECT_NE(r.err.find("libOpenEXR"), std::string::npos) << "LD_DEBUG=files lists no loads";
    EXPECT_FALSE(mapsOpenImageIO(r)) << "an EXR-only conversion loaded OpenImageIO";
    EXPECT_EQ(r.err.find("libenvmap_oiio"), std::string::npos);

    r = runWith("LD_DEBUG=files", "info " + q(cube), dir);
    ASSERT_EQ(r.code, 0);
    EXPECT_FALSE(mapsOpenImageIO(r)) << "envmap info of an EXR file loaded OpenImageIO";
    r = runWith("LD_DEBUG=files", "convert --help", dir);
    EXPECT_FALSE(mapsOpenImageIO(r));

    // The check sees OpenImageIO when it is loaded: a PNG output needs it.
    r = runWith("LD_DEBUG=files", "convert " + q(cube) + " " + q(dir / "ll.png") + " --to latlong --size 32 --quiet", dir);
    ASSERT_EQ(r.code, 0);
    EXPECT_TRUE(mapsOpenImageIO(r)) << "a PNG write did not load OpenImageIO";
}

TEST(OiioModule, MissingModuleIsAClearErrorAndExrWorkGoesOn) {
    TempDir dir;
    const std::string missing = "ENVMAP_OIIO_MODULE=" + q(dir / "no/libenvmap_oiio.so");
    const std::string cube = dir / "cube.exr";
    Result r = runWith(missing, "convert " + q(kSample) + " " + q(cube) + " --to cube --size 16 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;

    r = runWith(missing, "convert " + q(cube) + " " + q(dir / "ll.png") + " --to latlong --size 16", dir);
    EXPECT_EQ(r.code, 5) << r.err;  // kUnsupported
    for (const char* m : {"ll.png", "PNG", "libenvmap_oiio.so", "ENVMAP_OIIO_MODULE", "no/libenvmap_oiio.so"})
        EXPECT_NE(r.err.find(m), std::string::npos) << m << " in\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "ll.png"));

    // Reading a PNG with the module present, then without it.
    ASSERT_EQ(runWith("", "convert " + q(cube) + " " + q(dir / "in.png") + " --to latlong --size 16 --quiet", dir).code, 0);
    r = runWith("", "info " + q(dir / "in.png"), dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("png"), std::string::npos) << r.out;
    r = runWith(missing, "info " + q(dir / "in.png"), dir);
    EXPECT_EQ(r.code, 5) << r.err;
    EXPECT_NE(r.err.find("reading"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("PNG"), std::string::npos) << r.err;
}

TEST(OiioModule, VersionNamesOpenImageIO) {
    TempDir dir;
    const Result r = runWith("", "--version", dir);
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("(OpenImageIO 2."), std::string::npos) << r.out;
}
