// Scene loading: the bundled scenes (counts, transforms, normals, lights, textures), glTF and
// OBJ features written on the fly, and bad inputs (each a clear Error or a counted repair).
#include "unit/scene_fixtures.h"

#include <envmap/error.h>
#include <envmap/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <unistd.h>

namespace envmap {
namespace {

using test::GltfMesh;
using test::writeText;

const std::string kData = std::string(ENVMAP_SOURCE_DIR) + "/data/scenes/";

void expectNear3(const Vec3f& a, const Vec3f& b, float tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

const SceneMesh* meshNamed(const Scene& s, const std::string& name) {
    for (const auto& m : s.meshes)
        if (m.name == name) return &m;
    return nullptr;
}

Error::Kind kindOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    return Error::Kind::Internal;  // "did not throw" reads as a failure in every EXPECT below
}

bool threwWith(const std::function<void()>& f, Error::Kind kind, const std::string& part) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind() == kind && std::string(e.what()).find(part) != std::string::npos;
    }
    return false;
}

TEST(SceneObj, RoomCountsMaterialsAndComputedFlatNormals) {
    SceneReport r;
    const Scene s = loadScene(kData + "room/room.obj", {}, &r);
    // 6 walls + lamp + 2 boxes; quads become 2 triangles each.
    EXPECT_EQ(s.meshes.size(), 9u);
    EXPECT_EQ(s.triangleCount(), 6u * 2 + 2 + 2 * 12);
    EXPECT_EQ(s.materials.size(), 6u);
    EXPECT_EQ(r.droppedDegenerate + r.droppedNonFinite, 0);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
    EXPECT_GT(r.computedNormals, 0);
    // The walls face inwards: the floor's normal is +Y, the red left wall's +X.
    const SceneMesh* floor = meshNamed(s, "floor");
    const SceneMesh* left = meshNamed(s, "left");
    ASSERT_TRUE(floor && left);
    for (const auto& n : floor->normals) expectNear3(n, {0, 1, 0}, 1e-6f);
    for (const auto& n : left->normals) expectNear3(n, {1, 0, 0}, 1e-6f);
    expectNear3(s.materials[std::size_t(left->material)].baseColor, {0.75f, 0.1f, 0.1f}, 1e-6f);
    const SceneMesh* lamp = meshNamed(s, "lamp");
    ASSERT_TRUE(lamp);
    expectNear3(s.materials[std::size_t(lamp->material)].emissive, {8, 8, 7}, 1e-6f);
    for (const auto& n : lamp->normals) expectNear3(n, {0, -1, 0}, 1e-6f);
    // Named objects are probe points at their bounding-box centres.
    expectNear3(Vec3f(findNode(s, "lamp")), {0, 2.99f, 0}, 1e-5f);
    expectNear3(Vec3f(s.boundsMin()), {-2, 0, -2}, 0);
    expectNear3(Vec3f(s.boundsMax()), {2, 3, 2}, 0);
    EXPECT_TRUE(threwWith([&] { findNode(s, "nothing"); }, Error::Kind::Usage, "lamp"));
}

TEST(SceneGltf, SphereTransformsTextureLightProbeAndBackground) {
    SceneReport r;
    const Scene s = loadScene(kData + "sphere/sphere.gltf", {}, &r);
    ASSERT_EQ(s.meshes.size(), 1u);
    // 16 stacks x 32 slices, the pole rows single triangles.
    EXPECT_EQ(s.triangleCount(), std::size_t(16 * 32 * 2 - 2 * 32));
    const SceneMesh& m = s.meshes[0];
    ASSERT_EQ(m.uvs.size(), m.positions.size());
    // The node translates the unit sphere by +1 in y; its file normals stay radial.
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const Vec3f c = m.positions[i] - Vec3f(0, 1, 0);
        EXPECT_NEAR(glm::length(c), 1.0f, 1e-5f);
        expectNear3(m.normals[i], c, 1e-5f);
    }
    EXPECT_EQ(r.computedNormals, 0);
    ASSERT_EQ(s.textures.size(), 1u);
    ASSERT_TRUE(s.textures[0].image);
    EXPECT_EQ(s.textures[0].image->width(), 64);
    EXPECT_EQ(s.textures[0].wrapU, TextureWrap::Repeat);
    EXPECT_EQ(s.textures[0].wrapV, TextureWrap::Clamp);
    EXPECT_EQ(r.texturesDecoded, 1);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Directional);
    // Local -Z turned by -45 degrees about X.
    expectNear3(s.lights[0].direction, {0, -std::sqrt(0.5f), -std::sqrt(0.5f)}, 1e-6f);
    expectNear3(s.lights[0].color, {3.0f, 2.85f, 2.7f}, 1e-6f);
    expectNear3(Vec3f(findNode(s, "probe")), {0, 1, 3}, 0);
    ASSERT_TRUE(s.background);
    EXPECT_EQ(s.background->format(), Format::LatLong);
    EXPECT_EQ(s.background->size(), 64);
}

TEST(SceneGltf, TexturesAreNotDecodedWhenNotWanted) {
    SceneOptions o;
    o.textures = false;
    o.sceneBackground = false;
    SceneReport r;
    const Scene s = loadScene(kData + "sphere/sphere.gltf", o, &r);
    EXPECT_EQ(r.texturesDecoded, 0);
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_FALSE(s.textures[0].image);
    EXPECT_FALSE(s.background);
}

GltfMesh oneTriangle() {
    GltfMesh g;
    g.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};  // CCW about +Z
    g.indices = {0, 1, 2};
    return g;
}

TEST(SceneGltf, NodeHierarchyTrsAndMatrixCompose) {
    // Parent: translation (1,2,3); child: rotation 90 degrees about +Y, scale 2.
    const std::string nodes =
        "[{\"name\":\"parent\",\"translation\":[1,2,3],\"children\":[1]},"
        "{\"name\":\"child\",\"mesh\":0,\"rotation\":[0,0.70710678,0,0.70710678],\"scale\":[2,2,2]},"
        "{\"name\":\"matrix\",\"mesh\":0,\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 5,0,0,1]}]";
    const std::string p = writeText("hier.gltf", oneTriangle().json(nodes, "[0,2]"));
    SceneReport r;
    const Scene s = loadScene(p, {}, &r);
    ASSERT_EQ(s.meshes.size(), 2u);
    // Ry(90) maps x -> -z: vertex (1,0,0) -> scale 2 -> (2,0,0) -> (0,0,-2) -> + (1,2,3).
    const SceneMesh& a = s.meshes[0];
    expectNear3(a.positions[0], {1, 2, 3}, 1e-6f);
    expectNear3(a.positions[1], {1, 2, 1}, 1e-6f);
    expectNear3(a.positions[2], {1, 4, 3}, 1e-6f);
    // Flat normal computed (glTF without NORMAL): +Z turned to +X.
    for (const auto& n : a.normals) expectNear3(n, {1, 0, 0}, 1e-6f);
    expectNear3(s.meshes[1].positions[1], {6, 0, 0}, 0);
    expectNear3(Vec3f(findNode(s, "child")), {1, 2, 3}, 1e-6f);
    EXPECT_EQ(r.computedNormals, 6);
}

TEST(SceneGltf, MirroringTransformKeepsFrontFaceAndNormals) {
    GltfMesh g = oneTriangle();
    g.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const std::string p = writeText("mirror.gltf", g.json("[{\"mesh\":0,\"scale\":[1,1,-1]}]", "[0]"));
    const Scene s = loadScene(p);
    ASSERT_EQ(s.meshes.size(), 1u);
    const SceneMesh& m = s.meshes[0];
    // The mirrored normal is -Z; the winding is swapped so that the geometric normal agrees.
    expectNear3(m.normals[0], {0, 0, -1}, 1e-6f);
    const Vec3f gn = glm::cross(m.positions[m.indices[1]] - m.positions[m.indices[0]],
                                m.positions[m.indices[2]] - m.positions[m.indices[0]]);
    EXPECT_LT(gn.z, 0.0f);
}

TEST(SceneGltf, StripsAndFansBecomeTriangles) {
    GltfMesh g;
    g.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0};
    g.mode = 5;  // strip of 5 vertices: 3 triangles, all facing +Z
    Scene s = loadScene(writeText("strip.gltf", g.json("[{\"mesh\":0}]", "[0]")));
    ASSERT_EQ(s.triangleCount(), 3u);
    for (const auto& n : s.meshes[0].normals) expectNear3(n, {0, 0, 1}, 1e-6f);
    g.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    g.mode = 6;  // fan of 4: 2 triangles
    s = loadScene(writeText("fan.gltf", g.json("[{\"mesh\":0}]", "[0]")));
    ASSERT_EQ(s.triangleCount(), 2u);
    for (const auto& n : s.meshes[0].normals) expectNear3(n, {0, 0, 1}, 1e-6f);
}

TEST(SceneGltf, LightsPunctualPointAndSpot) {
    const std::string ext =
        ",\"extensionsUsed\":[\"KHR_lights_punctual\"],\"extensions\":{\"KHR_lights_punctual\":{\"lights\":["
        "{\"type\":\"point\",\"color\":[1,0.5,0.25],\"intensity\":4},{\"type\":\"spot\",\"intensity\":1,\"spot\":{}}]}}";
    const std::string nodes =
        "[{\"mesh\":0},{\"translation\":[0,3,0],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}},"
        "{\"extensions\":{\"KHR_lights_punctual\":{\"light\":1}}}]";
    SceneReport r;
    const Scene s = loadScene(writeText("lights.gltf", oneTriangle().json(nodes, "[0,1,2]", ext)), {}, &r);
    ASSERT_EQ(s.lights.size(), 1u);  // the spot light is reported and skipped
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    expectNear3(s.lights[0].position, {0, 3, 0}, 0);
    expectNear3(s.lights[0].color, {4, 2, 1}, 0);
    bool spotWarned = false;
    for (const auto& w : r.warnings) spotWarned |= w.find("spot") != std::string::npos;
    EXPECT_TRUE(spotWarned);
}

TEST(SceneBadInput, MalformedFilesAreInputErrors) {
    EXPECT_EQ(kindOf([] { loadScene(writeText("broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [")); }),
              Error::Kind::Input);
    EXPECT_EQ(kindOf([] { loadScene(writeText("garbage.glb", "glTF but not really a binary glTF file")); }),
              Error::Kind::Input);
    EXPECT_EQ(kindOf([] { loadScene(writeText("empty.gltf", "")); }), Error::Kind::Input);
    EXPECT_EQ(kindOf([] { loadScene(test::tempPath("does-not-exist.obj")); }), Error::Kind::Input);
    EXPECT_EQ(kindOf([] { loadScene(writeText("scene.fbx", "x")); }), Error::Kind::Usage);
}

TEST(SceneBadInput, OutOfRangeIndicesAreInputErrors) {
    GltfMesh g = oneTriangle();
    g.indices = {0, 1, 7};
    EXPECT_TRUE(threwWith([&] { loadScene(writeText("badindex.gltf", g.json("[{\"mesh\":0}]", "[0]"))); },
                          Error::Kind::Input, "out of range"));
    // An accessor that claims more indices than its buffer view holds.
    g.indices = {0, 1, 2};
    EXPECT_TRUE(threwWith([&] { loadScene(writeText("overrun.gltf", g.json("[{\"mesh\":0}]", "[0]", "", 3000))); },
                          Error::Kind::Input, "past the end"));
    EXPECT_TRUE(threwWith([&] { loadScene(writeText("badnode.gltf", g.json("[{\"mesh\":0,\"children\":[9]}]", "[0]"))); },
                          Error::Kind::Input, "node 9"));
    EXPECT_TRUE(threwWith([&] { loadScene(writeText("badmesh.gltf", g.json("[{\"mesh\":4}]", "[0]"))); },
                          Error::Kind::Input, "mesh 4"));
    EXPECT_EQ(kindOf([] { loadScene(writeText("badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")); }),
              Error::Kind::Input);
    EXPECT_EQ(kindOf([] { loadScene(writeText("badnormal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//5\n")); }),
              Error::Kind::Input);
}

TEST(SceneBadInput, NodeCycleIsReportedNotFollowed) {
    SceneReport r;
    const Scene s = loadScene(writeText("cycle.gltf", oneTriangle().json(
                                                          "[{\"mesh\":0,\"children\":[1]},{\"children\":[0]}]", "[0]")),
                              {}, &r);
    EXPECT_EQ(s.meshes.size(), 1u);
    EXPECT_FALSE(r.warnings.empty());
}

TEST(SceneBadInput, NanAndDegenerateTrianglesAreDroppedAndCounted) {
    GltfMesh g;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    g.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, nan, 0, 0, 2, 0, 0, 1, 1, 0, 0, inf, 0};
    g.indices = {0, 1, 2,   // good
                 0, 1, 3,   // NaN vertex
                 0, 1, 4,   // collinear: zero area
                 1, 1, 2,   // repeated vertex: zero area
                 1, 5, 2,   // good
                 6, 1, 2};  // Inf vertex
    SceneReport r;
    const Scene s = loadScene(writeText("nan.gltf", g.json("[{\"mesh\":0}]", "[0]")), {}, &r);
    EXPECT_EQ(s.triangleCount(), 2u);
    EXPECT_EQ(r.trianglesRead, 6);
    EXPECT_EQ(r.droppedNonFinite, 2);
    EXPECT_EQ(r.droppedDegenerate, 2);
    EXPECT_GE(r.warnings.size(), 2u);
    for (const auto& m : s.meshes)
        for (const auto& p : m.positions) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    // The same degenerate faces in an OBJ.
    SceneReport ro;
    const Scene o = loadScene(writeText("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 2 2 3\n"),
                              {}, &ro);
    EXPECT_EQ(o.triangleCount(), 1u);
    EXPECT_EQ(ro.droppedDegenerate, 2);
}

TEST(SceneBadInput, BadNormalsAreRepairedFromFaces) {
    GltfMesh g = oneTriangle();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    g.normals = {0, 0, 1, 0, 0, 0, nan, 0, 0};
    SceneReport r;
    const Scene s = loadScene(writeText("badnormals.gltf", g.json("[{\"mesh\":0}]", "[0]")), {}, &r);
    EXPECT_EQ(r.repairedNormals, 2);
    ASSERT_EQ(s.meshes.size(), 1u);
    for (const auto& n : s.meshes[0].normals) expectNear3(n, {0, 0, 1}, 1e-6f);
}

TEST(SceneBadInput, MissingTextureIsWhiteWithAWarning) {
    writeText("missing.mtl", "newmtl m\nKd 0.5 0.25 1\nmap_Kd no-such-texture.png\n");
    SceneReport r;
    const Scene s = loadScene(writeText("missing.obj", "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
                                                       "vt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n"),
                              {}, &r);
    EXPECT_EQ(r.texturesMissing, 1);
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_FALSE(s.textures[0].image);
    ASSERT_EQ(s.materials.size(), 1u);
    expectNear3(s.materials[0].baseColor, {0.5f, 0.25f, 1}, 0);
    bool named = false;
    for (const auto& w : r.warnings) named |= w.find("no-such-texture.png") != std::string::npos;
    EXPECT_TRUE(named);
    // OBJ v is up; the scene stores glTF's v-down coordinates.
    EXPECT_FLOAT_EQ(s.meshes[0].uvs[2].y, 0.0f);
    EXPECT_FLOAT_EQ(s.meshes[0].uvs[0].y, 1.0f);
}

TEST(SceneBadInput, EmptyScenesLoadWithAWarning) {
    SceneReport r;
    const Scene s = loadScene(writeText("empty.obj", "# nothing\n"), {}, &r);
    EXPECT_EQ(s.triangleCount(), 0u);
    EXPECT_FALSE(r.warnings.empty());
    SceneReport r2;
    const Scene g = loadScene(writeText("nomesh.gltf", "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[]}]}"), {}, &r2);
    EXPECT_EQ(g.triangleCount(), 0u);
    EXPECT_GT(g.boundsMin().x, g.boundsMax().x);
}

TEST(SceneObj, SmoothingGroupsAverageNormalsFlatOtherwise) {
    // Two triangles folded along the edge (0,0,0)-(0,1,0) at 90 degrees.
    const std::string verts = "v 0 0 0\nv 0 1 0\nv 1 0 0\nv 0 0 1\n";
    SceneReport r;
    Scene s = loadScene(writeText("smooth.obj", verts + "s 1\nf 1 3 2\nf 1 2 4\n"), {}, &r);
    ASSERT_EQ(s.meshes.size(), 1u);
    const SceneMesh& m = s.meshes[0];
    EXPECT_EQ(m.positions.size(), 4u);  // the shared edge's vertices are shared
    // Face normals +Z and +X with equal areas: the shared edge gets their mean direction.
    int onEdge = 0;
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const Vec3f p = m.positions[i];
        if (p.x == 0 && p.z == 0) {
            expectNear3(m.normals[i], glm::normalize(Vec3f(1, 0, 1)), 1e-6f);
            ++onEdge;
        }
    }
    EXPECT_EQ(onEdge, 2);
    s = loadScene(writeText("flat.obj", verts + "s off\nf 1 3 2\nf 1 2 4\n"));
    EXPECT_EQ(s.meshes[0].positions.size(), 6u);
    for (std::size_t t = 0; t < 2; ++t) {
        const Vec3f n0 = s.meshes[0].normals[s.meshes[0].indices[3 * t]];
        for (int c = 1; c < 3; ++c) expectNear3(s.meshes[0].normals[s.meshes[0].indices[3 * t + std::size_t(c)]], n0, 0);
    }
}


// An image embedded in a glTF (a data URI) is decoded without a predictable temporary name:
// a link planted at any name the old decoder would have used (temp folder, envmap-gltf-PID-N)
// must not be followed, and the texture still decodes.
TEST(SceneGltf, EmbeddedImagesDoNotFollowPlantedLinks) {
    namespace fs = std::filesystem;
    std::ifstream png(kData + "sphere/checker.png", std::ios::binary);
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(png)), std::istreambuf_iterator<char>());
    std::ifstream in(kData + "sphere/sphere.gltf");
    std::string gltf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "\"uri\": \"checker.png\"";
    ASSERT_NE(gltf.find(from), std::string::npos);
    gltf.replace(gltf.find(from), from.size(), "\"uri\": \"data:image/png;base64," + test::base64(bytes) + "\"");
    const std::string path = writeText("embedded.gltf", gltf);
    fs::copy_file(kData + "sphere/sphere.bin", fs::path(path).parent_path() / "sphere.bin",
                  fs::copy_options::overwrite_existing);

    const std::string victim = test::tempPath("victim.txt");
    std::ofstream(victim) << "precious";
    std::vector<fs::path> planted;
    for (int n = 0; n < 256; ++n) {
        const fs::path p = fs::temp_directory_path() / ("envmap-gltf-" + std::to_string(::getpid()) + "-" + std::to_string(n) + ".png");
        std::error_code ec;
        fs::remove(p, ec);
        fs::create_symlink(victim, p, ec);
        if (!ec) planted.push_back(p);
    }
    SceneReport r;
    const Scene s = loadScene(path, {}, &r);
    for (const auto& p : planted) {
        std::error_code ec;
        fs::remove(p, ec);
    }
    std::ifstream v(victim);
    std::string text((std::istreambuf_iterator<char>(v)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "precious") << "a planted link was followed";
    ASSERT_EQ(s.textures.size(), 1u);
    ASSERT_TRUE(s.textures[0].image);
    EXPECT_EQ(s.textures[0].image->width(), 64);
    EXPECT_EQ(r.texturesDecoded, 1);
}

}  // namespace
}  // namespace envmap
