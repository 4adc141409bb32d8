// Conventions (convention.h): the table is well formed, a direction map converted into each
// convention holds the convention's texel directions, a file in a convention reads back as
// itself, and conversions between conventions of one format are texel permutations (bit for
// bit with the nearest filter) wherever the relabelling maps the format's texel grid onto
// itself.
#include <envmap/convention.h>
#include <envmap/convert.h>
#include <envmap/gpu.h>
#include <envmap/ibl.h>
#include <envmap/io.h>

#include "support/cli_run.h"
#include "support/directions.h"

#include <gtest/gtest.h>

#include <iostream>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>

namespace {

using namespace envmap;

EnvMap directions(Format f, int size, Grid g = Grid::Cell) { return test::directionMap(f, size, g); }

EnvMap into(const EnvMap& src, Convention c, Filter filter = Filter::Nearest) {
    ConvertOptions o;
    o.to = src.format();
    o.size = src.size();
    o.grid = src.grid();
    o.filter = filter;
    o.convention = c;
    return convert(src, o);
}

bool sameTexels(const EnvMap& a, const EnvMap& b) { return test::sameTexelsInDomain(a, b); }

// Whether the relabelling `m` (a signed permutation) moves every texel centre of a map of
// `format` at `size` onto a texel centre: then converting through it is a permutation.
bool permutesTexels(Format format, int size, const Mat3d& m) {
    const EnvMap probe(format, size, 1);
    for (int f = 0; f < probe.faceCount(); ++f)
        for (int y = 0; y < probe.faceHeight(); ++y)
            for (int x = 0; x < probe.faceWidth(); ++x) {
                if (!probe.texelInDomain(f, x, y)) continue;
                const Vec3d d = m * faceToDirection(format, f, (x + 0.5) / probe.faceWidth(), (y + 0.5) / probe.faceHeight());
                const FaceUV<double> t = directionToFace(format, d);
                const double tx = t.u * probe.faceWidth() - 0.5, ty = t.v * probe.faceHeight() - 0.5;
                if (std::abs(tx - std::round(tx)) > 1e-6 || std::abs(ty - std::round(ty)) > 1e-6) return false;
            }
    return true;
}

// The size each format is tested at: lat-long widths divisible by 4 (a quarter turn about +Y
// is then a shift by whole columns), even edges elsewhere.
int sizeOf(Format f) { return f == Format::LatLong ? 64 : 16; }

TEST(Convention, TheTableHasEveryConventionOnceWithSignedPermutationsAndItsNames) {
    std::set<Convention> seen;
    for (const ConventionFacts& c : conventions()) {
        SCOPED_TRACE(std::string(modeName(c.id)));
        EXPECT_TRUE(seen.insert(c.id).second);
        EXPECT_EQ(&conventionFacts(c.id), &c);
        EXPECT_EQ(parseMode<Convention>(modeName(c.id)), c.id);
        EXPECT_FALSE(c.source.empty());
        EXPECT_FALSE(c.formats.empty());
        for (const Axes& a : {c.world}) {
            const Mat3d m = a.matrix();
            EXPECT_EQ(glm::transpose(m) * m, Mat3d(1.0)) << a.text();
            // The handedness the table states is the world matrix's determinant's sign.
            EXPECT_EQ(glm::determinant(m) > 0, c.rightHanded) << a.text();
        }
        std::set<Format> formats;
        for (const ConventionFormat& r : c.formats) {
            EXPECT_TRUE(formats.insert(r.format).second) << toString(r.format);
            const Mat3d m = r.texel.matrix();
            EXPECT_EQ(glm::transpose(m) * m, Mat3d(1.0)) << r.texel.text();
            EXPECT_EQ(conventionFormat(c.id, r.format), &r);
            if (r.layout != Layout::Auto) {
                EXPECT_TRUE(layoutValidFor(r.format, r.layout));
            }
            // One convention into itself is no rotation at all (so a copy).
            EXPECT_EQ(conventionRotation(c.id, r.format, c.id, r.format), Mat3d(1.0));
        }
    }
    EXPECT_EQ(seen.size(), std::size_t(Convention::Pbrt) + 1);
    const Axes zyx{{3, 2, -1}};
    EXPECT_EQ(zyx.text(), "(z, y, -x)");
    EXPECT_EQ(zyx.matrix() * Vec3d(1, 2, 3), Vec3d(3, 2, -1));
    EXPECT_EQ(parseMode<Convention>("Vulkan"), Convention::OpenGlKtx);
    EXPECT_FALSE(parseMode<Convention>("three.js").has_value());  // '.' is not ignored
    EXPECT_EQ(parseMode<Convention>("threejs"), Convention::Three);
}

TEST(Convention, AFormatAConventionDoesNotDefineIsAUsageError) {
    const EnvMap src = directions(Format::LatLong, 64);
    ConvertOptions o;
    o.to = Format::Cube;
    o.convention = Convention::Pbrt;
    try {
        convert(src, o);
        FAIL() << "pbrt has no cube maps";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Usage);
        EXPECT_NE(std::string(e.what()).find("convention pbrt defines no cube maps (it has: octahedral-equal-area, latlong)"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(outputTarget(Format::LatLong, "x.exr", Layout::Auto, std::nullopt, Convention::Unreal), Error);
}

// A direction map converted into a convention holds at each texel the direction the
// convention's reader sees there: T p for the texel whose own direction is p.
TEST(Convention, ADirectionMapConvertedIntoEachConventionHoldsItsTexelDirections) {
    for (const ConventionFacts& c : conventions())
        for (const ConventionFormat& r : c.formats) {
            SCOPED_TRACE(std::string(modeName(c.id)) + " " + std::string(toString(r.format)));
            const EnvMap src = directions(r.format, sizeOf(r.format));
            const Mat3d t = r.texel.matrix();
            const bool exact = permutesTexels(r.format, src.size(), t);
            const EnvMap got = into(src, c.id, exact ? Filter::Nearest : Filter::Bilinear);
            EXPECT_EQ(got.convention(), c.id);
            // inConvention takes the same filter: the map and back are the map.
            EXPECT_TRUE(!exact || sameTexels(inConvention(inConvention(src, c.id), Convention::OpenGl), src));
            EXPECT_EQ(inConvention(src, c.id).convention(), c.id);
            double worst = 0;
            for (int f = 0; f < got.faceCount(); ++f)
                for (int y = 0; y < got.faceHeight(); ++y)
                    for (int x = 0; x < got.faceWidth(); ++x) {
                        if (!got.texelInDomain(f, x, y)) continue;
                        const Vec3d want = t * Vec3d(src.face(f).at(x, y)[0], src.face(f).at(x, y)[1], src.face(f).at(x, y)[2]);
                        const float* g = got.face(f).at(x, y);
                        worst = std::max(worst, glm::length(Vec3d(g[0], g[1], g[2]) - want));
                    }
            // A permutation moves the texels (the nearest filter); another unfolding (ffmpeg's
            // octahedron) is resampled within a texel (bilinear).
            EXPECT_LT(worst, exact ? 1e-6 : 0.35);
        }
}

// Written to a file and read back, a map in a convention is itself: its envmap:convention tag
// (or the option) says so, and converting it into the same convention copies it.
TEST(Convention, AFileInAConventionReadsBackAsItselfAndConvertsToItselfAsACopy) {
    envmap::test::TempDir dir;
    for (const ConventionFacts& c : conventions())
        for (const ConventionFormat& r : c.formats) {
            SCOPED_TRACE(std::string(modeName(c.id)) + " " + std::string(toString(r.format)));
            const EnvMap m = into(directions(r.format, sizeOf(r.format), c.grid.value_or(Grid::Cell)), c.id);
            const std::string path = dir / (std::string(modeName(c.id)) + "_" + std::string(toString(r.format)) + ".exr");
            const OutputTarget target = outputTarget(r.format, path, Layout::Auto, m.grid(), c.id);
            WriteOptions wo;
            wo.layout = target.layout;
            writeEnvMap(m, path, wo);
            for (bool tagged : {true, false}) {
                ReadOptions ro;
                ro.format = r.format;
                if (!tagged) ro.convention = c.id;
                FileInfo fi;
                const EnvMap back = readEnvMap(path, ro, &fi);
                EXPECT_EQ(back.convention(), c.id);
                EXPECT_EQ(fi.decided.convention, c.id == Convention::OpenGl && tagged ? Decision::Default
                                                 : tagged                           ? Decision::Tag
                                                                                    : Decision::Option);
                ASSERT_TRUE(sameTexels(back, m));
                ConvertStats st;
                ConvertOptions o;
                o.to = r.format;
                o.grid = back.grid();
                o.convention = c.id;
                const EnvMap again = convert(back, o, &st);
                EXPECT_TRUE(st.copied);
                EXPECT_TRUE(sameTexels(again, m));
            }
        }
}

// Between every pair of conventions that share a format: the conversion there and back is the
// map itself, bit for bit with the nearest filter (inConvention's choice), and the same map
// whichever way it went
// (opengl -> A -> B is opengl -> B), wherever the relabelling permutes the texel grid; the
// pairs where it does not (ffmpeg's octahedron against the others: another unfolding) are
// counted, and are exactly those.
TEST(Convention, RoundTripsBetweenEveryPairOfConventionsAreExact) {
    int pairs = 0, resampled = 0;
    for (const ConventionFacts& a : conventions())
        for (const ConventionFacts& b : conventions())
            for (const ConventionFormat& ra : a.formats) {
                const ConventionFormat* rb = conventionFormat(b.id, ra.format);
                if (!rb) continue;
                SCOPED_TRACE(std::string(modeName(a.id)) + " -> " + std::string(modeName(b.id)) + ", " +
                             std::string(toString(ra.format)));
                const EnvMap src = directions(ra.format, sizeOf(ra.format));
                const EnvMap inA = into(src, a.id), inB = into(src, b.id);
                const EnvMap ab = into(inA, b.id);
                const EnvMap aba = into(ab, a.id);
                ++pairs;
                const bool permutation =
                    permutesTexels(ra.format, src.size(), glm::transpose(rb->texel.matrix()) * ra.texel.matrix()) &&
                    permutesTexels(ra.format, src.size(), ra.texel.matrix()) && permutesTexels(ra.format, src.size(), rb->texel.matrix());
                if (!permutation) {
                    ++resampled;
                    EXPECT_TRUE(ra.format == Format::Octahedral && (a.id == Convention::Ffmpeg || b.id == Convention::Ffmpeg));
                    continue;
                }
                EXPECT_TRUE(sameTexels(aba, inA));
                EXPECT_TRUE(sameTexels(ab, inB));
                EXPECT_TRUE(sameTexels(inConvention(inA, b.id), inB));
            }
    std::cout << "[ pairs ] " << pairs << " (convention, convention, format) pairs, " << resampled
              << " of them through ffmpeg's octahedral unfolding\n";
    EXPECT_GT(pairs, 100);
}

TEST(Convention, TheOutputTargetTakesTheConventionsLayoutGridAndNames) {
    EXPECT_EQ(outputTarget(Format::Cube, "c.exr", Layout::Auto, std::nullopt, Convention::Ffmpeg).layout, Layout::HStrip);
    EXPECT_EQ(outputTarget(Format::Cube, "c.exr", Layout::Auto, std::nullopt, Convention::Ffmpeg).grid, Grid::Cell);
    EXPECT_EQ(outputTarget(Format::Cube, "c.exr", Layout::VCross, std::nullopt, Convention::Ffmpeg).layout, Layout::VCross);
    EXPECT_EQ(outputTarget(Format::Eac, "e.png", Layout::Auto, std::nullopt, Convention::Ffmpeg).layout, Layout::Eac3x2);
    EXPECT_EQ(outputTarget(Format::LatLong, "l.exr", Layout::Auto, std::nullopt, Convention::OpenGl).grid, Grid::Node);
    EXPECT_EQ(outputTarget(Format::LatLong, "l.exr", Layout::Auto, std::nullopt, Convention::Three).grid, Grid::Cell);
    EXPECT_EQ(outputTarget(Format::LatLong, "l.png", Layout::Auto, std::nullopt, Convention::OpenExr).grid, Grid::Node);
    EXPECT_EQ(outputTarget(Format::Cube, "c.png", Layout::Auto, std::nullopt, Convention::OpenExr).layout, Layout::ExrCube);
    EXPECT_EQ(outputTarget(Format::Cube, "c.exr", Layout::Auto, std::nullopt, Convention::Three).layout, Layout::HCross);
    EXPECT_EQ(outputTarget(Format::Cube, "c_%.png", Layout::Auto, std::nullopt, Convention::Three).faceNaming, FaceNaming::Short);
    EXPECT_EQ(outputTarget(Format::Cube, "c_%.png", Layout::Auto, std::nullopt, Convention::Ffmpeg).layout, Layout::Separate);
}

}  // namespace

namespace {

// The GPU path folds the conventions into its rotation as the CPU path does: the nearest filter
// through a relabelling that permutes texels gives the CPU's texels.
TEST(Convention, TheGpuPathAppliesTheConventionsAsTheCpuDoes) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    const EnvMap src = directions(Format::Cube, 16);
    for (Convention c : {Convention::Three, Convention::Unreal, Convention::Direct3d}) {
        SCOPED_TRACE(std::string(modeName(c)));
        ConvertOptions o;
        o.to = Format::Cube;
        o.size = 16;
        o.filter = Filter::Nearest;
        o.convention = c;
        const EnvMap cpu = convert(src, o), gpu = convertGpu(src, o);
        EXPECT_EQ(gpu.convention(), c);
        double worst = 0;
        for (std::size_t i = 0; i < cpu.storage().pixels().size(); ++i)
            worst = std::max(worst, double(std::abs(cpu.storage().pixels()[i] - gpu.storage().pixels()[i])));
        EXPECT_LT(worst, 1e-6);
        EXPECT_FALSE(sameTexels(cpu, src));
    }
}

}  // namespace

namespace {

// The IBL functions work in libenvmap's frame whatever the source's convention: the SH of a
// map stored for three.js or Unreal are the opengl map's, and so is its irradiance cube (the
// source is resampled into a cube through the convention, to float rounding).
TEST(Convention, IblResultsAreInLibenvmapsFrameWhateverTheSourcesConvention) {
    EnvMap src = directions(Format::LatLong, 64);
    for (float& v : src.storage().pixels()) v = 0.5f * (v + 1.0f) + 0.25f * v * v;  // positive, not symmetric
    const ShCoefficients want = projectSh(src);
    const EnvMap irradiance = irradianceCube(src);
    for (Convention c : {Convention::Three, Convention::Unity, Convention::Blender}) {
        SCOPED_TRACE(std::string(modeName(c)));
        const EnvMap stored = inConvention(src, c);
        ASSERT_FALSE(sameTexels(stored, src));
        const ShCoefficients got = projectSh(stored);
        for (int k = 0; k < 9; ++k) EXPECT_LT(glm::length(got.c[std::size_t(k)] - want.c[std::size_t(k)]), 1e-9) << k;
        const EnvMap e = irradianceCube(stored);
        double worst = 0;
        for (std::size_t i = 0; i < e.storage().pixels().size(); ++i)
            worst = std::max(worst, double(std::abs(e.storage().pixels()[i] - irradiance.storage().pixels()[i])));
        EXPECT_LT(worst, 1e-4);
    }
}

}  // namespace
