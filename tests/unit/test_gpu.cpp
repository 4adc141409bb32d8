// GPU back-end: the headless context, the GLSL mappings against the C++ ones, GPU against
// CPU conversion, shader error reporting, and that CPU work never loads a GL driver.
// Tests that need a context GTEST_SKIP with the reason when none can be made (on Mesa
// machines llvmpipe through EGL_MESA_platform_surfaceless must work).
#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/features.h"
#include "envmap/gpu.h"
#include "envmap/ibl.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"
#include "envmap/sampler.h"
#include <envmap/formats.h>

#ifdef ENVMAP_HAS_GL
#include "gl/context.h"
#include "shared_constants.h"
#include "support/gpu_probe.h"
#endif

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace envmap {
namespace {

#define REQUIRE_GPU()                                                                  \
    do {                                                                               \
        if (!gpuAvailable()) { GTEST_SKIP() << "no GPU context: " << gpuInfo().reason; } \
    } while (0)

constexpr auto kFormats = kAllFormats;  // every format of the registry

// Shared objects of any GL driver stack. libGLX and libGLdispatch are not listed: Debian's
// OpenImageIO links them (through OpenCV), so every process using the library maps them.
const char* const kDriverLibs[] = {"libEGL", "libGL.so", "libGLESv", "libOpenGL", "_dri.so",
                                   "libglapi", "libgallium", "libnvidia-", "libcuda"};

std::string mappedDriverLib() {
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line))
        for (const char* lib : kDriverLibs)
            if (line.find(lib) != std::string::npos) return line.substr(line.find('/') == std::string::npos ? 0 : line.find('/'));
    return "";
}

// A source with per-texel noise on a smooth field: every texel differs from its neighbours,
// so a lookup that picks a different texel or weight shows up.
EnvMap noisyMap(Format f, int size, int channels, Grid grid = Grid::Cell) {
    EnvMap m(f, size, channels, grid);
    std::uint32_t h = 2166136261u;
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d d = faceToDirection(f, face, gridCentre<double>(grid, x, m.faceWidth()),
                                                gridCentre<double>(grid, y, m.faceHeight()));
                float* p = m.face(face).at(x, y);
                for (int k = 0; k < channels; ++k) {
                    h = (h ^ (std::uint32_t(x) * 73856093u ^ std::uint32_t(y) * 19349663u ^ std::uint32_t(face) * 83492791u ^ std::uint32_t(k))) * 16777619u;
                    p[k] = float(1.0 + 0.4 * d.x + 0.2 * d.y * d.z + 0.1 * k) + float(h % 1000) * 5e-4f;
                }
            }
    return m;
}

// --- No driver for CPU work (run in a fresh process: this one may already have a context).

TEST(GpuLoadingChild, CpuWorkMapsNoGlDriver) {
    if (!std::getenv("ENVMAP_TEST_CHILD")) GTEST_SKIP() << "run as a child process by GpuLoading.CpuConversionLoadsNoGlDriver";
    ASSERT_EQ(mappedDriverLib(), "") << "a GL driver was mapped before any work";
    ConvertOptions o;
    o.to = Format::LatLong;
    o.size = 64;
    const EnvMap dst = convert(noisyMap(Format::Cube, 16, 3), o);
    ASSERT_FALSE(dst.empty());
    EXPECT_EQ(mappedDriverLib(), "") << "a CPU conversion loaded a GL driver";
    SpecularOptions so;
    so.size = 16;
    const SpecularChain chain = prefilterSpecular(dst, so);
    ASSERT_EQ(chain.levels.size(), 3u);
    EXPECT_EQ(mappedDriverLib(), "") << "a CPU specular prefilter loaded a GL driver";
    // Positive control: the check does see a driver once the GPU path is asked for.
    if (buildFeatures().gl && gpuAvailable()) {
        EXPECT_NE(mappedDriverLib(), "") << "libEGL not seen after making a context";
    }
}

TEST(GpuLoading, CpuConversionLoadsNoGlDriver) {
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    ASSERT_GT(n, 0);
    exe[n] = '\0';
    const std::string cmd = std::string("ENVMAP_TEST_CHILD=1 '") + exe +
                            "' --gtest_filter=GpuLoadingChild.CpuWorkMapsNoGlDriver 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    const int status = pclose(p);
    EXPECT_EQ(status, 0) << out;
    EXPECT_NE(out.find("[  PASSED  ] 1 test"), std::string::npos) << out;
}

// --- Context.

TEST(Gpu, InfoNamesPlatformRendererAndVersion) {
    const GpuInfo i = gpuInfo();
    EXPECT_EQ(i.built, buildFeatures().gl);
    if (!i.available) {
        EXPECT_FALSE(i.reason.empty());
        GTEST_SKIP() << "no GPU context: " << i.reason;
    }
    EXPECT_TRUE(i.platform == "device" || i.platform == "surfaceless") << i.platform;
    EXPECT_FALSE(i.eglVendor.empty());
    EXPECT_FALSE(i.glRenderer.empty());
    int major = 0, minor = 0;
    ASSERT_EQ(std::sscanf(i.glVersion.c_str(), "%d.%d", &major, &minor), 2) << i.glVersion;
    EXPECT_TRUE(major > 4 || (major == 4 && minor >= 5)) << i.glVersion;
    EXPECT_GE(i.maxTextureSize, 1024);
    std::cout << "[ gpu ] EGL " << i.eglVendor << " " << i.eglVersion << " (" << i.platform
              << (i.device.empty() ? "" : ", " + i.device) << "); GL " << i.glRenderer << ", " << i.glVersion << "\n";
}

#ifdef ENVMAP_HAS_GL

using test::runMappingProbe;

// ~1e5 directions: random ones at random scales, and the hard cases — axes, exact and
// near ties between cube faces, poles, the lat-long seam with both signs of zero, the
// sphere map's singular -Z and its neighbourhood, the paraboloid equator, huge vectors, zero.
// (Denormal and non-finite inputs are left out: GLSL may flush denormals and need not
// honour NaN, so those are the C++ side's business, tested in test_mapping.cpp.)
std::vector<Vec3f> probeDirections() {
    std::vector<Vec3f> d;
    std::mt19937 rng(12345);
    std::normal_distribution<float> n(0.f, 1.f);
    std::uniform_real_distribution<float> e(-10.f, 10.f);
    for (int i = 0; i < 90000; ++i) {
        Vec3f v(n(rng), n(rng), n(rng));
        d.push_back(i % 3 == 0 ? v * std::pow(10.f, e(rng)) : v);
    }
    const float tiny[] = {0.f, -0.f, 1e-30f, -1e-30f, 1e-7f, -1e-7f, 1e-4f, -1e-3f};
    const float one = 1.f, below = std::nextafter(1.f, 0.f), above = std::nextafter(1.f, 2.f);
    for (float s : {-1.f, 1.f})
        for (float a : tiny)
            for (float b : tiny) {
                d.push_back({s, a, b});
                d.push_back({a, s, b});
                d.push_back({a, b, s});
            }
    for (float sx : {-1.f, 1.f})
        for (float sy : {-1.f, 1.f})
            for (float sz : {-1.f, 1.f})
                for (float a : {one, below, above})
                    for (float b : {one, below, above}) {
                        d.push_back({sx * a, sy * b, sz * 0.3f});
                        d.push_back({sx * a, sy * 0.3f, sz * b});
                        d.push_back({sx * 0.3f, sy * a, sz * b});
                        d.push_back({sx * a, sy * b, sz});
                    }
    for (int i = 0; i < 2000; ++i) {  // near the seam and the poles, near -Z and the equator
        const float t = std::pow(10.f, -float(i % 20)), u = float(i) * 0.0031f;
        d.push_back({t * std::cos(u), -0.5f, -1.f});
        d.push_back({t * std::cos(u), 1.f, t * std::sin(u)});
        d.push_back({t * std::cos(u), t * std::sin(u), -1.f});
        d.push_back({std::cos(u), std::sin(u), (i % 2 ? 1.f : -1.f) * t});
    }
    d.push_back({1e30f, 2e30f, -1e30f});
    d.push_back({0.f, 0.f, 0.f});
    return d;
}

double wrapDistU(Format f, double a, double b) {
    const double x = std::abs(a - b);
    return f == Format::LatLong ? std::min(x, 1.0 - x) : x;
}

class GpuMapping : public testing::TestWithParam<Format> {};

// toFace: the face exactly as in C++, (u, v) within float rounding: 2e-6 plus what the double
// reference itself moves when the input moves by 4 ulps (the mapping's own conditioning,
// large only at the sphere map's rim direction).
TEST_P(GpuMapping, ToFaceMatchesCpp) {
    REQUIRE_GPU();
    const Format f = GetParam();
    const std::vector<Vec3f> dirs = probeDirections();
    const int w = 512, h = int((dirs.size() + w - 1) / w);
    std::vector<float> in(std::size_t(w) * h * 4, 1.f);
    for (std::size_t i = 0; i < dirs.size(); ++i)
        for (int k = 0; k < 3; ++k) in[i * 4 + k] = dirs[i][k];
    const std::vector<float> out = runMappingProbe(f, 0, in, w, h);
    int faceMismatch = 0, uvMismatch = 0;
    double maxErr = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
        const Vec3d dd(dirs[i]);
        const FaceUV<double> ref = directionToFace(f, dd);
        const int face = int(out[i * 4]);
        const double u = out[i * 4 + 1], v = out[i * 4 + 2];
        if (face != ref.face) {
            if (++faceMismatch <= 5)
                ADD_FAILURE() << "face " << face << " vs " << ref.face << " for (" << dd.x << ", " << dd.y << ", " << dd.z << ")";
            continue;
        }
        double slack = 0;
        for (int k = 0; k < 3; ++k)
            for (double s : {-4.8e-7, 4.8e-7}) {
                Vec3d p = dd;
                p[k] += s * std::max({std::abs(dd.x), std::abs(dd.y), std::abs(dd.z)});
                const FaceUV<double> q = directionToFace(f, p);
                if (q.face == ref.face) slack = std::max({slack, wrapDistU(f, q.u, ref.u), std::abs(q.v - ref.v)});
                else slack = 1;
            }
        const double err = std::max(wrapDistU(f, u, ref.u), std::abs(v - ref.v));
        if (slack < 1e-3) maxErr = std::max(maxErr, err);
        if (err > 2e-6 + 2 * slack && ++uvMismatch <= 5)
            ADD_FAILURE() << "(u, v) = (" << u << ", " << v << ") vs (" << ref.u << ", " << ref.v << ") for ("
                          << dd.x << ", " << dd.y << ", " << dd.z << "), slack " << slack;
    }
    EXPECT_EQ(faceMismatch, 0);
    EXPECT_EQ(uvMismatch, 0);
    std::cout << "[ gpu ] " << toString(f) << " toFace: " << dirs.size() << " directions, max |duv| " << maxErr
              << " (well-conditioned inputs)\n";
}

// toDirection and the domain test on (face, u, v) inputs, including the edges and the rims.
TEST_P(GpuMapping, ToDirectionMatchesCpp) {
    REQUIRE_GPU();
    const Format f = GetParam();
    std::mt19937 rng(777);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    std::vector<Vec3f> pts;  // (face, u, v)
    const int faces = faceCount(f);
    for (int i = 0; i < 100000; ++i) pts.push_back({float(i % faces), uni(rng), uni(rng)});
    const float edge[] = {0.f, 1e-7f, 0.25f, 0.5f, 0.75f, std::nextafter(1.f, 0.f), 1.f};
    for (int face = 0; face < faces; ++face)
        for (float a : edge)
            for (float b : edge) pts.push_back({float(face), a, b});
    for (int i = 0; i < 2000; ++i) {  // on and around the rim of the disk formats
        const double t = i * 0.00314, r = 1.0 + (i % 7 - 3) * 1e-7;
        pts.push_back({float(i % faces), float(0.5 + 0.5 * r * std::cos(t)), float(0.5 + 0.5 * r * std::sin(t))});
    }
    const int w = 512, h = int((pts.size() + w - 1) / w);
    std::vector<float> in(std::size_t(w) * h * 4, 0.f);
    for (std::size_t i = 0; i < pts.size(); ++i)
        for (int k = 0; k < 3; ++k) in[i * 4 + k] = pts[i][k];
    const std::vector<float> out = runMappingProbe(f, 1, in, w, h);
    int dirMismatch = 0, domainMismatch = 0;
    double maxErr = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const int face = int(pts[i].x);
        const double u = pts[i].y, v = pts[i].z;
        const Vec3d ref = faceToDirection(f, face, u, v);
        double slack = 0;
        for (double du : {-2.4e-7, 0.0, 2.4e-7})
            for (double dv : {-2.4e-7, 0.0, 2.4e-7}) {
                const Vec3d q = faceToDirection(f, face, u + du, v + dv);
                slack = std::max(slack, glm::length(q - ref));
            }
        const Vec3d got(out[i * 4], out[i * 4 + 1], out[i * 4 + 2]);
        const double err = glm::length(got - ref);
        if (slack < 1e-4) maxErr = std::max(maxErr, err);
        if (err > 2e-6 + 2 * slack && ++dirMismatch <= 5)
            ADD_FAILURE() << "direction (" << got.x << ", " << got.y << ", " << got.z << ") vs (" << ref.x << ", "
                          << ref.y << ", " << ref.z << ") at face " << face << " (" << u << ", " << v << ")";
        const bool gpuIn = out[i * 4 + 3] > 0.5f, cpuIn = uvInDomain(f, u, v);
        const Vec2d p(2 * u - 1, 1 - 2 * v);
        if (gpuIn != cpuIn && std::abs(glm::dot(p, p) - 1.0) > 1e-6) ++domainMismatch;
    }
    EXPECT_EQ(dirMismatch, 0);
    EXPECT_EQ(domainMismatch, 0);
    std::cout << "[ gpu ] " << toString(f) << " toDirection: " << pts.size() << " points, max |dd| " << maxErr << "\n";
}

INSTANTIATE_TEST_SUITE_P(Formats, GpuMapping, testing::ValuesIn(kFormats),
                         [](const testing::TestParamInfo<Format>& i) {
                             std::string name(toString(i.param));  // gtest names: letters, digits, '_'
                             std::replace(name.begin(), name.end(), '-', '_');
                             return name;
                         });

// --- Conversion against the CPU.

struct Agreement {
    std::int64_t texels = 0, mismatched = 0, unexplained = 0, sensitive = 0;
    double maxRelUnflagged = 0;
};

// A texel is "sensitive" where the CPU result itself moves by more than half the tolerance
// when its direction moves by 2e-6 (about ten float roundings of the GPU's direction): a
// face or texel choice that float rounding can flip, or the sphere map's steep rim.
// Elsewhere GPU and CPU must agree within 1e-4 relative.
Agreement compare(const EnvMap& src, const EnvMap& gpu, const EnvMap& cpu, const ConvertOptions& o) {
    constexpr double kRel = 1e-4, kEps = 2e-6;
    Agreement a;
    const EnvSampler sampler(src, o.filter);
    const int c = cpu.channels();
    const Mat3d inv = glm::transpose(o.rotation);
    const bool rotate = o.rotation != Mat3d(1.0);
    std::vector<float> s(c);
    for (int face = 0; face < cpu.faceCount(); ++face)
        for (int y = 0; y < cpu.faceHeight(); ++y)
            for (int x = 0; x < cpu.faceWidth(); ++x) {
                ++a.texels;
                const float* g = gpu.face(face).at(x, y);
                const float* r = cpu.face(face).at(x, y);
                double rel = 0;
                for (int k = 0; k < c; ++k)
                    rel = std::max(rel, std::abs(double(g[k]) - r[k]) / std::max(1e-3, std::abs(double(r[k]))));
                const double u = gridCentre<double>(o.grid, x, cpu.faceWidth());
                const double v = gridCentre<double>(o.grid, y, cpu.faceHeight());
                const bool disk = isDisk(o.to);
                bool sensitive = false;
                if (disk && o.outside == Outside::Zero) {
                    const Vec2d p(2 * u - 1, 1 - 2 * v);
                    sensitive = std::abs(glm::dot(p, p) - 1.0) < 1e-5;
                }
                Vec3d d = faceToDirection(o.to, face, u, v);
                if (rotate) d = inv * d;
                for (int k = 0; k < 3 && !sensitive; ++k)
                    for (double e : {-kEps, kEps}) {
                        Vec3d p = d;
                        p[k] += e;
                        sampler.sample(p, s.data());
                        for (int ch = 0; ch < c; ++ch)
                            if (std::abs(double(s[ch]) - r[ch]) > 0.5 * kRel * std::max(1e-3, std::abs(double(r[ch]))))
                                sensitive = true;
                    }
                a.sensitive += sensitive;
                if (rel > kRel) {
                    ++a.mismatched;
                    a.unexplained += !sensitive;
                }
                if (!sensitive) a.maxRelUnflagged = std::max(a.maxRelUnflagged, rel);
            }
    return a;
}

int cubeEquivalent(Format f) {  // sizes with 32 texels per cube face edge (Mapping::sizeForCubeEquivalent)
    return defaultSize(Format::Cube, 32, f);
}

TEST(GpuConvert, MatchesCpuForEveryFormatPairAndFilter) {
    REQUIRE_GPU();
    std::ostringstream table;
    for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic})
        for (Format from : kFormats)
            for (Format to : kFormats) {
                SCOPED_TRACE(std::string(toString(from)) + " -> " + std::string(toString(to)) + ", " +
                             std::string(toString(filter)));
                const EnvMap src = noisyMap(from, cubeEquivalent(from), 3);
                ConvertOptions o;
                o.to = to;
                o.size = cubeEquivalent(to) + 6;  // not a multiple of the source: texel centres land everywhere
                if (to == Format::LatLong) o.size = 140;
                o.filter = filter;
                GpuTimings t;
                const EnvMap gpu = convertGpu(src, o, &t);
                const EnvMap cpu = convert(src, o);
                ASSERT_EQ(gpu.storage().pixels().size(), cpu.storage().pixels().size());
                const Agreement a = compare(src, gpu, cpu, o);
                EXPECT_EQ(a.unexplained, 0) << a.mismatched << " texels differ";
                // Mostly exact ties: output texel centres on a source texel edge (the centre row
                // of an odd-sized output), where float and double round either way.
                // Nearest into an octahedral map has more exact ties: its diagonals |s| = |t| are
                // the planes x = +-z, on which the cube's face edges and the lat-long's 45-degree
                // meridians (texel edges at width 128) lie (measured 3.3 % from the cube, 6.8 %
                // from the lat-long; every one of them sensitive). Bicubic from a cube or an
                // equi-angular cube is not continuous across its face edges (the 4x4 footprints
                // differ from either side), so the same ties show there too (measured 0.65 % cube,
                // 1.16 % eac into the equal-area map).
                const bool octOut = seamsOf(to) == Seams::OctahedralFold;
                const int percent = filter == Filter::Nearest                                            ? (octOut ? 10 : 3)
                                    : filter == Filter::Bicubic && octOut && seamsOf(from) == Seams::CubeEdges ? 2
                                                                                                              : 1;
                EXPECT_LE(a.mismatched, a.texels * percent / 100)
                    << "more texels at a rounding-dependent choice than expected";
                EXPECT_LE(a.maxRelUnflagged, 1e-4);
                EXPECT_EQ(t.passes, faceCount(to));
                table << "  " << toString(from) << " -> " << toString(to) << " " << toString(filter) << ": "
                      << a.mismatched << "/" << a.texels << " texels differ, all among the " << a.sensitive
                      << " sensitive ones; max rel. difference elsewhere " << a.maxRelUnflagged << "\n";
            }
    std::cout << "[ gpu ] GPU vs CPU conversion:\n" << table.str();
}

TEST(GpuConvert, NodeGridsRotationAndChannelsMatchCpu) {
    REQUIRE_GPU();
    struct Case { Format from; Grid gin; Format to; Grid gout; int channels; bool rotate; Filter filter; };
    const Case cases[] = {
        {Format::Cube, Grid::Node, Format::LatLong, Grid::Node, 1, false, Filter::Bilinear},
        {Format::LatLong, Grid::Node, Format::Cube, Grid::Node, 4, true, Filter::Bilinear},
        {Format::Sphere, Grid::Node, Format::Paraboloid, Grid::Cell, 2, true, Filter::Nearest},
        {Format::Paraboloid, Grid::Cell, Format::Sphere, Grid::Node, 4, true, Filter::Bilinear},
        {Format::Cube, Grid::Cell, Format::Cube, Grid::Cell, 3, true, Filter::Bilinear},
        {Format::LatLong, Grid::Node, Format::Sphere, Grid::Cell, 3, true, Filter::Bicubic},
        {Format::Paraboloid, Grid::Node, Format::LatLong, Grid::Cell, 1, false, Filter::Bicubic},
        {Format::OctahedralEqualArea, Grid::Cell, Format::Octahedral, Grid::Node, 3, true, Filter::Bicubic},
        {Format::Octahedral, Grid::Node, Format::OctahedralEqualArea, Grid::Cell, 1, true, Filter::Bilinear},
    };
    for (const Case& k : cases) {
        SCOPED_TRACE(std::string(toString(k.from)) + "/" + std::string(toString(k.gin)) + " -> " +
                     std::string(toString(k.to)) + "/" + std::string(toString(k.gout)));
        const EnvMap src = noisyMap(k.from, cubeEquivalent(k.from), k.channels, k.gin);
        ConvertOptions o;
        o.to = k.to;
        o.grid = k.gout;
        o.filter = k.filter;
        if (k.rotate) o.rotation = rotationFromYawPitchRoll(31, -17, 5);
        const EnvMap gpu = convertGpu(src, o);
        const EnvMap cpu = convert(src, o);
        ASSERT_EQ(gpu.channels(), k.channels);
        const Agreement a = compare(src, gpu, cpu, o);
        EXPECT_EQ(a.unexplained, 0) << a.mismatched << " texels differ";
        EXPECT_LE(a.mismatched, a.texels / 50);
    }
}

TEST(GpuConvert, OutsideZeroMatchesCpu) {
    REQUIRE_GPU();
    for (Format to : {Format::Sphere, Format::Paraboloid}) {
        const EnvMap src = noisyMap(Format::Cube, 32, 3);
        ConvertOptions o;
        o.to = to;
        o.size = 70;
        o.outside = Outside::Zero;
        const EnvMap gpu = convertGpu(src, o), cpu = convert(src, o);
        const Agreement a = compare(src, gpu, cpu, o);
        EXPECT_EQ(a.unexplained, 0) << toString(to);
        std::int64_t zeros = 0;
        for (float v : gpu.storage().pixels()) zeros += v == 0.0f;
        EXPECT_GT(zeros, 0) << "no texel outside the disk was zeroed";
    }
}

TEST(GpuConvert, NanPoliciesMatchCpu) {
    REQUIRE_GPU();
    EnvMap src = noisyMap(Format::LatLong, 64, 3);
    src.face(0).at(10, 7)[1] = std::numeric_limits<float>::quiet_NaN();
    src.face(0).at(40, 20)[0] = std::numeric_limits<float>::infinity();
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 24;
    GpuTimings t;
    o.nan = NanPolicy::Repair;
    const EnvMap repaired = convertGpu(src, o, &t);
    EXPECT_EQ(t.nonFiniteSource, 2);
    for (float v : repaired.storage().pixels()) ASSERT_TRUE(std::isfinite(v));
    o.nan = NanPolicy::Keep;
    const EnvMap keptG = convertGpu(src, o), keptC = convert(src, o);
    std::int64_t nanG = 0, same = 0;
    for (std::size_t i = 0; i < keptC.storage().pixels().size(); ++i) {
        const float g = keptG.storage().pixels()[i], c = keptC.storage().pixels()[i];
        nanG += std::isnan(g);
        same += std::isnan(g) == std::isnan(c);
    }
    EXPECT_GT(nanG, 0);
    EXPECT_EQ(same, std::int64_t(keptC.storage().pixels().size())) << "NaN texels differ between GPU and CPU";
    o.nan = NanPolicy::Error;
    try {
        (void)convertGpu(src, o);
        FAIL() << "expected Error(Numeric)";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Numeric);
    }
}

// The area filter's sub-sample counts along u and v for one output texel as convert/area.cpp
// decides them (RowCounts: the footprint's chords in source texels along each axis), and
// whether float rounding could decide them otherwise: a count's ratio within 2e-3 of an
// integer (ceil flips), or a disk rule corner within 1e-5 of the rim.
struct AreaK {
    int ku = 1, kv = 1;
    bool fragile = false;
};
AreaK areaK(const EnvMap& src, const ConvertOptions& o, int fw, int fh, int face, int x, int y) {
    const Vec2d bu = gridTexelBounds<double>(o.grid, x, fw), bv = gridTexelBounds<double>(o.grid, y, fh);
    const double uc = gridCentre<double>(o.grid, x, fw), vc = gridCentre<double>(o.grid, y, fh);
    const Mat3d inv = glm::transpose(o.rotation);
    const Format from = src.format();
    const bool cell = src.grid() == Grid::Cell, severalFaces = faceCount(from) > 1;
    const double sx = cell ? src.faceWidth() : std::max(src.faceWidth() - 1, 1);
    const double sy = cell ? src.faceHeight() : std::max(src.faceHeight() - 1, 1);
    AreaK r;
    auto ceilOf = [&r](double ratio) {
        r.fragile |= ratio < 33 && std::abs(ratio - std::round(ratio)) < 2e-3;
        return int(std::clamp(std::ceil(ratio), 1.0, 32.0));
    };
    const double pu[3] = {bu.x, uc, bu.y}, pv[3] = {bv.x, vc, bv.y};
    Vec3d d[3][3];
    FaceUV<double> p[3][3];
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            d[j][i] = inv * faceToDirection(o.to, face, pu[i], pv[j]);
            p[j][i] = directionToFace(from, d[j][i]);
        }
    // Several faces: the unit directions' chord times the denser end's density; one face: texel coordinates, with
    // the lat-long's wrap and poles and the octahedral maps' images across edges and corners.
    auto chord = [&](int j0, int i0, int j1, int i1) {
        const FaceUV<double> a = p[j0][i0], b = p[j1][i1];
        if (severalFaces) {
            const Vec3d da = glm::normalize(d[j0][i0]), db = glm::normalize(d[j1][i1]);
            const double density = std::max(texelDensity(from, src.faceWidth(), src.faceHeight(), a.u, a.v).maxPerRad,
                                            texelDensity(from, src.faceWidth(), src.faceHeight(), b.u, b.v).maxPerRad);
            return glm::length(da - db) * density;
        }
        double du = b.u - a.u;
        const double dv = b.v - a.v;
        if (from == Format::LatLong) {
            if (std::min(a.v, b.v) <= shared::AREA_POLE || std::max(a.v, b.v) >= 1 - shared::AREA_POLE) du = 0;
            du -= std::floor(du + 0.5);
        }
        double len = std::hypot(du * sx, dv * sy);
        if (from == Format::Octahedral || from == Format::OctahedralEqualArea) {
            const double u = b.u, v = b.v;
            const Vec2d image[8] = {{-u, 1 - v},     {2 - u, 1 - v}, {1 - u, -v},    {1 - u, 2 - v},
                                    {u - 1, v - 1}, {u + 1, v - 1}, {u - 1, v + 1}, {u + 1, v + 1}};
            for (const Vec2d& q : image) len = std::min(len, std::hypot((q.x - a.u) * sx, (q.y - a.v) * sy));
        }
        return len;
    };
    double lu = 0, lv = 0;
    for (int i = 0; i < 3; ++i) {
        lu = std::max(lu, chord(i, 0, i, 1) + chord(i, 1, i, 2));
        lv = std::max(lv, chord(0, i, 1, i) + chord(1, i, 2, i));
    }
    r.ku = ceilOf(shared::AREA_OVERSAMPLE * lu);
    r.kv = ceilOf(shared::AREA_OVERSAMPLE * lv);
    if (isDisk(o.to)) {
        bool cut = false, any = false, all = true;
        for (int i = 0; i < 3; i += 2)
            for (int j = 0; j < 3; j += 2) {
                const double X = 2 * pu[i] - 1, Y = 1 - 2 * pv[j], q = X * X + Y * Y;
                cut |= std::abs(q - 1) < 1e-5;
                any |= q <= 1;
                all &= q <= 1;
            }
        if (!all && any) {
            r.ku = std::max(r.ku, 8);
            r.kv = std::max(r.kv, 8);
        }
        r.fragile |= cut;
    }
    return r;
}

struct AreaAgreement {
    std::int64_t texels = 0, fragile = 0, overBound = 0, overBoundFragile = 0, subSamples = 0;
    double maxRel = 0, maxRelFragile = 0;
};

AreaAgreement compareArea(const EnvMap& src, const EnvMap& gpu, const EnvMap& cpu, const ConvertOptions& o, double bound) {
    AreaAgreement a;
    for (int face = 0; face < cpu.faceCount(); ++face)
        for (int y = 0; y < cpu.faceHeight(); ++y)
            for (int x = 0; x < cpu.faceWidth(); ++x) {
                ++a.texels;
                const AreaK k = areaK(src, o, cpu.faceWidth(), cpu.faceHeight(), face, x, y);
                a.subSamples += std::int64_t(k.ku) * k.kv;
                const float* g = gpu.face(face).at(x, y);
                const float* r = cpu.face(face).at(x, y);
                double rel = 0;
                for (int c = 0; c < cpu.channels(); ++c)
                    rel = std::max(rel, std::abs(double(g[c]) - r[c]) / std::max(1e-3, std::abs(double(r[c]))));
                a.fragile += k.fragile;
                if (k.fragile) {
                    a.maxRelFragile = std::max(a.maxRelFragile, rel);
                    a.overBoundFragile += rel > bound;
                } else {
                    a.maxRel = std::max(a.maxRel, rel);
                    a.overBound += rel > bound;
                }
            }
    return a;
}

// Area filter on the GPU against convert.cpp's for every format pair, reducing (about 2:1)
// from noisy sources. Float sums over up to 1024 sub-samples against double, and bilinear
// lookups that agree to ~1e-6 except where a sub-sample's face or texel choice flips.
TEST(GpuConvert, AreaMatchesCpuForEveryFormatPair) {
    REQUIRE_GPU();
    constexpr double kBound = 1e-4;
    std::ostringstream table;
    std::int64_t texels = 0, over = 0;
    for (Format from : kFormats)
        for (Format to : kFormats)
            for (bool variant : {false, true}) {
                SCOPED_TRACE(std::string(toString(from)) + " -> " + std::string(toString(to)) + (variant ? " rotated, node grid, outside zero" : ""));
                const EnvMap src = noisyMap(from, cubeEquivalent(from), 3);
                ConvertOptions o;
                o.to = to;
                o.filter = Filter::Area;
                o.size = to == Format::Cube ? 15 : to == Format::LatLong ? 62 : 30;
                if (variant) {
                    o.rotation = rotationFromYawPitchRoll(31, -17, 5);
                    o.grid = Grid::Node;
                    o.outside = Outside::Zero;
                }
                const EnvMap gpu = convertGpu(src, o), cpu = convert(src, o);
                ASSERT_EQ(gpu.storage().pixels().size(), cpu.storage().pixels().size());
                const AreaAgreement a = compareArea(src, gpu, cpu, o, kBound);
                texels += a.texels;
                over += a.overBound;
                // A sub-sample whose lookup flips face or texel under float rounding moves its
                // texel by (jump) / k^2: allowed for at most 1% of the texels.
                EXPECT_LE(a.overBound, a.texels / 100) << "max rel. " << a.maxRel;
                EXPECT_LE(a.overBoundFragile, a.fragile / 2 + 1);
                table << "  " << toString(from) << " -> " << toString(to) << (variant ? " (rot/node/zero)" : "") << ": "
                      << a.texels << " texels, " << double(a.subSamples) / a.texels << " sub-samples/texel; max rel. "
                      << a.maxRel << ", " << a.overBound << " over " << kBound << "; " << a.fragile
                      << " at a k boundary (max rel. " << a.maxRelFragile << ", " << a.overBoundFragile << " over)\n";
            }
    EXPECT_LE(over, texels / 500);
    std::cout << "[ gpu ] GPU vs CPU area filter:\n" << table.str();
}

// White furnace: a constant map stays constant through the GPU area filter, to float rounding
// of the weighted mean (and bilinear weights that sum to 1 in float).
TEST(GpuConvert, AreaKeepsConstantMapsConstant) {
    REQUIRE_GPU();
    double worst = 0;
    for (Format from : kFormats)
        for (Format to : kFormats) {
            SCOPED_TRACE(std::string(toString(from)) + " -> " + std::string(toString(to)));
            EnvMap src(from, cubeEquivalent(from) / 2, 3);
            for (float& v : src.storage().pixels()) v = 0.75f;
            ConvertOptions o;
            o.to = to;
            o.filter = Filter::Area;
            o.size = to == Format::Cube ? 11 : to == Format::LatLong ? 46 : 22;
            const EnvMap gpu = convertGpu(src, o);
            double dev = 0;
            for (float v : gpu.storage().pixels()) dev = std::max(dev, std::abs(double(v) - 0.75) / 0.75);
            EXPECT_LE(dev, 1e-5);  // measured 3.5e-6 on llvmpipe (lat-long outputs)
            worst = std::max(worst, dev);
        }
    std::cout << "[ gpu ] area white furnace: max rel. deviation " << worst << "\n";
}

// The constants shared by the C++ and the GLSL (libenvmap/src/shared_constants.h) reach the
// shaders as generated/constants.glsl, from the embedded shaders and from $ENVMAP_SHADER_DIR
// alike, with the C++ values; and no shader file defines one of them by hand. Needs no GL context.
TEST(GpuShader, SharedConstantsReachTheShaders) {
    namespace fs = std::filesystem;
    const std::vector<std::pair<std::string, double>> cpp = {
        {"FORMAT_CUBE", int(Format::Cube)},
        {"FORMAT_LATLONG", int(Format::LatLong)},
        {"FORMAT_SPHERE", int(Format::Sphere)},
        {"FORMAT_PARABOLOID", int(Format::Paraboloid)},
        {"GRID_CELL", int(Grid::Cell)},
        {"GRID_NODE", int(Grid::Node)},
        {"SOURCE_PAD", shared::SOURCE_PAD},
        {"AREA_OVERSAMPLE", shared::AREA_OVERSAMPLE},
        {"AREA_MAX", shared::AREA_MAX},
        {"AREA_POLE", shared::AREA_POLE},
        {"AREA_RIM_MIN", shared::AREA_RIM_MIN},
        {"PREVIEW_MAX_LEVELS", shared::PREVIEW_MAX_LEVELS},
        {"TORUS_MAJOR", shared::TORUS_MAJOR},
        {"TORUS_MINOR", shared::TORUS_MINOR},
    };
    EXPECT_EQ(shared::SOURCE_PAD, 2);  // EnvSampler::fetch reaches two texels beyond a face
    const char* old = std::getenv("ENVMAP_SHADER_DIR");
    const std::string saved = old ? old : "";
    for (bool fromDir : {false, true}) {
        if (fromDir) setenv("ENVMAP_SHADER_DIR", (std::string(ENVMAP_SOURCE_DIR) + "/shaders").c_str(), 1);
        else unsetenv("ENVMAP_SHADER_DIR");
        for (const char* file : {"convert.frag", "preview/object.frag"}) {
            const gpu::ShaderText t = gpu::loadShaderText(file, {{"FORMAT", "0"}, {"BLEND", "0"}});
            EXPECT_NE(std::find(t.files.begin(), t.files.end(), gpu::kSharedConstantsFile), t.files.end()) << file;
            std::map<std::string, double> glsl;
            std::istringstream lines(t.text);
            std::string line;
            while (std::getline(lines, line)) {
                std::istringstream w(line);
                std::string directive, name, value;
                if (!(w >> directive >> name >> value) || directive != "#define") continue;
                const bool isShared = std::any_of(cpp.begin(), cpp.end(), [&](const auto& c) { return c.first == name; });
                if (!isShared) continue;
                EXPECT_EQ(glsl.count(name), 0u) << name << " defined twice in " << file;
                glsl[name] = std::strtod(value.c_str(), nullptr);
            }
            for (const auto& [name, value] : cpp) {
                ASSERT_EQ(glsl.count(name), 1u) << name << " missing from " << file << (fromDir ? " (shader dir)" : "");
                EXPECT_EQ(glsl[name], value) << name;
            }
        }
    }
    if (old) setenv("ENVMAP_SHADER_DIR", saved.c_str(), 1);
    else unsetenv("ENVMAP_SHADER_DIR");
    for (const auto& e : fs::recursive_directory_iterator(fs::path(ENVMAP_SOURCE_DIR) / "shaders")) {
        if (!e.is_regular_file()) continue;
        std::ifstream in(e.path());
        std::string line;
        while (std::getline(in, line))
            for (const auto& [name, value] : cpp)
                EXPECT_EQ(line.find("#define " + name + " "), std::string::npos) << e.path() << ": " << line;
    }
}

// The shaders compiled into the library are the files of shaders/, all of them and byte for
// byte (cmake/EmbedShaders.cmake reruns whenever one changes). Needs no GL context.
TEST(GpuShader, EmbeddedShadersAreTheSourceFiles) {
    namespace fs = std::filesystem;
    const fs::path root = fs::path(ENVMAP_SOURCE_DIR) / "shaders";
    std::vector<std::string> onDisk;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".glsl" || ext == ".vert" || ext == ".frag" || ext == ".geom" || ext == ".comp"))
            onDisk.push_back(fs::relative(e.path(), root).generic_string());
    }
    std::sort(onDisk.begin(), onDisk.end());
    std::vector<std::string> embedded;
    for (std::size_t i = 0; i < gpu::kEmbeddedShaderCount; ++i) {
        const gpu::EmbeddedShader& s = gpu::kEmbeddedShaders[i];
        embedded.push_back(s.path);
        std::ifstream in(root / s.path, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        EXPECT_EQ(text.str(), s.text) << s.path << " differs from its embedded copy";
    }
    EXPECT_EQ(embedded, onDisk);
    EXPECT_GE(embedded.size(), 10u);
    // Without ENVMAP_SHADER_DIR the loader reads the embedded copies, includes resolved.
    const char* old = std::getenv("ENVMAP_SHADER_DIR");
    const std::string saved = old ? old : "";
    unsetenv("ENVMAP_SHADER_DIR");
    const gpu::ShaderText t = gpu::loadShaderText("convert.frag", {{"FORMAT_IN", "0"}});
    if (old) setenv("ENVMAP_SHADER_DIR", saved.c_str(), 1);
    EXPECT_NE(std::find(t.files.begin(), t.files.end(), "sampler.glsl"), t.files.end());
    EXPECT_NE(std::find(t.files.begin(), t.files.end(), "mapping/common.glsl"), t.files.end());
    EXPECT_NE(t.text.find("vec4 areaTexel"), std::string::npos);
}

// A broken shader gives an Error naming the file and carrying the driver's log.
TEST(GpuShader, CompileErrorNamesFileAndLog) {
    REQUIRE_GPU();
    const std::string dir = std::string(ENVMAP_BINARY_DIR) + "/test_gpu_shaders";
    std::system(("mkdir -p '" + dir + "/mapping'").c_str());
    std::ofstream(dir + "/broken.frag") << "#include \"mapping/inc.glsl\"\nout vec4 c;\nvoid main() { c = vec4(undeclared_name); }\n";
    std::ofstream(dir + "/mapping/inc.glsl") << "float helper() { return 1.0; }\n";
    const char* old = std::getenv("ENVMAP_SHADER_DIR");
    const std::string saved = old ? old : "";
    setenv("ENVMAP_SHADER_DIR", dir.c_str(), 1);
    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "broken.frag"}};
    std::string message;
    Error::Kind kind = Error::Kind::Usage;
    try {
        // fullscreen.vert is missing from this folder: the first error is the missing file.
        gpu::contextOf(GpuContext::shared()).program(desc);
    } catch (const Error& e) {
        message = e.what();
        kind = e.kind();
    }
    EXPECT_EQ(kind, Error::Kind::Input);
    EXPECT_NE(message.find("fullscreen.vert"), std::string::npos) << message;
    desc.stages = {{GL_FRAGMENT_SHADER, "broken.frag"}};
    message.clear();
    try {
        gpu::contextOf(GpuContext::shared()).program(desc);
    } catch (const Error& e) {
        message = e.what();
        kind = e.kind();
    }
    if (old) setenv("ENVMAP_SHADER_DIR", saved.c_str(), 1);
    else unsetenv("ENVMAP_SHADER_DIR");
    EXPECT_EQ(kind, Error::Kind::Internal);
    EXPECT_NE(message.find("broken.frag"), std::string::npos) << message;
    EXPECT_NE(message.find("mapping/inc.glsl"), std::string::npos) << "the legend names the included file: " << message;
    EXPECT_NE(message.find("undeclared_name"), std::string::npos) << "the driver's log is included: " << message;
}

#endif  // ENVMAP_HAS_GL

TEST(GpuUnavailable, GivesUnsupportedWhenNoContext) {
    if (gpuAvailable()) GTEST_SKIP() << "a GPU context exists here; covered by the stub build";
    try {
        (void)convertGpu(noisyMap(Format::Cube, 4, 3), ConvertOptions{});
        FAIL() << "expected Error(Unsupported)";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Unsupported);
    }
    SpecularOptions so;
    so.size = 8;
    try {
        (void)prefilterSpecularGpu(noisyMap(Format::Cube, 8, 3), so);
        FAIL() << "expected Error(Unsupported) from the specular prefilter";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Unsupported) << e.what();
    }
}

}  // namespace
}  // namespace envmap
