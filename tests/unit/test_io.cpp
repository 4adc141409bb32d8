// File access (envmap/io.h): round trips for every file type with stated bounds, tags and the
// OpenEXR envmap attribute, half clamping, 8-bit colour through OpenColorIO, atomic writes,
// and bad inputs (missing, truncated, corrupt, wrong shape, absurd size, unsupported channels).
#include "io/io_internal.h"

#include <envmap/error.h>
#include <envmap/io.h>
#include <envmap/layout.h>

#include <OpenImageIO/imageio.h>  // only to craft files our writer refuses to make
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

using namespace envmap;
namespace fs = std::filesystem;

namespace {

class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                ("envmap_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() { fs::remove_all(path_); }
    std::string operator/(const std::string& name) const { return (path_ / name).string(); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
}

// Names in a folder that look like our temporaries.
int tempFilesIn(const fs::path& dir) {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().find(".tmp") != std::string::npos) ++n;
    return n;
}

double srgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }
double srgbDecode(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// A smooth lat-long with values in [lo, hi], channel-dependent, plus alpha if asked.
EnvMap smoothLatLong(int width, int channels, float lo, float hi, Grid grid = Grid::Cell) {
    EnvMap m(Format::LatLong, width, channels, grid);
    const int w = m.faceWidth(), h = m.faceHeight();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double u = (x + 0.5) / w, v = (y + 0.5) / h;
            float* p = m.face(0).at(x, y);
            for (int c = 0; c < channels; ++c) {
                const double s = 0.5 + 0.5 * std::sin(6.283185307 * (u + 0.2 * c)) * std::cos(3.14159265 * (v - 0.1 * c));
                p[c] = float(lo + (hi - lo) * s);
            }
        }
    return m;
}

EnvMap randomMap(Format f, int size, int channels, Grid grid, float lo, float hi, unsigned seed) {
    EnvMap m(f, size, channels, grid);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(lo, hi);
    for (float& v : m.storage().pixels()) v = u(rng);
    return m;
}

Error::Kind kindOf(const std::function<void()>& f, std::string* message = nullptr) {
    try {
        f();
    } catch (const Error& e) {
        if (message) *message = e.what();
        return e.kind();
    }
    ADD_FAILURE() << "no envmap::Error thrown";
    return Error::Kind::Internal;
}

std::string run(const std::string& command) {
    std::string out;
    if (FILE* p = ::popen(command.c_str(), "r")) {
        char buf[4096];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
        ::pclose(p);
    }
    return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(Io, ExrFloatAndTiffFloatRoundTripExactlyWithAlpha) {
    TempDir dir;
    for (const char* name : {"m.exr", "m.tif"})
        for (int channels : {1, 2, 3, 4}) {
            const EnvMap m = randomMap(Format::LatLong, 32, channels, Grid::Cell, -5.0f, 5000.0f, 11);
            writeEnvMap(m, dir / name);
            const EnvMap r = readEnvMap(dir / name);
            SCOPED_TRACE(std::string(name) + " channels " + std::to_string(channels));
            EXPECT_EQ(r.format(), Format::LatLong);
            EXPECT_EQ(r.channels(), channels);
            EXPECT_EQ(r.storage().pixels(), m.storage().pixels());
        }
}

TEST(Io, ExrHalfIsWithinHalfPrecisionAndClampsCounted) {
    TempDir dir;
    EnvMap m = randomMap(Format::Sphere, 16, 4, Grid::Cell, -1000.0f, 1000.0f, 12);
    float* p = m.storage().data();
    p[0] = 1e5f;      // clamped
    p[1] = -7e4f;     // clamped
    p[2] = 65504.0f;  // the largest half: kept
    p[3] = 65520.0f;  // would round to infinity in half: clamped
    WriteOptions wo;
    wo.half = true;
    const WriteReport rep = writeEnvMap(m, dir / "h.exr", wo);
    EXPECT_EQ(rep.clampedHalf, 3);
    FileInfo fi;
    const EnvMap r = readEnvMap(dir / "h.exr", {}, &fi);
    EXPECT_EQ(fi.pixelType, "half");
    const float* q = r.storage().data();
    EXPECT_EQ(q[0], 65504.0f);
    EXPECT_EQ(q[1], -65504.0f);
    EXPECT_EQ(q[2], 65504.0f);
    EXPECT_EQ(q[3], 65504.0f);
    // Half has an 11-bit significand: relative rounding error <= 2^-11.
    for (std::size_t i = 4; i < m.storage().pixels().size(); ++i) {
        const float a = m.storage().pixels()[i], b = r.storage().pixels()[i];
        EXPECT_LE(std::abs(a - b), std::ldexp(std::abs(a), -11) + 1e-7f) << i;
    }
}

TEST(Io, RadianceHdrIsWithinRgbePrecisionAndDropsAlpha) {
    TempDir dir;
    const EnvMap m = smoothLatLong(64, 4, 0.01f, 900.0f);
    const WriteReport rep = writeEnvMap(m, dir / "m.hdr");
    EXPECT_TRUE(rep.alphaDropped);
    const EnvMap r = readEnvMap(dir / "m.hdr");
    ASSERT_EQ(r.channels(), 3);
    // RGBE: 8-bit mantissas sharing the exponent of the largest channel, so each channel is
    // within 2^-8 of that channel's magnitude (rounding included, 2^-7 to be safe).
    for (std::size_t i = 0; i < m.texelCount(); ++i) {
        const float* a = m.storage().data() + 4 * i;
        const float* b = r.storage().data() + 3 * i;
        const float mx = std::max({a[0], a[1], a[2]});
        for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(a[c] - b[c]), mx * (1.0f / 128)) << i;
    }
}

TEST(Io, PngRoundTripIsWithinHalfACodeInSrgbAndKeepsAlpha) {
    TempDir dir;
    const EnvMap m = randomMap(Format::Sphere, 32, 4, Grid::Cell, 0.0f, 1.0f, 13);
    const WriteReport rep = writeEnvMap(m, dir / "m.png");
    EXPECT_EQ(rep.clampedLdr, 0);
    FileInfo fi;
    const EnvMap r = readEnvMap(dir / "m.png", {}, &fi);
    EXPECT_EQ(fi.pixelType, "uint8");
    EXPECT_EQ(fi.colorspace, "srgb_texture");
    ASSERT_EQ(r.channels(), 4);
    double worstColour = 0, worstAlpha = 0;
    for (std::size_t i = 0; i < m.storage().pixels().size(); ++i) {
        const double a = m.storage().pixels()[i], b = r.storage().pixels()[i];
        if (i % 4 == 3) worstAlpha = std::max(worstAlpha, std::abs(a - b));  // alpha is stored linearly
        else worstColour = std::max(worstColour, std::abs(srgbEncode(a) - srgbEncode(b)));
    }
    EXPECT_LE(worstColour, 0.5 / 255 + 2e-6);
    EXPECT_LE(worstAlpha, 0.5 / 255 + 1e-6);
}

TEST(Io, JpegRoundTripOfASmoothMapIsWithinAFewCodes) {
    TempDir dir;
    const EnvMap m = smoothLatLong(128, 3, 0.02f, 0.9f);
    writeEnvMap(m, dir / "m.jpg");
    const EnvMap r = readEnvMap(dir / "m.jpg");
    ASSERT_EQ(r.channels(), 3);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < m.storage().pixels().size(); ++i) {
        const double e = std::abs(srgbEncode(m.storage().pixels()[i]) - srgbEncode(r.storage().pixels()[i]));
        worst = std::max(worst, e);
        sum += e;
    }
    // Quality 95 with chroma subsampling on a smooth image: measured max ~3 codes, mean < 1.
    EXPECT_LE(worst, 8.0 / 255);
    EXPECT_LE(sum / double(m.storage().pixels().size()), 1.5 / 255);
}

TEST(Io, EightBitEncodeClipsAndCountsOutOfRangeValues) {
    TempDir dir;
    EnvMap m(Format::Sphere, 4, 3);
    for (float& v : m.storage().pixels()) v = 0.5f;
    float* p = m.storage().data();
    p[0] = 1.5f;
    p[1] = -0.25f;
    p[2] = std::nanf("");
    p[5] = 40.0f;
    const WriteReport rep = writeEnvMap(m, dir / "c.png");
    EXPECT_EQ(rep.clampedLdr, 4);
    const EnvMap r = readEnvMap(dir / "c.png");
    EXPECT_EQ(r.storage().data()[0], 1.0f);
    EXPECT_EQ(r.storage().data()[1], 0.0f);
    EXPECT_EQ(r.storage().data()[2], 0.0f);
    EXPECT_EQ(r.storage().data()[5], 1.0f);
}

// Every 8-bit code decodes to the IEC 61966-2-1 value (OCIO's ExponentWithLinearTransform has
// its break point where the two pieces are tangent, 0.03929 instead of 0.04045: measured
// difference under 1e-6).
TEST(Io, SrgbTextureDecodesEveryCodeToTheIecCurve) {
    TempDir dir;
    Image codes(256, 1, 1);
    for (int i = 0; i < 256; ++i) codes.data()[i] = float(i) / 255.0f;
    WriteOptions raw;
    raw.colorspace = "raw";  // no transform: the file holds code i at column i
    writeImage(codes, dir / "codes.png", raw);
    const Image lin = readImage(dir / "codes.png", "srgb_texture");
    for (int i = 0; i < 256; ++i) EXPECT_NEAR(lin.data()[i], srgbDecode(i / 255.0), 1.5e-6) << "code " << i;
    // The raw tag in the file is honoured when no colour space is asked for.
    const Image asStored = readImage(dir / "codes.png");
    EXPECT_NEAR(asStored.data()[128], 128.0 / 255.0, 1e-7);
}

TEST(Io, Rec2020ColourSpaceUsesTheBt2087Matrix) {
    if (ocioConfigPath().empty()) GTEST_SKIP() << "OpenColorIO is not built in";
    TempDir dir;
    Image red(1, 1, 3);
    red.data()[0] = 1.0f;
    WriteOptions wo;
    wo.colorspace = "lin_rec2020";
    writeImage(red, dir / "red.exr", wo);
    const Image stored = readImage(dir / "red.exr", "raw");
    // ITU-R BT.2087-0: linear Rec.709 red in Rec.2020 is (0.6274, 0.0691, 0.0164).
    EXPECT_NEAR(stored.data()[0], 0.627404, 2e-5);
    EXPECT_NEAR(stored.data()[1], 0.069097, 2e-5);
    EXPECT_NEAR(stored.data()[2], 0.016391, 2e-5);
    FileInfo fi;
    const Image back = readImage(dir / "red.exr", "", &fi);  // tagged lin_rec2020: decoded back
    EXPECT_EQ(fi.colorspace, "lin_rec2020");
    EXPECT_NEAR(back.data()[0], 1.0, 1e-5);
    EXPECT_NEAR(back.data()[1], 0.0, 1e-5);
}

TEST(Io, ColourSpacesAreListedAndUnknownNamesAreUsageErrors) {
    const auto names = colorspaces();
    for (const char* n : {"lin_rec709", "srgb_texture", "raw"})
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    TempDir dir;
    writeImage(Image(2, 1, 3, 0.5f), dir / "a.png");
    std::string msg;
    EXPECT_EQ(kindOf([&] { readImage(dir / "a.png", "no_such_space"); }, &msg), Error::Kind::Usage);
    EXPECT_NE(msg.find("no_such_space"), std::string::npos) << msg;
    EXPECT_NE(msg.find("srgb_texture"), std::string::npos) << msg;
    WriteOptions wo;
    wo.colorspace = "bogus";
    EXPECT_EQ(kindOf([&] { writeImage(Image(2, 1, 3), dir / "b.png", wo); }), Error::Kind::Usage);
    EXPECT_FALSE(fs::exists(dir / "b.png"));
    // Aliases are accepted (OIIO's names for the same spaces).
    EXPECT_NO_THROW(readImage(dir / "a.png", "sRGB"));
}

// ---------------------------------------------------------------------------------------------
// Tags, the OpenEXR envmap attribute, layout resolution

TEST(Io, TagsSurviveEveryTaggableFormat) {
    TempDir dir;
    const EnvMap m = randomMap(Format::Paraboloid, 8, 3, Grid::Cell, 0.0f, 1.0f, 14);
    for (const char* name : {"p.exr", "p.png", "p.jpg", "p.tif"}) {
        writeEnvMap(m, dir / name);
        const FileInfo fi = readFileInfo(dir / name);
        SCOPED_TRACE(name);
        ASSERT_TRUE(fi.taggedFormat.has_value());
        EXPECT_EQ(*fi.taggedFormat, Format::Paraboloid);
        EXPECT_EQ(fi.taggedLayout, Layout::SideBySide);
        EXPECT_EQ(fi.taggedGrid, Grid::Cell);
        EXPECT_EQ(readEnvMap(dir / name).format(), Format::Paraboloid);  // a 2:1 image, read by its tag
    }
    // Radiance HDR keeps no tags: a 2:1 image is a lat-long unless the format is given.
    writeEnvMap(m, dir / "p.hdr");
    EXPECT_FALSE(readFileInfo(dir / "p.hdr").taggedFormat.has_value());
    EXPECT_EQ(readEnvMap(dir / "p.hdr").format(), Format::LatLong);
    ReadOptions ro;
    ro.format = Format::Paraboloid;
    const EnvMap p = readEnvMap(dir / "p.hdr", ro);
    EXPECT_EQ(p.format(), Format::Paraboloid);
    EXPECT_EQ(p.layout(), Layout::SideBySide);
    EXPECT_EQ(p.size(), 8);
}

TEST(Io, ExrEnvmapAttributeIsWrittenForOpenExrConventionsAndSeenByOpenExr) {
    TempDir dir;
    writeEnvMap(smoothLatLong(32, 3, 0, 1, Grid::Node), dir / "ll.exr");
    writeEnvMap(smoothLatLong(32, 3, 0, 1, Grid::Cell), dir / "llcell.exr");
    writeEnvMap(randomMap(Format::Cube, 8, 3, Grid::Node, 0, 1, 15), dir / "cube.exr");  // default layout: exr
    writeEnvMap(randomMap(Format::Cube, 8, 3, Grid::Cell, 0, 1, 15), dir / "cross.exr",
                WriteOptions{Layout::HCross});
    EXPECT_EQ(readFileInfo(dir / "ll.exr").exrEnvmap, "latlong");
    EXPECT_EQ(readFileInfo(dir / "llcell.exr").exrEnvmap, "");  // cell grid: OpenEXR would read it half a texel off
    EXPECT_EQ(readFileInfo(dir / "cube.exr").exrEnvmap, "cube");
    EXPECT_EQ(readFileInfo(dir / "cross.exr").exrEnvmap, "");
    const EnvMap c = readEnvMap(dir / "cube.exr");
    EXPECT_EQ(c.layout(), Layout::ExrCube);
    EXPECT_EQ(c.grid(), Grid::Node);

    if (!fs::exists("/usr/bin/exrheader")) GTEST_SKIP() << "exrheader (Debian package openexr) is not installed";
    const std::string ll = run("/usr/bin/exrheader '" + (dir / "ll.exr") + "'");
    EXPECT_NE(ll.find("envmap (type envmap): latitude-longitude map"), std::string::npos) << ll;
    EXPECT_NE(ll.find("envmap:grid (type string): \"node\""), std::string::npos) << ll;
    const std::string cube = run("/usr/bin/exrheader '" + (dir / "cube.exr") + "'");
    EXPECT_NE(cube.find("envmap (type envmap): cube-face map"), std::string::npos) << cube;
    EXPECT_EQ(run("/usr/bin/exrheader '" + (dir / "llcell.exr") + "'").find("(type envmap)"), std::string::npos);
}

TEST(Io, LayoutComesFromOptionsThenTagsThenAspect) {
    TempDir dir;
    const EnvMap cube = randomMap(Format::Cube, 6, 3, Grid::Cell, 0, 1, 16);
    writeEnvMap(cube, dir / "vs.exr", WriteOptions{Layout::VStrip});
    writeEnvMap(cube, dir / "vs.hdr", WriteOptions{Layout::VStrip});
    const EnvMap a = readEnvMap(dir / "vs.exr");
    EXPECT_EQ(a.layout(), Layout::VStrip);
    EXPECT_EQ(a.storage().pixels(), cube.storage().pixels());
    EXPECT_EQ(readEnvMap(dir / "vs.hdr").layout(), Layout::VStrip);  // 1:6 by aspect
    // Forcing the OpenEXR layout reads the same texels with ImfEnvmap's flips.
    ReadOptions ro;
    ro.layout = Layout::ExrCube;
    const EnvMap b = readEnvMap(dir / "vs.exr", ro);
    EXPECT_EQ(b.layout(), Layout::ExrCube);
    EXPECT_EQ(b.grid(), Grid::Node);
    EXPECT_NE(b.storage().pixels(), cube.storage().pixels());
    // A forced layout that cannot fit the shape is an input error naming the file and the shapes.
    ro.layout = Layout::HCross;
    std::string msg;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "vs.exr", ro); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("vs.exr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("4N x 3N"), std::string::npos) << msg;
    // A forced grid wins over the tag.
    ReadOptions rg;
    rg.grid = Grid::Node;
    EXPECT_EQ(readEnvMap(dir / "vs.exr", rg).grid(), Grid::Node);
}

TEST(Io, SeparateFacesRoundTripForCubesAndParaboloids) {
    TempDir dir;
    const EnvMap cube = randomMap(Format::Cube, 8, 4, Grid::Cell, 0, 3, 17);
    const WriteReport rc = writeEnvMap(cube, dir / "c%.exr");
    ASSERT_EQ(rc.files.size(), 6u);
    for (const char* f : {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}) EXPECT_TRUE(fs::exists(dir / (std::string("c") + f + ".exr")));
    const EnvMap c = readEnvMap(dir / "c%.exr");
    EXPECT_EQ(c.format(), Format::Cube);
    EXPECT_EQ(c.layout(), Layout::Separate);
    EXPECT_EQ(c.storage().pixels(), cube.storage().pixels());

    const EnvMap par = randomMap(Format::Paraboloid, 8, 3, Grid::Cell, 0, 3, 18);
    writeEnvMap(par, dir / "p_%.exr");
    EXPECT_TRUE(fs::exists(dir / "p_front.exr"));
    EXPECT_TRUE(fs::exists(dir / "p_back.exr"));
    const EnvMap p = readEnvMap(dir / "p_%.exr");
    EXPECT_EQ(p.format(), Format::Paraboloid);
    EXPECT_EQ(p.storage().pixels(), par.storage().pixels());

    // exrenvmap-style split faces (layout exr with '%'): OpenEXR-oriented, node grid.
    const EnvMap node = randomMap(Format::Cube, 8, 3, Grid::Node, 0, 3, 19);
    writeEnvMap(node, dir / "e%.exr", WriteOptions{Layout::ExrCube});
    const Image strip = packLayout(node, Layout::ExrCube);
    const Image px = readImage(dir / "e+Y.exr");
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) ASSERT_EQ(px.at(x, y)[1], strip.at(x, 16 + y)[1]);
    const EnvMap e = readEnvMap(dir / "e%.exr");
    EXPECT_EQ(e.layout(), Layout::ExrCube);
    EXPECT_EQ(e.storage().pixels(), node.storage().pixels());
}

// ---------------------------------------------------------------------------------------------
// Atomic writes

TEST(Io, FailedWriteLeavesExistingOutputIntactAndNoTemporaries) {
    TempDir dir;
    // Faces go to d+X/f.png, d-X/f.png, ...; the folder for +Y is missing, so the third face
    // fails after two temporaries have been written.
    fs::create_directories(dir / "d+X");
    fs::create_directories(dir / "d-X");
    Image old(4, 4, 3, 0.25f);
    writeImage(old, dir / "d+X/f.png");
    const std::string before = readBytes(dir / "d+X/f.png");
    const EnvMap cube = randomMap(Format::Cube, 4, 3, Grid::Cell, 0, 1, 20);
    std::string msg;
    EXPECT_EQ(kindOf([&] { writeEnvMap(cube, dir / "d%/f.png"); }, &msg), Error::Kind::Output);
    EXPECT_NE(msg.find("d+Y"), std::string::npos) << msg;
    EXPECT_EQ(readBytes(dir / "d+X/f.png"), before);
    EXPECT_FALSE(fs::exists(dir / "d-X/f.png"));
    EXPECT_EQ(tempFilesIn(dir.path()), 0);

    // A single file: an unwritable request fails before anything is touched; a good one
    // replaces the file and leaves no temporary.
    writeImage(old, dir / "one.exr");
    const std::string oneBefore = readBytes(dir / "one.exr");
    EXPECT_EQ(kindOf([&] { writeEnvMap(randomMap(Format::Cube, 4, 3, Grid::Cell, 0, 1, 21), dir / "one.exr",
                                       WriteOptions{Layout::ExrCube}); }),
              Error::Kind::Usage);
    EXPECT_EQ(readBytes(dir / "one.exr"), oneBefore);
    EXPECT_EQ(kindOf([&] { writeImage(old, dir / "one.unknownext"); }), Error::Kind::Output);
    writeImage(Image(4, 4, 3, 0.75f), dir / "one.exr");
    EXPECT_NE(readBytes(dir / "one.exr"), oneBefore);
    EXPECT_EQ(tempFilesIn(dir.path()), 0);
    EXPECT_EQ(kindOf([&] { writeImage(old, dir / "missing-folder/x.exr"); }), Error::Kind::Output);
}

// ---------------------------------------------------------------------------------------------
// Bad inputs

TEST(Io, MissingTruncatedAndCorruptFilesAreInputErrorsNamingTheFile) {
    TempDir dir;
    std::string msg;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "nothing.exr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("nothing.exr"), std::string::npos);
    EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;

    writeEnvMap(randomMap(Format::LatLong, 256, 3, Grid::Cell, 0, 1, 22), dir / "full.exr");
    writeEnvMap(randomMap(Format::LatLong, 256, 3, Grid::Cell, 0, 1, 22), dir / "full.png");
    for (const char* name : {"full.exr", "full.png"}) {
        const std::string bytes = readBytes(dir / name);
        const std::string cut = std::string("cut_") + name;
        writeBytes(dir / cut, bytes.substr(0, bytes.size() / 2));
        EXPECT_EQ(kindOf([&] { readEnvMap(dir / cut); }, &msg), Error::Kind::Input) << name;
        EXPECT_NE(msg.find(cut), std::string::npos) << msg;
        // Corrupt: the header intact, the rest overwritten.
        std::string bad = bytes;
        for (std::size_t i = bytes.size() / 3; i < bytes.size(); ++i) bad[i] = char(i * 37);
        const std::string corrupt = std::string("bad_") + name;
        writeBytes(dir / corrupt, bad);
        EXPECT_EQ(kindOf([&] { readEnvMap(dir / corrupt); }, &msg), Error::Kind::Input) << name;
        EXPECT_NE(msg.find(corrupt), std::string::npos) << msg;
    }
    writeBytes(dir / "noise.exr", std::string(3000, '\x5a'));
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "noise.exr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("noise.exr"), std::string::npos) << msg;
    writeBytes(dir / "empty.png", "");
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "empty.png"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir.path().string()); }), Error::Kind::Input);  // a directory
}

TEST(Io, WrongAspectIsAnInputErrorListingExpectedShapes) {
    TempDir dir;
    writeImage(Image(30, 20, 3, 1.0f), dir / "odd.exr");
    std::string msg;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "odd.exr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("odd.exr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("30x20"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2N x N"), std::string::npos) << msg;
    ReadOptions ro;
    ro.format = Format::Cube;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "odd.exr", ro); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("4N x 3N"), std::string::npos) << msg;
    // Separate faces must be square and alike.
    writeImage(Image(4, 4, 3), dir / "f+X.exr");
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "f%.exr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("f-X.exr"), std::string::npos) << msg;  // the first missing face
}

TEST(Io, AbsurdHeaderSizesAreRefusedBeforeAllocation) {
    TempDir dir;
    // A Radiance header claiming 200000 x 200000 texels (4e10 > kMaxPixels), no pixel data.
    writeBytes(dir / "huge.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 200000 +X 200000\n");
    std::string msg;
    EXPECT_EQ(kindOf([&] { readEnvMap(dir / "huge.hdr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("huge.hdr"), std::string::npos) << msg;
    EXPECT_NE(msg.find("200000x200000"), std::string::npos) << msg;
}

TEST(Io, MoreThanFourChannelsTakeLeadingRgbaOrAreRefused) {
    TempDir dir;
    auto write = [&](const std::string& path, const std::vector<std::string>& names) {
        OIIO::ImageSpec spec(8, 4, int(names.size()), OIIO::TypeDesc::FLOAT);
        spec.channelnames = names;
        std::vector<float> px(std::size_t(8 * 4) * names.size());
        for (std::size_t i = 0; i < px.size(); ++i) px[i] = float(i % names.size());
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        out->close();
    };
    write(dir / "rgbaz.exr", {"R", "G", "B", "A", "Z"});
    const Image rgba = readImage(dir / "rgbaz.exr");
    ASSERT_EQ(rgba.channels(), 4);
    EXPECT_EQ(rgba.at(3, 2)[3], 3.0f);  // A
    write(dir / "aovs.exr", {"P.x", "P.y", "P.z", "N.x", "N.y"});
    std::string msg;
    EXPECT_EQ(kindOf([&] { readImage(dir / "aovs.exr"); }, &msg), Error::Kind::Input);
    EXPECT_NE(msg.find("N.x,N.y,P.x,P.y,P.z"), std::string::npos) << msg;  // named, by their layers
    EXPECT_NE(msg.find("every channel is in a layer"), std::string::npos) << msg;
    EXPECT_NE(msg.find("aovs.exr"), std::string::npos) << msg;
}

// The library carries its OpenColorIO config: with ENVMAP_OCIO_CONFIG unset and the working
// directory far from the source tree the colour spaces are there and an sRGB file decodes;
// ENVMAP_OCIO_CONFIG still names another config, and a broken one is an input error.
TEST(Io, OcioConfigIsBuiltInAndEnvironmentOverridesIt) {
    if (ocioConfigPath().empty()) GTEST_SKIP() << "OpenColorIO is not built in";
    TempDir dir;
    const char* saved = std::getenv("ENVMAP_OCIO_CONFIG");
    const std::string savedValue = saved ? saved : "";
    const fs::path savedCwd = fs::current_path();
    ::unsetenv("ENVMAP_OCIO_CONFIG");
    fs::current_path(dir.path());
    EXPECT_EQ(ocioConfigPath().find(ENVMAP_SOURCE_DIR), std::string::npos) << ocioConfigPath();
    const std::vector<std::string> spaces = colorspaces();
    EXPECT_NE(std::find(spaces.begin(), spaces.end(), "lin_rec2020"), spaces.end());
    Image grey(1, 1, 3);
    for (int c = 0; c < 3; ++c) grey.data()[c] = 0.2158605f;  // sRGB code 128: ((128/255 + 0.055) / 1.055)^2.4
    writeImage(grey, "grey.png");
    EXPECT_NEAR(readImage("grey.png", "raw").data()[0], 128.0 / 255.0, 1e-7);

    const std::string source = std::string(ENVMAP_SOURCE_DIR) + "/data/ocio/config.ocio";
    ::setenv("ENVMAP_OCIO_CONFIG", source.c_str(), 1);
    EXPECT_EQ(ocioConfigPath(), source);
    EXPECT_EQ(colorspaces(), spaces);
    std::ofstream(dir / "broken.ocio") << "not a config\n";
    ::setenv("ENVMAP_OCIO_CONFIG", (dir / "broken.ocio").c_str(), 1);
    try {
        (void)colorspaces();
        ADD_FAILURE() << "a broken config was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
    }

    fs::current_path(savedCwd);
    if (saved) ::setenv("ENVMAP_OCIO_CONFIG", savedValue.c_str(), 1);
    else ::unsetenv("ENVMAP_OCIO_CONFIG");
}

// A set of files (one per face) is replaced as a whole: when a rename in the middle fails, the
// faces renamed before it get their earlier contents back and no temporary or backup is left.
TEST(WriteSet, AFailedRenameRestoresTheFilesRenamedBeforeIt) {
    TempDir dir;
    std::vector<std::string> names, before;
    for (int i = 0; i < 6; ++i) {
        names.push_back(dir / ("face" + std::to_string(i) + ".exr"));
        if (i != 2) writeImage(Image(4, 4, 3, 0.25f), names.back());  // face 2 did not exist
        before.push_back(readBytes(names.back()));
    }
    WriteReport report;
    std::vector<io::PendingFile> pending;
    for (const auto& n : names) pending.push_back(io::writeTemp(Image(8, 8, 3, 0.75f), n, {}, {}, report));
    fs::remove(pending[4].temp);  // the fifth rename fails
    EXPECT_THROW(io::commit(pending), Error);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(readBytes(names[std::size_t(i)]), before[std::size_t(i)]) << names[std::size_t(i)];
    EXPECT_FALSE(fs::exists(names[2]));
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}
