// Baking: option checks, the shading model's pieces, and the Embree baker against analytic
// scenes (closed emissive box, empty scene with a background, lit walls, ambient, shadows,
// the near plane), thread-count determinism.
#include "support/analytic_env.h"

#include "bake/bakers.h"
#include "bake/shading.h"

#include <envmap/bake.h>
#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace envmap {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// A quad p0..p3 (counter-clockwise = front) as two triangles with its flat normal.
SceneMesh quad(Vec3f p0, Vec3f p1, Vec3f p2, Vec3f p3, int material) {
    SceneMesh m;
    m.name = "quad";
    m.material = material;
    m.positions = {p0, p1, p2, p3};
    const Vec3f n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    m.normals = {n, n, n, n};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

// Six quads of the box [lo, hi], fronts facing inwards or outwards.
void addBox(Scene& s, Vec3f lo, Vec3f hi, bool inward, int material) {
    auto c = [&](int k) { return Vec3f(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z); };
    const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& f : q) {
        if (inward) s.meshes.push_back(quad(c(f[3]), c(f[2]), c(f[1]), c(f[0]), material));
        else s.meshes.push_back(quad(c(f[0]), c(f[1]), c(f[2]), c(f[3]), material));
    }
}

int addMaterial(Scene& s, Vec3f base, Vec3f emissive = Vec3f(0.0f)) {
    SceneMaterial m;
    m.baseColor = base;
    m.emissive = emissive;
    s.materials.push_back(m);
    return int(s.materials.size()) - 1;
}

// The wall z = zWall, |x|, |y| <= 50, front facing +Z (towards the probe at the origin).
void addWall(Scene& s, float zWall, int material) {
    s.meshes.push_back(quad({-50, -50, zWall}, {50, -50, zWall}, {50, 50, zWall}, {-50, 50, zWall}, material));
}

bool haveEmbree() { return bakeAvailable(BakeMethod::Embree); }
#define REQUIRE_EMBREE() \
    if (!haveEmbree()) GTEST_SKIP() << "Embree is not built into this library"

BakeOptions embreeOptions(int size, int spp = 1) {
    BakeOptions o;
    o.method = BakeMethod::Embree;
    o.size = size;
    o.spp = spp;
    o.threads = 2;
    return o;
}

// Direction through the centre of texel (x, y) of `face`, and where it meets the plane z = zPlane.
Vec3d texelDir(int face, int x, int y, int n, Grid g = Grid::Cell) {
    return cube::toDirection(face, gridCentre<double>(g, x, n), gridCentre<double>(g, y, n));
}

TEST(BakeOptions, InvalidOptionsAreUsageErrors) {
    Scene s;
    auto kind = [&](BakeOptions o) {
        try {
            bake(s, o);
        } catch (const Error& e) {
            return e.kind();
        }
        return Error::Kind::Internal;
    };
    BakeOptions o = embreeOptions(8);
    o.spp = 2;
    EXPECT_EQ(kind(o), Error::Kind::Usage);
    o = embreeOptions(0);
    EXPECT_EQ(kind(o), Error::Kind::Usage);
    o = embreeOptions(8);
    o.nearPlane = 0.0;
    EXPECT_EQ(kind(o), Error::Kind::Usage);
    o = embreeOptions(8);
    o.position.x = std::nan("");
    EXPECT_EQ(kind(o), Error::Kind::Usage);
    o = embreeOptions(8);
    o.method = BakeMethod::Raster;
    o.shadows = true;
    EXPECT_EQ(kind(o), Error::Kind::Usage);  // shadows are the ray tracer's own option
    if (!haveEmbree()) {
        EXPECT_EQ(kind(embreeOptions(8)), Error::Kind::Unsupported);
    }
}

TEST(BakeShading, TextureLookupIsGlLinearWithWrapModes) {
    Image im(2, 2, 4, 1.0f);
    const float v[4] = {1, 2, 3, 4};  // red channel: row 0 = 1 2, row 1 = 3 4
    for (int i = 0; i < 4; ++i) im.at(i % 2, i / 2)[0] = v[i];
    SceneTexture t;
    t.image = std::make_shared<const Image>(im);
    using baking::sampleTexture;
    EXPECT_FLOAT_EQ(sampleTexture(t, 0.25f, 0.25f).x, 1.0f);   // texel centres are exact
    EXPECT_FLOAT_EQ(sampleTexture(t, 0.75f, 0.75f).x, 4.0f);
    EXPECT_FLOAT_EQ(sampleTexture(t, 0.5f, 0.5f).x, 2.5f);     // the middle averages all four
    EXPECT_FLOAT_EQ(sampleTexture(t, 0.0f, 0.25f).x, 1.5f);    // repeat: the edge mixes column 0 and 1
    EXPECT_FLOAT_EQ(sampleTexture(t, 1.25f, 0.25f).x, 1.0f);   // and repeats with period 1
    t.wrapU = TextureWrap::Clamp;
    EXPECT_FLOAT_EQ(sampleTexture(t, 0.0f, 0.25f).x, 1.0f);
    EXPECT_FLOAT_EQ(sampleTexture(t, -3.0f, 0.25f).x, 1.0f);
    t.wrapU = TextureWrap::Mirror;
    EXPECT_FLOAT_EQ(sampleTexture(t, 1.25f, 0.25f).x, 2.0f);   // mirrored: (1, 1.5) reads column 1
    EXPECT_FLOAT_EQ(sampleTexture(t, -0.25f, 0.25f).x, 1.0f);
    SceneTexture missing;
    EXPECT_FLOAT_EQ(sampleTexture(missing, 0.3f, 0.3f).y, 1.0f);  // no image: white
}

TEST(BakeShading, CubeTexelSolidAnglesSumToTheSphere) {
    for (Grid g : {Grid::Cell, Grid::Node})
        for (int n : {1, 3, 16}) {
            if (g == Grid::Node && n < 2) continue;
            double sum = 0.0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) sum += baking::cubeTexelSolidAngle(g, x, y, n);
            EXPECT_NEAR(6.0 * sum, 4.0 * kPiD, 1e-12) << toString(g) << " " << n;
        }
}

TEST(BakeShading, BackgroundMeanIsTheSphereAverage) {
    // Mean over the sphere of the analytic smooth terms: 1.2 + 0.3 <y^2> = 1.3, scaled by
    // (1 + 0.1 k); the odd and mixed terms average to zero.
    test::AnalyticEnv env;
    for (Format f : {Format::LatLong, Format::Cube}) {
        const EnvMap m = test::makeAnalytic(f, f == Format::Cube ? 64 : 256, env);
        const Vec3f mean = baking::backgroundMean(m);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean[k], 1.3 * (1.0 + 0.1 * k), 2e-3) << toString(f) << " " << k;
    }
}

TEST(BakeEmbree, ClosedEmissiveBoxEveryTexelIsTheEmission) {
    REQUIRE_EMBREE();
    Scene s;
    const Vec3f e(2.0f, 3.0f, 0.5f);
    addBox(s, {-1, -1, -3}, {2, 1, 1}, true, addMaterial(s, Vec3f(0.7f), e));
    BakeOptions o = embreeOptions(16, 4);
    o.position = {0.3, -0.2, 0.1};
    BakeReport r;
    const EnvMap m = bake(s, o, &r);
    ASSERT_EQ(m.format(), Format::Cube);
    ASSERT_EQ(m.channels(), 3);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                for (int k = 0; k < 3; ++k) ASSERT_EQ(m.face(f).at(x, y)[k], e[k]) << f << " " << x << " " << y;
    EXPECT_EQ(r.primaryRays, 6 * 16 * 16 * 4);
    EXPECT_EQ(r.missSamples, 0);
    EXPECT_EQ(r.backfaceSamples, 0);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_GT(r.mraysPerSecond, 0.0);
}

TEST(BakeEmbree, EmptySceneReproducesTheBackground) {
    REQUIRE_EMBREE();
    test::AnalyticEnv env;
    Scene s;
    s.background = std::make_shared<const EnvMap>(test::makeAnalytic(Format::LatLong, 128, env));
    BakeReport r;
    const EnvMap one = bake(s, embreeOptions(32, 1), &r);
    EXPECT_EQ(r.missSamples, r.samples);
    ConvertOptions co;
    co.to = Format::Cube;
    co.size = 32;
    const EnvMap ref = convert(*s.background, co);
    // One ray per texel centre looks the background up exactly as the bilinear conversion does.
    double maxDiff = 0.0, maxConv = 0.0, maxBake16 = 0.0;
    BakeReport r16;
    const EnvMap sixteen = bake(s, embreeOptions(32, 16), &r16);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const Vec3d d = texelDir(f, x, y, 32);
                for (int k = 0; k < 3; ++k) {
                    const double a = env(d, k);
                    maxDiff = std::max(maxDiff, double(std::abs(one.face(f).at(x, y)[k] - ref.face(f).at(x, y)[k])));
                    maxConv = std::max(maxConv, std::abs(ref.face(f).at(x, y)[k] - a) / a);
                    maxBake16 = std::max(maxBake16, std::abs(sixteen.face(f).at(x, y)[k] - a) / a);
                }
            }
    EXPECT_LE(maxDiff, 1e-6);
    // 16 rays average over the texel: within the conversion's own error plus the curvature
    // of the smooth terms over one texel (~2.8 degrees).
    EXPECT_LT(maxConv, 5e-3);
    EXPECT_LT(maxBake16, maxConv + 5e-3);
    // The ambient term is the background's mean (1.3 for channel 0).
    EXPECT_NEAR(r.ambient.x, 1.3, 2e-3);
}

TEST(BakeEmbree, LitWallIsAlbedoTimesIrradianceTimesCosineOverPi) {
    REQUIRE_EMBREE();
    const Vec3f albedo(0.8f, 0.5f, 0.2f);
    const int n = 24;
    for (int which = 0; which < 2; ++which) {
        Scene s;
        addWall(s, -1.0f, addMaterial(s, albedo));
        SceneLight l;
        const double theta = 30.0 * kPiD / 180.0;
        if (which == 0) {
            l.type = LightType::Directional;
            l.direction = Vec3f(float(std::sin(theta)), 0.0f, float(-std::cos(theta)));
            l.color = Vec3f(2.0f);
        } else {
            l.type = LightType::Point;
            l.position = {0.0f, 0.0f, -0.5f};  // between the probe and the wall
            l.color = Vec3f(3.0f);
        }
        s.lights.push_back(l);
        BakeReport r;
        const EnvMap m = bake(s, embreeOptions(n), &r);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d d = texelDir(cube::NegZ, x, y, n);
                const Vec3d p = d / -d.z;  // on the wall z = -1
                double expected;           // E max(N.L, 0) / pi per unit albedo
                if (which == 0) {
                    expected = 2.0 * std::cos(theta) / kPiD;
                } else {
                    const Vec3d v = Vec3d(0, 0, -0.5) - p;
                    const double r2 = glm::dot(v, v);
                    expected = 3.0 / r2 * (v.z / std::sqrt(r2)) / kPiD;
                }
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(m.face(cube::NegZ).at(x, y)[k], albedo[k] * expected, 2e-4 * expected + 1e-7)
                        << "light " << which << " texel " << x << "," << y;
            }
        // Looking away from the wall: nothing, and no background.
        EXPECT_EQ(m.face(cube::PosZ).at(n / 2, n / 2)[0], 0.0f);
        EXPECT_EQ(r.backfaceSamples, 0);
    }
}

TEST(BakeEmbree, AmbientIsTheBackgroundMeanTimesAlbedo) {
    REQUIRE_EMBREE();
    Scene s;
    const Vec3f albedo(0.5f, 0.25f, 1.0f);
    // Floor y = -1 facing up.
    s.meshes.push_back(quad({-50, -1, 50}, {50, -1, 50}, {50, -1, -50}, {-50, -1, -50}, addMaterial(s, albedo)));
    EnvMap bg(Format::Cube, 8, 3);
    for (float& v : bg.storage().pixels()) v = 0.7f;
    s.background = std::make_shared<const EnvMap>(std::move(bg));
    BakeReport r;
    const EnvMap m = bake(s, embreeOptions(8), &r);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.ambient[k], 0.7f, 1e-6f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            for (int k = 0; k < 3; ++k) {
                EXPECT_NEAR(m.face(cube::NegY).at(x, y)[k], albedo[k] * 0.7f, 1e-6f);
                EXPECT_NEAR(m.face(cube::PosY).at(x, y)[k], 0.7f, 1e-6f);  // sky: the background itself
            }
}

TEST(BakeEmbree, BacksOfSurfacesAreShadedTwoSidedAndCounted) {
    REQUIRE_EMBREE();
    Scene s;
    const Vec3f albedo(0.6f);
    // Front faces -Z: the probe at the origin sees its back.
    s.meshes.push_back(quad({-50, 50, -1}, {50, 50, -1}, {50, -50, -1}, {-50, -50, -1}, addMaterial(s, albedo)));
    SceneLight l;
    l.direction = {0, 0, -1};  // from the probe's side
    l.color = Vec3f(1.0f);
    s.lights.push_back(l);
    BakeReport r;
    const EnvMap m = bake(s, embreeOptions(8), &r);
    // The -Z face and the half of each side face towards -Z see the (wide) wall's back.
    EXPECT_EQ(r.backfaceSamples, 8 * 8 + 4 * 8 * 4);
    EXPECT_NEAR(m.face(cube::NegZ).at(3, 4)[0], 0.6 / kPiD, 1e-6);
    EXPECT_TRUE(r.warnings.empty());  // one face of six is not "inside geometry"
}

TEST(BakeEmbree, ProbeInsideAClosedObjectGivesAWarningAndAFiniteMap) {
    REQUIRE_EMBREE();
    Scene s;
    addBox(s, {-1, -1, -1}, {1, 1, 1}, false, addMaterial(s, Vec3f(0.5f), Vec3f(0.25f)));
    BakeReport r;
    const EnvMap m = bake(s, embreeOptions(8), &r);
    EXPECT_EQ(r.backfaceSamples, r.samples);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings[0].find("inside geometry"), std::string::npos);
    for (float v : m.storage().pixels()) EXPECT_FLOAT_EQ(v, 0.25f);
}

TEST(BakeEmbree, ShadowRaysOnlyWhenAsked) {
    REQUIRE_EMBREE();
    Scene s;
    const Vec3f albedo(0.9f);
    const int mat = addMaterial(s, albedo);
    s.meshes.push_back(quad({-50, -1, 50}, {50, -1, 50}, {50, -1, -50}, {-50, -1, -50}, mat));  // floor
    s.meshes.push_back(quad({-0.3f, 1, -0.3f}, {0.3f, 1, -0.3f}, {0.3f, 1, 0.3f}, {-0.3f, 1, 0.3f}, mat));  // plate above
    SceneLight l;
    l.direction = {0, -1, 0};
    l.color = Vec3f(1.0f);
    s.lights.push_back(l);
    const int n = 20;
    for (bool shadows : {false, true}) {
        BakeOptions o = embreeOptions(n);
        o.shadows = shadows;
        BakeReport r;
        const EnvMap m = bake(s, o, &r);
        EXPECT_EQ(r.shadowRays > 0, shadows);
        int shadowed = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d d = texelDir(cube::NegY, x, y, n);
                const Vec3d p = d / -d.y;  // on the floor
                const bool under = std::abs(p.x) < 0.3 && std::abs(p.z) < 0.3;
                const float v = m.face(cube::NegY).at(x, y)[0];
                if (shadows && under) {
                    EXPECT_EQ(v, 0.0f);
                    ++shadowed;
                } else {
                    EXPECT_NEAR(v, 0.9 / kPiD, 1e-6);
                }
            }
        if (shadows) {
            EXPECT_EQ(shadowed, 36);  // |face coordinate| < 0.3 on a 20-texel face: 6 x 6 texels
        }
    }
    BakeOptions o = embreeOptions(8);
    o.method = BakeMethod::Raster;
    o.shadows = true;
    EXPECT_THROW(bake(s, o), Error);
}

TEST(BakeEmbree, NearPlaneIsAPlaneAlongTheFaceAxis) {
    REQUIRE_EMBREE();
    Scene s;
    addWall(s, -0.5f, addMaterial(s, Vec3f(0.0f), Vec3f(1.0f)));
    for (double near : {0.45, 0.55}) {
        BakeOptions o = embreeOptions(8);
        o.nearPlane = near;
        BakeReport r;
        const EnvMap m = bake(s, o, &r);
        // A plane at 0.45 keeps the whole wall (even the face corners, 0.5 * sqrt(3) away along
        // their rays); one at 0.55 removes it everywhere, corners included.
        const float want = near < 0.5 ? 1.0f : 0.0f;
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) EXPECT_EQ(m.face(cube::NegZ).at(x, y)[0], want) << near;
    }
}

TEST(BakeEmbree, OutputDoesNotDependOnThreadCount) {
    REQUIRE_EMBREE();
    const Scene s = loadScene(std::string(ENVMAP_SOURCE_DIR) + "/data/scenes/room/room.obj");
    Scene lit = s;
    SceneLight l;
    l.type = LightType::Point;
    l.position = {0.3f, 2.5f, 0.2f};
    l.color = Vec3f(4.0f);
    lit.lights.push_back(l);
    BakeOptions o = embreeOptions(24, 4);
    o.position = {0, 1.5, 0};
    o.jitter = true;
    o.shadows = true;
    std::vector<float> first;
    for (int threads : {1, 2, 3}) {
        o.threads = threads;
        const EnvMap m = bake(lit, o);
        if (first.empty()) first = m.storage().pixels();
        else EXPECT_EQ(std::memcmp(first.data(), m.storage().pixels().data(), first.size() * sizeof(float)), 0)
            << threads << " threads";
    }
}

TEST(BakeEmbree, NodeGridPutsTexelCentresOnTheFaceEdges) {
    REQUIRE_EMBREE();
    // A background that is the direction's x component + 2: the texel (0, y) of +Z on the
    // node grid looks exactly along the face edge, where x = -z.
    Scene s;
    EnvMap bg(Format::Cube, 64, 3);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const Vec3d d = texelDir(f, x, y, 64);
                for (int k = 0; k < 3; ++k) bg.face(f).at(x, y)[k] = float(d.x + 2.0);
            }
    s.background = std::make_shared<const EnvMap>(std::move(bg));
    BakeOptions o = embreeOptions(9);
    o.grid = Grid::Node;
    const EnvMap m = bake(s, o);
    EXPECT_EQ(m.grid(), Grid::Node);
    const Vec3d d = cube::toDirection(cube::PosZ, 0.0, 0.5);
    EXPECT_NEAR(d.x, -std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(m.face(cube::PosZ).at(0, 4)[0], d.x + 2.0, 2e-3);
}

TEST(BakeEmbree, CancelIsAnOutputError) {
    REQUIRE_EMBREE();
    Scene s;
    BakeOptions o = embreeOptions(32);
    o.progress = [](double) { return false; };
    try {
        bake(s, o);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Output);
    }
}

// ---------------------------------------------------------------- raster vs Embree

bool haveRaster() { return bakeAvailable(BakeMethod::Raster); }

// Per-texel agreement of two cube bakes. "Edge" texels are those near a break in the
// reference's smooth variation (second differences beyond 2%): there a surface boundary
// (silhouette, depth or material edge) passes through, and a sample direction grazing it may
// land on either side in rasterisation and ray tracing. Totals weight texels by solid angle.
struct Agreement {
    std::int64_t texels = 0, edge = 0, overAll = 0, overInterior = 0;
    double maxInteriorRel = 0.0;
    double totalRel[3] = {0, 0, 0};
};

Agreement agree(const EnvMap& a, const EnvMap& ref, double rel, double abs) {
    Agreement r;
    const int n = ref.faceWidth();
    double ta[3] = {0, 0, 0}, tr[3] = {0, 0, 0};
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float* pr = ref.face(f).at(x, y);
                const float* pa = a.face(f).at(x, y);
                // An edge breaks the smooth variation: a large second difference centred on
                // this texel or on a neighbour (face borders count as edges).
                // (Stencils that would leave the face are skipped.)
                bool edge = false;
                auto in = [&](int v) { return v >= 0 && v < n; };
                for (int c = -1; c <= 1 && !edge; ++c)
                    for (int k = 0; k < 3 && !edge; ++k) {
                        auto at = [&](int xx, int yy) { return double(ref.face(f).at(xx, yy)[k]); };
                        const double tol = 0.02 * (std::abs(pr[k]) + 0.05);
                        for (int d = -1; d <= 1; ++d) {
                            if (in(x + c - 1) && in(x + c + 1) && in(y + d))
                                edge |= std::abs(at(x + c - 1, y + d) + at(x + c + 1, y + d) - 2 * at(x + c, y + d)) > tol;
                            if (in(y + c - 1) && in(y + c + 1) && in(x + d))
                                edge |= std::abs(at(x + d, y + c - 1) + at(x + d, y + c + 1) - 2 * at(x + d, y + c)) > tol;
                        }
                    }
                bool over = false;
                for (int k = 0; k < 3; ++k) {
                    const double d = std::abs(double(pa[k]) - double(pr[k]));
                    over |= d > rel * std::abs(pr[k]) + abs;
                    if (!edge) r.maxInteriorRel = std::max(r.maxInteriorRel, d / (std::abs(pr[k]) + abs));
                }
                ++r.texels;
                r.edge += edge;
                r.overAll += over;
                r.overInterior += over && !edge;
                const double w = baking::cubeTexelSolidAngle(ref.grid(), x, y, n);
                for (int k = 0; k < 3; ++k) {
                    ta[k] += w * pa[k];
                    tr[k] += w * pr[k];
                }
            }
    for (int k = 0; k < 3; ++k) r.totalRel[k] = std::abs(ta[k] - tr[k]) / tr[k];
    return r;
}

TEST(BakeRaster, ClosedEmissiveBoxEveryTexelIsTheEmission) {
    if (!haveRaster()) GTEST_SKIP() << "no GL context here";
    Scene s;
    const Vec3f e(2.0f, 3.0f, 0.5f);
    addBox(s, {-1, -1, -3}, {2, 1, 1}, true, addMaterial(s, Vec3f(0.7f), e));
    BakeOptions o = embreeOptions(16, 4);
    o.method = BakeMethod::Raster;
    o.position = {0.3, -0.2, 0.1};
    BakeReport r;
    const EnvMap m = bake(s, o, &r);
    for (float v : m.storage().pixels()) ASSERT_TRUE(v == e.x || v == e.y || v == e.z);
    for (int f = 0; f < 6; ++f)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(m.face(f).at(5, 9)[k], e[k]);
    EXPECT_EQ(r.missSamples, 0);
    EXPECT_EQ(r.backfaceSamples, 0);
    EXPECT_GT(r.framesPerSecond, 0.0);
}

TEST(BakeRaster, AgreesWithEmbreeOnTheBundledScenes) {
    if (!haveRaster() || !haveEmbree()) GTEST_SKIP() << "needs both a GL context and Embree";
    struct Case {
        std::string file;
        Vec3d at;
        int size, spp;
        Grid grid;
    };
    const std::string dir = std::string(ENVMAP_SOURCE_DIR) + "/data/scenes/";
    for (const Case& c : {Case{"room/room.obj", {0.2, 1.4, -0.3}, 32, 4, Grid::Cell},
                          Case{"room/room.obj", {-0.5, 0.8, 0.6}, 24, 1, Grid::Node},
                          Case{"sphere/sphere.gltf", {0.4, 1.2, 2.6}, 48, 1, Grid::Cell}}) {
        Scene s = loadScene(dir + c.file);
        if (s.lights.empty()) {
            SceneLight l;
            l.type = LightType::Point;
            l.position = {0.3f, 2.5f, 0.2f};
            l.color = Vec3f(4.0f, 3.5f, 3.0f);
            s.lights.push_back(l);
        }
        BakeOptions o = embreeOptions(c.size, c.spp);
        o.position = c.at;
        o.grid = c.grid;
        BakeReport re, rr;
        const EnvMap ref = bake(s, o, &re);
        o.method = BakeMethod::Raster;
        const EnvMap ras = bake(s, o, &rr);
        ASSERT_EQ(ras.grid(), c.grid);
        // Away from edges both bakers shade the same point of the same triangle in float:
        // 1e-3 relative (llvmpipe's texture filtering included). Edge texels that differ are
        // counted and must stay below 1% of all texels; the totals over the sphere agree to 1e-3.
        const Agreement a = agree(ras, ref, 1e-3, 1e-4);
        EXPECT_EQ(a.overInterior, 0) << c.file << ": max interior error " << a.maxInteriorRel;
        EXPECT_LE(a.overAll, a.texels / 100) << c.file << " edge texels " << a.edge;
        for (int k = 0; k < 3; ++k) EXPECT_LT(a.totalRel[k], 1e-3) << c.file << " channel " << k;
        EXPECT_EQ(rr.missSamples, re.missSamples > 0 ? rr.missSamples : 0);
        std::printf("[ agreement ] %s %s size %d spp %d: %lld of %lld texels differ beyond the bound (all on edges; "
                    "%lld edge texels), max interior rel %.2e, totals %.1e %.1e %.1e\n",
                    c.file.c_str(), std::string(toString(c.grid)).c_str(), c.size, c.spp, (long long)a.overAll,
                    (long long)a.texels, (long long)a.edge, a.maxInteriorRel, a.totalRel[0], a.totalRel[1], a.totalRel[2]);
    }
}

}  // namespace
}  // namespace envmap
