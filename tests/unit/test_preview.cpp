// Preview renderers (docs/preview.md): analytic properties of the CPU reference, GPU/CPU
// agreement away from silhouettes, the skybox's orientation in every format, and shader
// variants per feature. GPU tests skip with the reason when no context can be made.
#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/features.h"
#include "envmap/gpu.h"
#include "envmap/ibl.h"
#include "envmap/io.h"
#include "envmap/preview.h"
#include "envmap/sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <unistd.h>

using namespace envmap;

namespace {

#define REQUIRE_GPU()                                                               \
    do {                                                                            \
        if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason; \
    } while (0)

using EnvFn = std::function<Vec3d(const Vec3d&)>;

EnvMap makeEnv(Format f, int size, const EnvFn& fn) {
    EnvMap m(f, size, 3);
    const int w = m.faceWidth(), h = m.faceHeight();
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec3d d = faceToDirection(f, face, gridCentre<double>(Grid::Cell, x, w), gridCentre<double>(Grid::Cell, y, h));
                const Vec3d v = fn(d);
                float* p = m.face(face).at(x, y);
                p[0] = float(v.x);
                p[1] = float(v.y);
                p[2] = float(v.z);
            }
    return m;
}

// Smooth and positive, different per channel, no symmetry.
Vec3d smoothEnv(const Vec3d& d) {
    return {1.0 + 0.5 * d.x + 0.3 * d.y * d.y - 0.2 * d.z, 0.8 + 0.4 * d.y + 0.2 * d.x * d.z,
            1.2 - 0.3 * d.z + 0.25 * d.x * d.y};
}

int sizeFor(Format f) { return f == Format::Cube ? 64 : f == Format::LatLong ? 256 : 128; }

// The camera of preview.h: the unit ray through the centre of pixel (x, y).
struct TestCamera {
    Vec3d eye, f, r, u;
    double t, aspect;
    int w, h;
    TestCamera(const PreviewOptions& o) {
        const double yaw = glm::radians(o.camera.yaw), pitch = glm::radians(o.camera.pitch);
        eye = o.camera.distance * Vec3d(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
        f = glm::normalize(-eye);
        r = glm::normalize(glm::cross(f, Vec3d(0, 1, 0)));
        u = glm::cross(r, f);
        t = std::tan(glm::radians(o.camera.fov) / 2);
        aspect = double(o.width) / o.height;
        w = o.width;
        h = o.height;
    }
    Vec3d ray(int x, int y) const {
        return glm::normalize(f + (2.0 * (x + 0.5) / w - 1.0) * t * aspect * r + (1.0 - 2.0 * (y + 0.5) / h) * t * u);
    }
    // Continuous pixel position of a direction (x right, y down, pixel centres at +0.5).
    Vec2d project(const Vec3d& d) const {
        const double z = glm::dot(d, f);
        return {(glm::dot(d, r) / z / (t * aspect) + 1.0) * 0.5 * w, (1.0 - glm::dot(d, u) / z / t) * 0.5 * h};
    }
};

Vec3d pixel(const Image& img, int x, int y) {
    const float* p = img.at(x, y);
    return {p[0], p[1], p[2]};
}

}  // namespace

// --- CPU reference: analytic checks ------------------------------------------------------

TEST(PreviewCpu, MirrorInConstantEnvironmentIsThatConstantEverywhere) {
    const Vec3d c(0.25, 0.5, 0.75);
    for (Format f : kAllFormats) {
        const EnvMap env = makeEnv(f, 32, [&](const Vec3d&) { return c; });
        for (PreviewObject ob : {PreviewObject::Sphere, PreviewObject::Torus}) {
            PreviewOptions o;
            o.width = o.height = 48;
            o.object = ob;
            o.camera.yaw = 37;
            const Image img = renderPreview(env, o, PreviewDevice::Cpu);
            for (int y = 0; y < o.height; ++y)
                for (int x = 0; x < o.width; ++x)
                    for (int k = 0; k < 3; ++k) ASSERT_NEAR(img.at(x, y)[k], c[k], 1e-6) << toString(f) << " " << x << "," << y;
        }
    }
}

TEST(PreviewCpu, CentrePixelReflectsTheDirectionBackToTheCamera) {
    // The env is a linear function of direction: the value read tells the direction.
    const EnvFn fn = [](const Vec3d& d) { return Vec3d(0.5) + 0.5 * d; };
    const EnvMap env = makeEnv(Format::Cube, 128, fn);
    for (auto [yaw, pitch] : {std::pair{0.0, 0.0}, {30.0, 20.0}, {-140.0, -35.0}}) {
        PreviewOptions o;
        o.width = o.height = 33;  // odd: pixel 16 is the image centre, the ray to the origin
        o.camera.yaw = yaw;
        o.camera.pitch = pitch;
        const Image img = renderPreview(env, o, PreviewDevice::Cpu);
        const Vec3d toCamera = glm::normalize(TestCamera(o).eye);
        const Vec3d got = pixel(img, 16, 16), want = fn(toCamera);
        // bilinear reconstruction of a linear function of direction on a 128 cube: within 2e-4
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 2e-4) << yaw << "," << pitch;
    }
}

TEST(PreviewCpu, FresnelAtNormalIncidenceIsF0TimesTheEnvironment) {
    const EnvMap env = makeEnv(Format::LatLong, 256, smoothEnv);
    PreviewOptions o;
    o.width = o.height = 33;
    o.camera.yaw = 60;
    const Image mirror = renderPreview(env, o, PreviewDevice::Cpu);
    o.material = PreviewMaterial::Fresnel;
    o.baseColor = Vec3d(0.2, 0.5, 0.8);
    const Image fresnel = renderPreview(env, o, PreviewDevice::Cpu);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fresnel.at(16, 16)[k], o.baseColor[k] * mirror.at(16, 16)[k], 1e-6);
    // At grazing incidence Schlick's F goes to 1: near the silhouette the pixel approaches the mirror's.
    double ratioEdge = 0, ratioCentre = fresnel.at(16, 16)[0] / mirror.at(16, 16)[0];
    for (int x = 0; x < 16; ++x)
        if (fresnel.at(x, 16)[0] != mirror.at(x, 16)[0]) {  // first object pixel from the left
            ratioEdge = fresnel.at(x, 16)[0] / mirror.at(x, 16)[0];
            break;
        }
    EXPECT_GT(ratioEdge, ratioCentre + 0.05);
}

TEST(PreviewCpu, MaskedAwayEverywhereShowsTheEnvironmentAlongEachViewRay) {
    const EnvFn fn = [](const Vec3d& d) { return Vec3d(0.5) + 0.5 * d; };
    const EnvMap env = makeEnv(Format::Cube, 128, fn);
    PreviewOptions o;
    o.width = 40;
    o.height = 30;
    o.camera = {25, 10, 2.5, 60};
    o.mask = std::make_shared<const Image>(4, 4, 1, 0.0f);
    const Image img = renderPreview(env, o, PreviewDevice::Cpu);
    const TestCamera cam(o);
    const EnvSampler sampler(env, Filter::Bilinear);
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            // The renderer's lookup, and the direction's value (bilinear on a 128 cube of a
            // linear function of direction: within 1e-3 at 60 degrees of field).
            const Vec3d d = cam.ray(x, y), want = fn(d);
            float v[3];
            sampler.sample(d, v);
            for (int k = 0; k < 3; ++k) {
                ASSERT_NEAR(img.at(x, y)[k], v[k], 1e-6) << x << "," << y;
                ASSERT_NEAR(img.at(x, y)[k], want[k], 1e-3) << x << "," << y;
            }
        }
    // Half the sphere cut away (mask 0 for v > 1/2, the southern hemisphere): from above the
    // camera sees into the bowl, whose inside reflects the environment too, so object pixels
    // stay but differ from the uncut render.
    auto half = std::make_shared<Image>(8, 8, 1, 1.0f);
    for (int y = 4; y < 8; ++y)
        for (int x = 0; x < 8; ++x) half->at(x, y)[0] = 0.0f;
    o.mask = half;
    const Image cut = renderPreview(env, o, PreviewDevice::Cpu);
    o.mask = nullptr;
    const Image full = renderPreview(env, o, PreviewDevice::Cpu);
    int differ = 0;
    for (std::size_t i = 0; i < cut.pixels().size(); ++i) differ += std::abs(cut.pixels()[i] - full.pixels()[i]) > 1e-3;
    EXPECT_GT(differ, 30);
}

TEST(PreviewCpu, GlossyLevelGrowsWithRoughnessAndBlursTheMap) {
    // A sharp feature: one bright cap. More roughness -> lower peak on the sphere.
    const EnvMap env = makeEnv(Format::Cube, 64, [](const Vec3d& d) {
        return glm::dot(d, glm::normalize(Vec3d(0, 0.2, 1))) > 0.97 ? Vec3d(10.0) : Vec3d(0.1);
    });
    double lastPeak = 1e30;
    for (double rough : {0.0, 0.2, 0.6}) {
        PreviewOptions o;
        o.width = o.height = 64;
        o.material = PreviewMaterial::Glossy;
        o.roughness = rough;
        o.skybox = false;
        const Image img = renderPreview(env, o, PreviewDevice::Cpu);
        double peak = 0;
        for (float v : img.pixels()) peak = std::max(peak, double(v));
        EXPECT_LT(peak, lastPeak) << rough;
        lastPeak = peak;
    }
}

TEST(Preview, ToneCurvesAndFrames) {
    EXPECT_FLOAT_EQ(toneCurve(1.0f, ToneCurve::Reinhard), 0.5f);
    EXPECT_FLOAT_EQ(toneCurve(3.0f, ToneCurve::Clamp), 3.0f);
    EXPECT_FLOAT_EQ(toneCurve(-1.0f, ToneCurve::Aces), 0.0f);
    EXPECT_NEAR(toneCurve(0.18f, ToneCurve::Aces), (0.18 * (2.51 * 0.18 + 0.03)) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14), 1e-6);
    EXPECT_FLOAT_EQ(toneCurve(1e6f, ToneCurve::Aces), 1.0f);
    Image img(1, 1, 3, 0.5f);
    toneMap(img, 1.0, ToneCurve::Clamp);  // one stop up
    EXPECT_FLOAT_EQ(img.at(0, 0)[0], 1.0f);
    EXPECT_DOUBLE_EQ(previewFrame(0, 5, true).blend, 0.0);
    EXPECT_DOUBLE_EQ(previewFrame(4, 5, true).blend, 1.0);
    EXPECT_DOUBLE_EQ(previewFrame(2, 4, true).yawOffset, 180.0);
    EXPECT_DOUBLE_EQ(previewFrame(2, 4, false).yawOffset, 0.0);
}

TEST(Preview, InvalidOptionsAreUsageErrors) {
    const EnvMap env = makeEnv(Format::Cube, 8, smoothEnv);
    PreviewOptions o;
    o.camera.distance = 0.5;  // inside the object
    EXPECT_THROW(renderPreview(env, o, PreviewDevice::Cpu), Error);
    o = {};
    o.camera.pitch = 90;
    EXPECT_THROW(renderPreview(env, o, PreviewDevice::Cpu), Error);
    o = {};
    o.roughness = 2;
    o.material = PreviewMaterial::Glossy;
    EXPECT_THROW(renderPreview(env, o, PreviewDevice::Cpu), Error);
}

// --- skybox orientation ---------------------------------------------------------------------

namespace {
// Two coloured spots, placed relative to each test camera: a panorama's asymmetric "text",
// red up and to the right of the centre, green down and to the left.
struct Spots {
    Vec3d red, green;
    Vec3d operator()(const Vec3d& d) const {
        Vec3d v(0.05);
        if (glm::dot(d, red) > std::cos(glm::radians(4.0))) v.x += 4.0;
        if (glm::dot(d, green) > std::cos(glm::radians(4.0))) v.y += 4.0;
        return v;
    }
};
// Centroid of the pixels where channel k exceeds 1, and their number.
Vec2d centroid(const Image& img, int k, int* count = nullptr) {
    Vec2d s(0.0);
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (img.at(x, y)[k] > 1.0f) {
                s += Vec2d(x + 0.5, y + 0.5);
                ++n;
            }
    if (count) *count = n;
    return n > 0 ? s / double(n) : Vec2d(-1.0);
}

void checkSkyboxes(PreviewDevice device) {
    // Views: towards +Z (the sphere map's centre), -X (the paraboloid seam, cube edges) and a
    // raised one. Not straight down -Z: that is the sphere map's singular rim direction, where
    // it has almost no resolution (the --compare sheet shows it).
    for (auto [yaw, pitch] : {std::pair{180.0, 0.0}, {90.0, 0.0}, {-60.0, 30.0}}) {
        PreviewOptions o;
        o.width = 160;
        o.height = 120;
        o.camera = {yaw, pitch, 400, 60};  // the object is a dot in the middle
        const TestCamera cam(o);
        const Spots spots{glm::normalize(cam.f + 0.35 * cam.r + 0.18 * cam.u),
                          glm::normalize(cam.f - 0.25 * cam.r - 0.22 * cam.u)};
        const Vec2d red = cam.project(spots.red), green = cam.project(spots.green);
        ASSERT_GT(red.x, green.x);  // the premise: red to the right of green, and higher
        ASSERT_LT(red.y, green.y);
        Image first;
        for (Format f : kAllFormats) {
            // The spots are 8 degrees wide: several texels in every format at these sizes.
            const EnvMap env = makeEnv(f, f == Format::Cube ? 256 : f == Format::LatLong ? 1024 : 512, spots);
            const Image img = renderPreview(env, o, device);
            int nr = 0, ng = 0;
            const Vec2d r = centroid(img, 0, &nr), g = centroid(img, 1, &ng);
            EXPECT_NEAR(r.x, red.x, 1.0) << toString(f) << " yaw " << yaw;
            EXPECT_NEAR(r.y, red.y, 1.0) << toString(f) << " yaw " << yaw;
            EXPECT_NEAR(g.x, green.x, 1.0) << toString(f) << " yaw " << yaw;
            EXPECT_NEAR(g.y, green.y, 1.0) << toString(f) << " yaw " << yaw;
            if (first.empty()) {
                first = img;
                continue;
            }
            // The same picture: pixels that differ by more than 1 (a quarter of a spot's value)
            // lie on the spots' rims, a fraction of the spots' area.
            int differ = 0;
            for (int y = 0; y < o.height; ++y)
                for (int x = 0; x < o.width; ++x)
                    for (int k = 0; k < 2; ++k)
                        differ += std::abs(img.at(x, y)[k] - first.at(x, y)[k]) > 1.0f;
            EXPECT_LT(differ, (nr + ng) / 2) << toString(f) << " yaw " << yaw;
        }
    }
}
}  // namespace

TEST(PreviewCpu, SkyboxOfEveryFormatIsTheSamePictureTheRightWayRound) { checkSkyboxes(PreviewDevice::Cpu); }

TEST(PreviewGpu, SkyboxOfEveryFormatIsTheSamePictureTheRightWayRound) {
    REQUIRE_GPU();
    checkSkyboxes(PreviewDevice::Gpu);
}

// --- GPU against CPU ------------------------------------------------------------------------

namespace {
struct Agreement {
    double maxAway = 0;   // largest |gpu - cpu| away from silhouettes
    int silhouette = 0;   // pixels within one pixel of an object edge (either renderer)
    int object = 0;
};

// Silhouettes from renders without the skybox (the env is positive: an object pixel is nonzero).
Agreement agreement(const EnvMap& env, PreviewOptions o) {
    const Image cpu = renderPreview(env, o, PreviewDevice::Cpu), gpu = renderPreview(env, o, PreviewDevice::Gpu);
    o.skybox = false;
    const Image cc = renderPreview(env, o, PreviewDevice::Cpu), gc = renderPreview(env, o, PreviewDevice::Gpu);
    auto covered = [&](const Image& i, int x, int y) { return i.at(x, y)[0] > 0 || i.at(x, y)[1] > 0 || i.at(x, y)[2] > 0; };
    Agreement a;
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            bool edge = false;
            const bool c0 = covered(cc, x, y);
            a.object += c0;
            for (int dy = -1; dy <= 1 && !edge; ++dy)
                for (int dx = -1; dx <= 1 && !edge; ++dx) {
                    const int xx = std::clamp(x + dx, 0, o.width - 1), yy = std::clamp(y + dy, 0, o.height - 1);
                    edge = covered(cc, xx, yy) != c0 || covered(gc, xx, yy) != c0;
                }
            if (edge) {
                ++a.silhouette;
                continue;
            }
            for (int k = 0; k < 3; ++k) a.maxAway = std::max(a.maxAway, double(std::abs(cpu.at(x, y)[k] - gpu.at(x, y)[k])));
        }
    return a;
}
}  // namespace

TEST(PreviewGpu, AgreesWithTheCpuAwayFromSilhouettes) {
    REQUIRE_GPU();
    // Bound: 1e-3 absolute on values of about 0.5..2 (measured on llvmpipe: 1e-5, glossy
    // paraboloid 3.6e-4). The lookups read the same texels; what differs is float vs double
    // geometry and the texture unit's bilinear weights (8 fractional bits on NVIDIA: 1/512 of
    // a neighbour difference, ~3e-5 here). docs/preview.md has the table.
    constexpr double kBound = 1e-3;
    double worst[kAllFormats.size()][4] = {};
    for (Format f : kAllFormats) {
        const EnvMap env = makeEnv(f, sizeFor(f), smoothEnv);
        for (PreviewObject ob : {PreviewObject::Sphere, PreviewObject::Torus, PreviewObject::Teapot}) {
            if (ob == PreviewObject::Teapot && !buildFeatures().embree) continue;
            for (PreviewMaterial m : {PreviewMaterial::Mirror, PreviewMaterial::Glossy, PreviewMaterial::Fresnel}) {
                PreviewOptions o;
                o.width = o.height = 64;
                o.object = ob;
                o.material = m;
                o.camera.yaw = 140;
                o.camera.pitch = 25;
                const Agreement a = agreement(env, o);
                worst[int(f)][int(m)] = std::max(worst[int(f)][int(m)], a.maxAway);
                EXPECT_LT(a.maxAway, kBound) << toString(f) << " " << toString(ob) << " " << toString(m);
                EXPECT_GT(a.object, 400) << toString(ob);
                // The silhouette is a ring of pixels, not a large area.
                EXPECT_LT(a.silhouette, a.object / 2) << toString(f) << " " << toString(ob);
            }
        }
    }
    // The measured table (docs/preview.md), on whatever GL implementation ran the test.
    std::cout << "[ preview ] largest |gpu - cpu| away from silhouettes (" << gpuInfo().glRenderer << "):\n";
    for (Format f : kAllFormats)
        std::cout << "[ preview ]   " << toString(f) << ": mirror " << worst[int(f)][0] << ", fresnel " << worst[int(f)][1]
                  << ", glossy " << worst[int(f)][2] << "\n";
}

TEST(PreviewGpu, AgreesWithTheCpuWithMaskRippleBlendAndMatcap) {
    REQUIRE_GPU();
    constexpr double kBound = 2e-3;
    const EnvMap env = makeEnv(Format::LatLong, 256, smoothEnv);
    const EnvMap env2 = makeEnv(Format::Cube, 64, [](const Vec3d& d) { return Vec3d(2.0) - smoothEnv(d); });
    auto mask = std::make_shared<Image>(16, 8, 1, 1.0f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) mask->at(x, y)[0] = ((x / 4 + y / 4) % 2) ? 1.0f : 0.0f;
    for (PreviewObject ob : {PreviewObject::Sphere, PreviewObject::Torus}) {
        PreviewOptions o;
        o.width = o.height = 64;
        o.object = ob;
        o.camera = {-30, 40, 3, 45};
        o.mask = mask;
        o.ripple = {30, 20, 3};
        Image cpu, gpu;
        const PreviewFrame f{0, 0.4, 0.3};
        cpu = renderPreview(env, o, PreviewDevice::Cpu, &env2, f);
        gpu = renderPreview(env, o, PreviewDevice::Gpu, &env2, f);
        // Mask edges are silhouettes too: count pixels beyond the bound instead.
        int beyond = 0;
        for (std::size_t i = 0; i < cpu.pixels().size(); ++i) beyond += std::abs(cpu.pixels()[i] - gpu.pixels()[i]) > kBound;
        EXPECT_LT(beyond, int(cpu.pixels().size() / 20)) << toString(ob);
        o.mask = nullptr;
        o.material = PreviewMaterial::Matcap;
        const Agreement a = agreement(env, o);
        EXPECT_LT(a.maxAway, kBound) << "matcap " << toString(ob);
    }
}

TEST(PreviewGpu, ShaderVariantsCarryOnlyTheFeaturesUsed) {
    REQUIRE_GPU();
    const EnvMap cube = makeEnv(Format::Cube, 16, smoothEnv);
    const EnvMap sphere = makeEnv(Format::Sphere, 32, smoothEnv);
    using Defines = std::vector<std::pair<std::string, std::string>>;
    auto value = [](const Defines& d, const std::string& k) {
        for (const auto& [n, v] : d)
            if (n == k) return v;
        return std::string("absent");
    };
    PreviewOptions o;
    o.width = o.height = 8;
    {
        PreviewRenderer r(cube, o, PreviewDevice::Gpu);
        const auto& v = r.info().variants;
        ASSERT_EQ(v.size(), 2u);
        EXPECT_EQ(v[0].size(), 2u);  // skybox: FORMAT and BLEND only
        EXPECT_EQ(value(v[0], "FORMAT"), "0");
        for (const char* k : {"MASK", "DISPLACE", "RIPPLE", "BLEND"}) EXPECT_EQ(value(v[1], k), "0") << k;
        EXPECT_EQ(value(v[1], "MATERIAL"), "0");
        EXPECT_EQ(value(v[1], "OBJECT"), "1");
    }
    o.mask = std::make_shared<const Image>(2, 2, 1, 1.0f);
    o.ripple = {5, 5, 5};
    o.material = PreviewMaterial::Fresnel;
    o.object = PreviewObject::Torus;
    o.skybox = false;
    {
        PreviewRenderer r(sphere, o, PreviewDevice::Gpu, &cube);
        const auto& v = r.info().variants;
        ASSERT_EQ(v.size(), 1u);  // no skybox program
        EXPECT_EQ(value(v[0], "FORMAT"), "2");
        EXPECT_EQ(value(v[0], "MATERIAL"), "1");
        EXPECT_EQ(value(v[0], "OBJECT"), "2");
        for (const char* k : {"MASK", "RIPPLE", "BLEND"}) EXPECT_EQ(value(v[0], k), "1") << k;
        EXPECT_EQ(value(v[0], "DISPLACE"), "0");
    }
}

TEST(PreviewGpu, DisplacedMeshAgreesWithTheCpu) {
    REQUIRE_GPU();
    if (!buildFeatures().embree) GTEST_SKIP() << "displaced objects on the CPU need Embree, not built in";
    const EnvMap env = makeEnv(Format::Cube, 64, smoothEnv);
    auto h = std::make_shared<Image>(32, 16, 1);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) h->at(x, y)[0] = float(0.5 + 0.5 * std::sin(x * 0.4) * std::cos(y * 0.5));
    PreviewOptions o;
    o.width = o.height = 64;
    o.displacement = h;
    o.displaceAmount = 0.08;
    const Agreement a = agreement(env, o);
    EXPECT_LT(a.maxAway, 5e-3);
}

// --- the ggx material: a prefiltered GGX chain (split sum, Karis 2013) -----------------------

namespace {
// The largest |a - b| over the pixels and channels of two images of one size.
double maxDiff(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.pixels().size(); ++i) m = std::max(m, double(std::abs(a.pixels()[i] - b.pixels()[i])));
    return m;
}

// One bright cap around (0, 0.2, 1) over a dim sky: a highlight for the sphere to blur.
Vec3d capEnv(const Vec3d& d) { return glm::dot(d, glm::normalize(Vec3d(0, 0.2, 1))) > 0.97 ? Vec3d(10.0) : Vec3d(0.1); }

PreviewOptions ggxOptions(double roughness) {
    PreviewOptions o;
    o.width = o.height = 48;
    o.material = PreviewMaterial::Ggx;
    o.roughness = roughness;
    o.camera.yaw = 37;
    return o;
}

// A chain whose level l is the constant values[l], at the given roughness.
std::shared_ptr<const SpecularChain> constantChain(int size, const std::vector<double>& values,
                                                   const std::vector<double>& roughness) {
    auto c = std::make_shared<SpecularChain>();
    for (std::size_t l = 0; l < values.size(); ++l) {
        const double v = values[l];
        c->levels.push_back(makeEnv(Format::Cube, size >> l, [&](const Vec3d&) { return Vec3d(v, 2 * v, 3 * v); }));
        SpecularLevel info;
        info.roughness = roughness[l];
        c->info.push_back(info);
    }
    return c;
}

void checkWhiteFurnace(PreviewDevice device) {
    const Vec3d c(0.25, 0.5, 0.75);
    const EnvMap env = makeEnv(Format::LatLong, 64, [&](const Vec3d&) { return c; });
    for (double rough : {0.0, 0.25, 0.5, 0.8, 1.0}) {
        PreviewOptions o = ggxOptions(rough);
        o.skybox = false;  // every covered pixel is the object's
        o.specularSize = 16;
        const Image img = renderPreview(env, o, device);
        int covered = 0;
        for (int y = 0; y < o.height; ++y)
            for (int x = 0; x < o.width; ++x) {
                if (img.at(x, y)[0] == 0.0f) continue;
                ++covered;
                // The chain of a constant is that constant (normalised weights): float rounding.
                for (int k = 0; k < 3; ++k) ASSERT_NEAR(img.at(x, y)[k], c[k], 1e-5) << rough << " " << x << "," << y;
            }
        EXPECT_GT(covered, 500) << rough;
    }
}
}  // namespace

TEST(PreviewCpu, GgxInAConstantEnvironmentIsThatConstantAtEveryRoughness) { checkWhiteFurnace(PreviewDevice::Cpu); }

TEST(PreviewGpu, GgxInAConstantEnvironmentIsThatConstantAtEveryRoughness) {
    REQUIRE_GPU();
    checkWhiteFurnace(PreviewDevice::Gpu);
}

TEST(PreviewCpu, GgxAtRoughnessZeroIsTheMirror) {
    const EnvMap env = makeEnv(Format::Cube, 32, capEnv);
    PreviewOptions mirror = ggxOptions(0.0);
    mirror.material = PreviewMaterial::Mirror;
    const Image want = renderPreview(env, mirror, PreviewDevice::Cpu);
    // A given chain whose level 0 is the map itself: the same lookups, the same picture.
    auto given = std::make_shared<SpecularChain>(prefilterSpecular(env, [] {
        SpecularOptions so;
        so.size = 32;
        so.levels = 3;
        return so;
    }()));
    given->levels[0] = env;
    PreviewOptions o = ggxOptions(0.0);
    o.specular = given;
    EXPECT_EQ(maxDiff(renderPreview(env, o, PreviewDevice::Cpu), want), 0.0);
    // The computed chain at the map's size: level 0 is the map resampled by the area filter
    // onto its own grid, which gives the texels back.
    o.specular = nullptr;
    o.specularSize = 32;
    EXPECT_EQ(maxDiff(renderPreview(env, o, PreviewDevice::Cpu), want), 0.0);
    // And not at roughness 0.25: the highlight is blurred.
    o.roughness = 0.25;
    EXPECT_GT(maxDiff(renderPreview(env, o, PreviewDevice::Cpu), want), 1.0);
}

TEST(PreviewCpu, GgxBlendsLinearlyBetweenTheLevelsBracketingTheRoughness) {
    const EnvMap env = makeEnv(Format::Cube, 16, smoothEnv);
    PreviewOptions o = ggxOptions(0.0);
    o.width = o.height = 16;
    o.skybox = false;
    o.specular = constantChain(16, {1, 2, 3, 4}, {0.0, 0.2, 0.6, 1.0});
    // r: the value (l0 + (r - r_l0) / (r_l1 - r_l0) levels up), clamped at the ends.
    for (auto [r, v] : {std::pair{0.0, 1.0}, {0.1, 1.5}, {0.4, 2.5}, {0.7, 3.25}, {1.0, 4.0}}) {
        o.roughness = r;
        for (PreviewDevice device : {PreviewDevice::Cpu, PreviewDevice::Gpu}) {
            if (device == PreviewDevice::Gpu && !gpuAvailable()) continue;
            const Image img = renderPreview(env, o, device);
            const float* p = img.at(8, 8);
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], (k + 1) * v, 1e-5) << r << " " << toString(device);
        }
    }
    // Levels whose roughness does not increase are refused.
    o.specular = constantChain(16, {1, 2}, {0.5, 0.5});
    EXPECT_THROW(renderPreview(env, o, PreviewDevice::Cpu), Error);
}

TEST(PreviewCpu, GgxHighlightPeakFallsAsRoughnessRises) {
    const EnvMap env = makeEnv(Format::Cube, 64, capEnv);
    double lastPeak = 1e30;
    for (double rough : {0.0, 0.25, 0.5, 1.0}) {
        PreviewOptions o = ggxOptions(rough);
        o.width = o.height = 64;
        o.camera.yaw = 0;
        o.skybox = false;
        const Image img = renderPreview(env, o, PreviewDevice::Cpu);
        double peak = 0;
        for (float v : img.pixels()) peak = std::max(peak, double(v));
        EXPECT_LT(peak, 0.9 * lastPeak) << rough;
        lastPeak = peak;
    }
    EXPECT_GT(lastPeak, 0.1);  // the widest lobe still sees the cap: more than the sky alone
}

TEST(PreviewCpu, GgxSplitSumScalesTheRadianceByF0APlusB) {
    // In a constant environment c every object pixel is c (F0 A + B), A and B read from the
    // DFG table at the pixel's n.v (from the analytic sphere) and the roughness.
    const Vec3d c(1.0, 0.5, 0.25);
    const EnvMap env = makeEnv(Format::Cube, 16, [&](const Vec3d&) { return c; });
    PreviewOptions o = ggxOptions(0.5);
    o.width = o.height = 33;
    o.camera.yaw = 0;
    o.camera.pitch = 0;
    o.skybox = false;
    o.brdf = PreviewBrdf::SplitSum;
    o.specularF0 = Vec3d(0.9, 0.5, 0.04);
    const Image img = renderPreview(env, o, PreviewDevice::Cpu);
    DfgOptions d;
    d.size = 64;
    d.samples = 512;
    const Image dfg = dfgTable(d);
    auto tap = [&](int i, int j, int k) { return double(dfg.at(std::clamp(i, 0, 63), std::clamp(j, 0, 63))[k]); };
    auto bilinear = [&](double nv, double r, int k) {  // texel centres at (i + 1/2) / 64
        const double x = nv * 64 - 0.5, y = r * 64 - 0.5;
        const int i = int(std::floor(x)), j = int(std::floor(y));
        const double fx = x - i, fy = y - j;
        return (1 - fy) * ((1 - fx) * tap(i, j, k) + fx * tap(i + 1, j, k)) + fy * ((1 - fx) * tap(i, j + 1, k) + fx * tap(i + 1, j + 1, k));
    };
    const TestCamera cam(o);
    int checked = 0;
    double centre = 0, grazing = 0, grazingNv = 1;
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            const Vec3d dir = cam.ray(x, y);
            const double b = glm::dot(cam.eye, dir), disc = b * b - (glm::dot(cam.eye, cam.eye) - 1.0);
            if (disc < 0) continue;
            const Vec3d n = glm::normalize(cam.eye + (-b - std::sqrt(disc)) * dir);
            const double nv = -glm::dot(n, dir);
            if (nv < 0.05) continue;  // pixels at the silhouette: float rounding of the hit
            const double A = bilinear(nv, 0.5, 0), B = bilinear(nv, 0.5, 1);
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(img.at(x, y)[k], c[k] * (o.specularF0[k] * A + B), 1e-5) << x << "," << y << " " << k;
            ++checked;
            if (x == 16 && y == 16) centre = img.at(x, y)[2] / c[2];
            if (nv < grazingNv) {
                grazingNv = nv;
                grazing = img.at(x, y)[2] / c[2];
            }
        }
    EXPECT_GT(checked, 300);
    // The dielectric channel (F0 = 0.04) brightens towards grazing incidence (B, Schlick's term).
    EXPECT_GT(grazing, 1.5 * centre);
    std::cout << "[ preview ] ggx split sum, F0 = 0.04, r = 0.5: " << centre << " at n.v = 1, " << grazing
              << " at n.v = " << grazingNv << "\n";
}

TEST(PreviewCpu, GgxChainReadFromAFileEqualsTheChainComputedInProcess) {
    const EnvMap env = makeEnv(Format::LatLong, 64, capEnv);
    SpecularOptions so;
    so.size = 16;  // what the preview computes for specularSize 16
    const SpecularChain chain = prefilterSpecular(env, so);
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("envmap_preview_ggx_" + std::to_string(::getpid()) + ".exr")).string();
    writeCubeMipChain(chain.levels, path);  // float texels (WriteOptions::half is false)
    auto read = std::make_shared<SpecularChain>();
    read->levels = readCubeMipChain(path);
    ASSERT_EQ(read->levels.size(), chain.levels.size());
    read->info = chain.info;  // the roughness of each level, r_l = l / (L - 1)
    // The chain stored in Direct3D's convention (envmap ibl --convention direct3d) is brought
    // back into libenvmap's frame.
    std::vector<EnvMap> stored;
    for (const EnvMap& m : chain.levels) stored.push_back(inConvention(m, Convention::Direct3d));
    writeCubeMipChain(stored, path);
    auto d3d = std::make_shared<SpecularChain>();
    d3d->levels = readCubeMipChain(path);
    d3d->info = chain.info;
    std::filesystem::remove(path);
    for (double rough : {0.0, 0.3, 0.75}) {
        PreviewOptions computed = ggxOptions(rough);
        computed.specularSize = 16;
        PreviewOptions given = ggxOptions(rough);
        given.specular = read;
        const Image want = renderPreview(env, computed, PreviewDevice::Cpu);
        EXPECT_EQ(maxDiff(want, renderPreview(env, given, PreviewDevice::Cpu)), 0.0) << rough;
        given.specular = d3d;
        EXPECT_EQ(maxDiff(want, renderPreview(env, given, PreviewDevice::Cpu)), 0.0) << rough << " direct3d";
    }
}

TEST(PreviewGpu, GgxAgreesWithTheCpuAwayFromSilhouettes) {
    REQUIRE_GPU();
    // Bound 1e-3 absolute on values of about 0.5..2, as for the other materials: both read
    // the same texels of the same chain (measured on llvmpipe: printed below).
    constexpr double kBound = 1e-3;
    const EnvMap env = makeEnv(Format::LatLong, 128, smoothEnv);
    double worst[2] = {0, 0};
    for (PreviewBrdf brdf : {PreviewBrdf::None, PreviewBrdf::SplitSum})
        for (PreviewObject ob : {PreviewObject::Sphere, PreviewObject::Torus})
            for (double rough : {0.0, 0.3, 0.7, 1.0}) {
                PreviewOptions o = ggxOptions(rough);
                o.width = o.height = 64;
                o.object = ob;
                o.brdf = brdf;
                o.specularSize = 32;
                o.camera.yaw = 140;
                o.camera.pitch = 25;
                const Agreement a = agreement(env, o);
                worst[int(brdf)] = std::max(worst[int(brdf)], a.maxAway);
                EXPECT_LT(a.maxAway, kBound) << toString(ob) << " " << rough << " " << toString(brdf);
                EXPECT_GT(a.object, 400) << toString(ob);
                EXPECT_LT(a.silhouette, a.object / 2) << toString(ob);
            }
    std::cout << "[ preview ] ggx: largest |gpu - cpu| away from silhouettes (" << gpuInfo().glRenderer
              << "): radiance " << worst[0] << ", split sum " << worst[1] << "\n";
}
