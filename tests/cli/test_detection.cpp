// How `envmap` decided what an input holds (info and --json say it: option, tag, OpenEXR's
// envmap attribute, file name, aspect ratio, default), the warning for a guess from the
// aspect ratio, conversions to the input's own format, size and grid as copies (and a grid
// change said), and the face namings of one file per face.
#include "support/cli_run.h"

#include <envmap/io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>

using namespace envmap;
namespace fs = std::filesystem;

namespace {

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

using test::q;
using test::Result;
using test::TempDir;
constexpr auto envmapRun = test::runEnvmap;

// An image of w x h x 3 with distinct values (none repeats along a row or column).
Image ramp(int w, int h, float salt = 0.0f) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 3; ++k) img.at(x, y)[k] = 0.01f * float(x) + 0.37f * float(y) + 0.11f * float(k) + salt;
    return img;
}

nlohmann::json infoJson(const std::string& args, const TempDir& dir) {
    const Result r = envmapRun("info " + args + " --json", dir);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}

void expectDecided(const nlohmann::json& j, const char* format, const char* layout, const char* grid) {
    const auto& d = j.at("decided");
    EXPECT_EQ(d.at("format"), format) << j.dump(1);
    EXPECT_EQ(d.at("layout"), layout) << j.dump(1);
    EXPECT_EQ(d.at("grid"), grid) << j.dump(1);
}

bool samePixels(const Image& a, const Image& b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(float)) == 0;
}

}  // namespace

// Each source of a decision, as info --json and info's text report it.
TEST(Detection, InfoSaysHowFormatLayoutAndGridWereDecided) {
    TempDir dir;
    // libenvmap's own tags.
    const std::string tagged = dir / "tagged.exr";
    writeEnvMap(EnvMap(Format::LatLong, 16, 3, Grid::Cell), tagged);
    expectDecided(infoJson(q(tagged), dir), "tag", "tag", "tag");
    // A node-grid lat-long EXR carries both the tags and OpenEXR's attribute: the tags decide.
    const std::string both = dir / "both.exr";
    writeEnvMap(EnvMap(Format::LatLong, 16, 3, Grid::Node), both);
    expectDecided(infoJson(q(both), dir), "tag", "tag", "tag");
    // OpenEXR's envmap attribute alone (as exrenvmap writes it).
    const std::string attr = dir / "attr.exr";
    writeImage(ramp(16, 8), attr, {}, {{"textureformat", "LatLong Environment"}});
    const auto ja = infoJson(q(attr), dir);
    expectDecided(ja, "envmap-attribute", "envmap-attribute", "envmap-attribute");
    EXPECT_EQ(ja.at("grid"), "node");
    EXPECT_TRUE(ja.at("warnings").empty()) << ja.dump(1);
    // An untagged 2:1 image: a guess from its shape, the grid by default.
    const std::string plain = dir / "plain.exr";
    writeImage(ramp(16, 8), plain);
    const auto jp = infoJson(q(plain), dir);
    expectDecided(jp, "aspect-ratio", "aspect-ratio", "default");
    EXPECT_TRUE(jp.at("decided").at("face_naming").is_null());
    const Result text = envmapRun("info " + q(plain), dir);
    ASSERT_EQ(text.code, 0) << text.err;
    EXPECT_NE(text.out.find("  decided:  format by aspect ratio (2:1), layout by aspect ratio, grid default (cell)\n"),
              std::string::npos)
        << text.out;
    // The same for an untagged 2:1 PNG (OpenImageIO's reader).
    const std::string png = dir / "plain.png";
    writeImage(ramp(16, 8), png);
    const auto jpng = infoJson(q(png), dir);
    expectDecided(jpng, "aspect-ratio", "aspect-ratio", "default");
    EXPECT_EQ(jpng.at("format"), "latlong");
    ASSERT_EQ(jpng.at("warnings").size(), 1u) << jpng.dump(1);
    // Options.
    const auto jo = infoJson(q(plain) + " --from latlong --in-grid node", dir);
    expectDecided(jo, "option", "aspect-ratio", "option");
    EXPECT_TRUE(jo.at("warnings").empty()) << jo.dump(1);
    // --in-layout single names no format (several formats are one image): the tag decides it.
    expectDecided(infoJson(q(tagged) + " --in-layout single", dir), "tag", "option", "tag");
    const Result otext = envmapRun("info " + q(plain) + " --from latlong --in-grid node", dir);
    EXPECT_NE(otext.out.find("decided:  format by --from, layout by aspect ratio, grid by --in-grid\n"), std::string::npos)
        << otext.out;
    // One file per face without tags: the file names decide, in the naming found.
    const std::string faces = dir / "f_%.exr";
    for (const char* n : {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}) writeImage(ramp(8, 8), dir / ("f_" + std::string(n) + ".exr"));
    const auto jf = infoJson(q(faces), dir);
    expectDecided(jf, "file-name", "file-name", "default");
    EXPECT_EQ(jf.at("format"), "cube");
    EXPECT_EQ(jf.at("decided").at("face_naming"), "signed");
    EXPECT_NE(envmapRun("info " + q(faces), dir).out.find("format by file name ('%'), layout by file name ('%'), grid "
                                                          "default (cell), face names signed"),
              std::string::npos);
    // Tagged faces: their tags decide the format and grid; the '%' the layout.
    writeEnvMap(EnvMap(Format::Cube, 8, 3, Grid::Cell), dir / "t_%.exr");
    expectDecided(infoJson(q(dir / "t_%.exr"), dir), "tag", "file-name", "tag");
}

// A guess from the aspect ratio warns once, naming --from and --in-layout; --quiet keeps it
// off stderr and --json still lists it; convert's input object says the same as info.
TEST(Detection, AspectRatioGuessWarns) {
    TempDir dir;
    const std::string plain = dir / "plain.exr";
    writeImage(ramp(16, 8), plain);
    const Result loud = envmapRun("info " + q(plain), dir);
    ASSERT_EQ(loud.code, 0) << loud.err;
    EXPECT_NE(loud.err.find("envmap: warning: " + plain + ": no option, tag or envmap attribute says what it holds; read "
                            "as a latlong map (layout single) from its 2:1 shape; --from and --in-layout say otherwise\n"),
              std::string::npos)
        << loud.err;
    const Result quiet = envmapRun("info " + q(plain) + " --json -q", dir);
    ASSERT_EQ(quiet.code, 0) << quiet.err;
    EXPECT_EQ(quiet.err, "");
    const auto w = nlohmann::json::parse(quiet.out).at("warnings");
    ASSERT_EQ(w.size(), 1u) << quiet.out;
    EXPECT_NE(w[0].get<std::string>().find("--from and --in-layout"), std::string::npos);
    // preview warns alike.
    const Result pv = envmapRun("preview " + q(plain) + " " + q(dir / "p.exr") + " --size 8 --device cpu", dir);
    ASSERT_EQ(pv.code, 0) << pv.err;
    EXPECT_NE(pv.err.find("--from and --in-layout say otherwise"), std::string::npos) << pv.err;
    // convert: the same warning and the input's decisions; no warning for a tagged input
    // (libenvmap's OpenEXR cube carries both its tags and the envmap attribute: the tags decide).
    const Result c = envmapRun("convert " + q(plain) + " " + q(dir / "c.exr") + " --to cube --size 4 --json", dir);
    ASSERT_EQ(c.code, 0) << c.err;
    const auto jc = nlohmann::json::parse(c.out);
    expectDecided(jc.at("input"), "aspect-ratio", "aspect-ratio", "default");
    ASSERT_EQ(jc.at("warnings").size(), 1u) << c.out;
    EXPECT_NE(c.err.find("--from and --in-layout say otherwise"), std::string::npos) << c.err;
    const Result t = envmapRun("convert " + q(dir / "c.exr") + " " + q(dir / "l.exr") + " --to latlong --size 8 --json", dir);
    ASSERT_EQ(t.code, 0) << t.err;
    const auto jt = nlohmann::json::parse(t.out);
    expectDecided(jt.at("input"), "tag", "tag", "tag");
    EXPECT_TRUE(jt.at("warnings").empty()) << t.out;
}

// The input's own format, size and grid: the output's texels are the input's, bit for bit,
// with every filter. An untagged lat-long EXR is read on the cell grid, and a lat-long EXR is
// written on OpenEXR's node grid: that conversion resamples and says so, and --grid cell
// copies.
TEST(Detection, SameFormatSizeAndGridIsACopyAndAGridChangeIsSaid) {
    TempDir dir;
    const std::string tagged = dir / "tagged.exr", same = dir / "same.exr";
    {
        EnvMap m(Format::LatLong, 32, 3, Grid::Node);
        const Image r = ramp(32, 16);
        std::memcpy(m.storage().data(), r.pixels().data(), r.pixels().size() * sizeof(float));
        writeEnvMap(m, tagged);
    }
    for (const char* filter : {"nearest", "bilinear", "bicubic", "area"}) {
        const Result r = envmapRun("convert " + q(tagged) + " " + q(same) + " --to latlong --json --filter " + filter, dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j.at("copied").get<bool>()) << filter;
        EXPECT_TRUE(j.at("warnings").empty()) << r.out;
        EXPECT_TRUE(samePixels(readImage(tagged), readImage(same))) << filter;
    }
    // A cube in OpenEXR's layout, to the same file layout.
    const std::string cube = dir / "cube.exr";
    ASSERT_EQ(envmapRun("convert " + q(tagged) + " " + q(cube) + " --to cube --size 8 -q", dir).code, 0);
    const Result rc = envmapRun("convert " + q(cube) + " " + q(dir / "cube2.exr") + " --to cube --json", dir);
    ASSERT_EQ(rc.code, 0) << rc.err;
    EXPECT_TRUE(nlohmann::json::parse(rc.out).at("copied").get<bool>());
    EXPECT_TRUE(samePixels(readImage(cube), readImage(dir / "cube2.exr")));

    // Untagged (cell) to a lat-long EXR (node): resampled, with a warning naming --grid.
    const std::string plain = dir / "plain.exr";
    writeImage(ramp(32, 16), plain);
    const Result g = envmapRun("convert " + q(plain) + " " + q(same) + " --to latlong --from latlong --json", dir);
    ASSERT_EQ(g.code, 0) << g.err;
    const auto jg = nlohmann::json::parse(g.out);
    EXPECT_FALSE(jg.at("copied").get<bool>());
    EXPECT_EQ(jg.at("output").at("grid"), "node");
    ASSERT_EQ(jg.at("warnings").size(), 1u) << g.out;
    EXPECT_NE(jg.at("warnings")[0].get<std::string>().find(
                  "the texel grid changes from cell (" + plain + ") to node (" + same + "): resampled; --grid cell keeps the texels"),
              std::string::npos)
        << g.out;
    EXPECT_NE(g.err.find("--grid cell keeps the texels"), std::string::npos) << g.err;
    EXPECT_FALSE(samePixels(readImage(plain), readImage(same)));
    const Result k = envmapRun("convert " + q(plain) + " " + q(same) + " --to latlong --from latlong --grid cell --json", dir);
    ASSERT_EQ(k.code, 0) << k.err;
    const auto jk = nlohmann::json::parse(k.out);
    EXPECT_TRUE(jk.at("copied").get<bool>());
    EXPECT_TRUE(jk.at("warnings").empty()) << k.out;
    EXPECT_TRUE(samePixels(readImage(plain), readImage(same)));
    // Another size resamples without a word about the grid.
    const Result s = envmapRun("convert " + q(plain) + " " + q(same) + " --to latlong --from latlong --size 16 --json", dir);
    ASSERT_EQ(s.code, 0) << s.err;
    EXPECT_TRUE(nlohmann::json::parse(s.out).at("warnings").empty()) << s.out;
}

// --face-names writes each naming; reading a '%' pattern finds whichever exists, and refuses
// when two do.
TEST(Detection, FaceNamesForSeparateFiles) {
    TempDir dir;
    const std::string src = dir / "src.exr";
    // On the cell grid (an hcross in .exr), so that every separate write below is a copy.
    ASSERT_EQ(envmapRun("convert " + q(kSample) + " " + q(src) + " --to cube --size 8 --grid cell -q", dir).code, 0);
    struct Naming {
        const char* name;
        std::vector<std::string> faces;
    };
    const std::vector<Naming> namings{{"signed", {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}},
                                      {"short", {"px", "nx", "py", "ny", "pz", "nz"}},
                                      {"long", {"posx", "negx", "posy", "negy", "posz", "negz"}},
                                      {"words", {"right", "left", "top", "bottom", "front", "back"}}};
    for (const Naming& n : namings) {
        const std::string sub = dir / n.name;
        fs::create_directories(sub);
        const std::string pattern = sub + "/sky_%.exr";
        const Result w = envmapRun("convert " + q(src) + " " + q(pattern) + " --to cube --face-names " + n.name + " --json", dir);
        ASSERT_EQ(w.code, 0) << n.name << "\n" << w.err;
        EXPECT_TRUE(nlohmann::json::parse(w.out).at("copied").get<bool>()) << n.name;
        std::vector<std::string> want;
        for (const auto& f : n.faces) want.push_back(sub + "/sky_" + f + ".exr");
        EXPECT_EQ(nlohmann::json::parse(w.out).at("output").at("files").get<std::vector<std::string>>(), want) << n.name;
        // Read back from the pattern: the naming is found, the faces are the signed ones.
        const auto j = infoJson(q(pattern), dir);
        EXPECT_EQ(j.at("format"), "cube") << n.name;
        EXPECT_EQ(j.at("layout"), "separate") << n.name;
        EXPECT_EQ(j.at("decided").at("face_naming"), n.name);
        EXPECT_TRUE(j.at("warnings").empty()) << j.dump(1);
        for (std::size_t i = 0; i < 6; ++i)
            EXPECT_TRUE(samePixels(readImage(want[i]), readImage(dir / ("signed/sky_" + namings[0].faces[i] + ".exr"))))
                << n.name << " " << n.faces[i];
    }
    // Untagged faces named in words: the cube's (a paraboloid's front and back are among them).
    const std::string words = dir / "w_%.exr";
    for (const char* f : {"right", "left", "top", "bottom", "front", "back"}) writeImage(ramp(4, 4), dir / ("w_" + std::string(f) + ".exr"));
    const auto jw = infoJson(q(words), dir);
    EXPECT_EQ(jw.at("format"), "cube");
    expectDecided(jw, "file-name", "file-name", "default");
    EXPECT_EQ(jw.at("decided").at("face_naming"), "words");
    // Front and back alone are a paraboloid, whose names are the same in every naming.
    const std::string dp = dir / "p_%.exr";
    for (const char* f : {"front", "back"}) writeImage(ramp(4, 4), dir / ("p_" + std::string(f) + ".exr"));
    const auto jd = infoJson(q(dp), dir);
    EXPECT_EQ(jd.at("format"), "paraboloid");
    EXPECT_TRUE(jd.at("decided").at("face_naming").is_null());
    // Five of the words with one missing: a cube whose missing face is named, not a paraboloid;
    // --from paraboloid reads the pair.
    fs::remove(dir / "w_top.exr");
    const Result five = envmapRun("info " + q(words), dir);
    EXPECT_EQ(five.code, 3) << five.err;
    EXPECT_NE(five.err.find(dir / "w_top.exr"), std::string::npos) << five.err;
    EXPECT_EQ(infoJson(q(words) + " --from paraboloid", dir).at("format"), "paraboloid");
    // Two namings side by side: refused, naming both.
    const std::string two = dir / "two_%.exr";
    ASSERT_EQ(envmapRun("convert " + q(src) + " " + q(two) + " --to cube -q", dir).code, 0);
    ASSERT_EQ(envmapRun("convert " + q(src) + " " + q(two) + " --to cube --face-names short -q", dir).code, 0);
    const Result both = envmapRun("info " + q(two), dir);
    EXPECT_EQ(both.code, 3) << both.err;
    EXPECT_NE(both.err.find("face files of two namings exist"), std::string::npos) << both.err;
    EXPECT_NE(both.err.find(dir / "two_+X.exr"), std::string::npos) << both.err;
    EXPECT_NE(both.err.find(dir / "two_px.exr"), std::string::npos) << both.err;
    // --face-names without effect: usage errors.
    for (const std::string& args :
         {"convert " + q(src) + " " + q(dir / "one.exr") + " --to cube --face-names short",
          "convert " + q(src) + " " + q(dir / "dp_%.exr") + " --to paraboloid --size 4 --face-names words",
          "convert " + q(src) + " " + q(dir / "x_%.exr") + " --to cube --face-names sideways"}) {
        const Result r = envmapRun(args, dir);
        EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
        EXPECT_NE(r.err.find("--face-names"), std::string::npos) << r.err;
    }
}
