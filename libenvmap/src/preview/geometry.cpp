// The preview's objects: tessellated sphere, torus and teapot, mesh files, uv tangents and
// the displacement that the vertex shader mirrors (shaders/preview/object.vert).
#include "preview/preview_internal.h"
#include "preview/teapot_data.h"

#include "envmap/error.h"
#include "envmap/mapping/latlong.h"
#include "envmap/scene.h"

#include <algorithm>
#include <cmath>

namespace envmap::preview {

namespace {

constexpr double kTwoPi = 2.0 * kPi<double>;

void pushQuadGrid(Mesh& m, std::uint32_t base, int nu, int nv) {
    // (nu + 1) x (nv + 1) vertices, row-major in v.
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = base + std::uint32_t(j * (nu + 1) + i), b = a + 1,
                                c = a + std::uint32_t(nu + 1), d = c + 1;
            for (std::uint32_t k : {a, c, b, b, c, d}) m.indices.push_back(k);
        }
}

// Drops triangles with zero area (the poles of a uv sphere, degenerate Bezier corners).
void dropDegenerate(Mesh& m) {
    std::vector<std::uint32_t> kept;
    kept.reserve(m.indices.size());
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vec3f a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
        if (glm::length(glm::cross(b - a, c - a)) > 1e-12f)
            kept.insert(kept.end(), m.indices.begin() + std::ptrdiff_t(t), m.indices.begin() + std::ptrdiff_t(t) + 3);
    }
    m.indices = std::move(kept);
}

void centreAndScale(Mesh& m, const std::string& what) {
    if (m.positions.empty()) throw Error(Error::Kind::Input, what + ": the mesh has no triangles");
    Vec3d lo(1e300), hi(-1e300);
    for (const auto& p : m.positions) {
        lo = glm::min(lo, Vec3d(p));
        hi = glm::max(hi, Vec3d(p));
    }
    const Vec3d c = 0.5 * (lo + hi);
    double r = 0;
    for (const auto& p : m.positions) r = std::max(r, glm::length(Vec3d(p) - c));
    if (!(r > 0)) throw Error(Error::Kind::Input, what + ": the mesh has no extent");
    for (auto& p : m.positions) p = Vec3f((Vec3d(p) - c) / r);
    for (auto& t : m.du) t = Vec3f(Vec3d(t) / r);
    for (auto& t : m.dv) t = Vec3f(Vec3d(t) / r);
}

}  // namespace

Vec2d sphereUv(const Vec3d& n) {
    const auto f = latlong::toFace(n);
    return {f.u, f.v};
}

Vec2d torusUv(const Vec3d& p) {
    const double phi = std::atan2(p.x, p.z);
    const double q = std::hypot(p.x, p.z) - kTorusMajor;
    double theta = std::atan2(p.y, q);
    if (theta < 0) theta += kTwoPi;
    return {0.5 - phi / kTwoPi, theta / kTwoPi};
}

Vec3d torusNormal(const Vec3d& p) {
    const double h = std::hypot(p.x, p.z);
    const Vec3d e = h > 0 ? Vec3d(p.x / h, 0, p.z / h) : Vec3d(1, 0, 0);
    return glm::normalize(p - kTorusMajor * e);
}

double torusDistance(const Vec3d& p) { return std::hypot(std::hypot(p.x, p.z) - kTorusMajor, p.y) - kTorusMinor; }

Mesh makeSphereMesh(int segments, int rings, double radius) {
    Mesh m;
    for (int j = 0; j <= rings; ++j)
        for (int i = 0; i <= segments; ++i) {
            const double u = double(i) / segments, v = double(j) / rings;
            const Vec3d d = latlong::toDirection(u, v);
            const double lon = kTwoPi * (0.5 - u), lat = kPi<double> * (0.5 - v);
            m.positions.push_back(Vec3f(radius * d));
            m.normals.push_back(Vec3f(d));
            m.uvs.push_back(Vec2f(float(u), float(v)));
            // d lon / du = -2 pi, d lat / dv = -pi (mapping/latlong.h)
            m.du.push_back(Vec3f(-kTwoPi * radius * Vec3d(std::cos(lon) * std::cos(lat), 0, -std::sin(lon) * std::cos(lat))));
            m.dv.push_back(Vec3f(-kPi<double> * radius *
                                 Vec3d(-std::sin(lon) * std::sin(lat), std::cos(lat), -std::cos(lon) * std::sin(lat))));
        }
    pushQuadGrid(m, 0, segments, rings);
    dropDegenerate(m);
    return m;
}

Mesh makeTorusMesh(int segments, int sides, double major, double minor) {
    Mesh m;
    for (int j = 0; j <= sides; ++j)
        for (int i = 0; i <= segments; ++i) {
            const double u = double(i) / segments, v = double(j) / sides;
            const double phi = kTwoPi * (0.5 - u), theta = kTwoPi * v;
            const Vec3d e(std::sin(phi), 0, std::cos(phi)), y(0, 1, 0), t(std::cos(phi), 0, -std::sin(phi));
            const Vec3d n = std::cos(theta) * e + std::sin(theta) * y;
            m.positions.push_back(Vec3f(major * e + minor * n));
            m.normals.push_back(Vec3f(n));
            m.uvs.push_back(Vec2f(float(u), float(v)));
            m.du.push_back(Vec3f(-kTwoPi * (major + minor * std::cos(theta)) * t));
            m.dv.push_back(Vec3f(kTwoPi * minor * (-std::sin(theta) * e + std::cos(theta) * y)));
        }
    pushQuadGrid(m, 0, segments, sides);
    return m;
}

Mesh makeTeapotMesh(int res) {
    using namespace teapot;
    Mesh m;
    auto bern = [](double t, double b[4], double db[4]) {
        const double s = 1 - t;
        b[0] = s * s * s; b[1] = 3 * t * s * s; b[2] = 3 * t * t * s; b[3] = t * t * t;
        db[0] = -3 * s * s; db[1] = 3 * s * s - 6 * t * s; db[2] = 6 * t * s - 3 * t * t; db[3] = 3 * t * t;
    };
    // z-up data -> y-up world: (x, y, z) -> (x, z, -y), a rotation about +X.
    auto toWorld = [](const Vec3d& p) { return Vec3d(p.x, p.z, -p.y); };
    for (int p = 0; p < kPatches; ++p) {
        Vec3d cp[4][4];
        for (int k = 0; k < 16; ++k) {
            const float* v = kVerticesXYZ[kPatchIndices[p][k] - 1];
            cp[k / 4][k % 4] = toWorld(Vec3d(v[0], v[1], v[2]));
        }
        auto eval = [&](double u, double v, Vec3d& P, Vec3d& Pu, Vec3d& Pv) {
            double bu[4], dbu[4], bv[4], dbv[4];
            bern(u, bu, dbu);
            bern(v, bv, dbv);
            P = Pu = Pv = Vec3d(0);
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) {
                    P += bv[r] * bu[c] * cp[r][c];
                    Pu += bv[r] * dbu[c] * cp[r][c];
                    Pv += dbv[r] * bu[c] * cp[r][c];
                }
        };
        const std::uint32_t base = std::uint32_t(m.positions.size());
        for (int j = 0; j <= res; ++j)
            for (int i = 0; i <= res; ++i) {
                const double u = double(i) / res, v = double(j) / res;
                Vec3d P, Pu, Pv;
                eval(u, v, P, Pu, Pv);
                Vec3d n = glm::cross(Pu, Pv);
                if (glm::length(n) < 1e-9) {  // a collapsed patch edge: the normal just inside
                    Vec3d P2, Pu2, Pv2;
                    eval(0.5 + (u - 0.5) * 0.999, 0.5 + (v - 0.5) * 0.999, P2, Pu2, Pv2);
                    n = glm::cross(Pu2, Pv2);
                }
                const double len = glm::length(n);
                m.positions.push_back(Vec3f(P));
                m.normals.push_back(len > 0 ? Vec3f(n / len) : Vec3f(0, 1, 0));
                m.uvs.push_back(Vec2f(float(u), float(v)));
                m.du.push_back(Vec3f(Pu));
                m.dv.push_back(Vec3f(Pv));
            }
        pushQuadGrid(m, base, res, res);
    }
    dropDegenerate(m);
    centreAndScale(m, "teapot");
    return m;
}

Mesh loadMeshFile(const std::string& path) {
    SceneOptions so;
    so.textures = false;
    so.sceneBackground = false;
    const envmap::Scene s = loadScene(path, so);
    Mesh m;
    bool uvs = true;
    for (const auto& sm : s.meshes) uvs = uvs && sm.uvs.size() == sm.positions.size();
    for (const auto& sm : s.meshes) {
        const std::uint32_t base = std::uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), sm.positions.begin(), sm.positions.end());
        m.normals.insert(m.normals.end(), sm.normals.begin(), sm.normals.end());
        if (uvs) m.uvs.insert(m.uvs.end(), sm.uvs.begin(), sm.uvs.end());
        for (std::uint32_t i : sm.indices) m.indices.push_back(base + i);
    }
    if (m.indices.empty()) throw Error(Error::Kind::Input, path + ": the mesh has no triangles");
    if (uvs) computeUvTangents(m);
    centreAndScale(m, path);
    return m;
}

void computeUvTangents(Mesh& m) {
    m.du.assign(m.positions.size(), Vec3f(0));
    m.dv.assign(m.positions.size(), Vec3f(0));
    if (m.uvs.size() != m.positions.size()) return;
    std::vector<Vec3d> du(m.positions.size(), Vec3d(0)), dv(m.positions.size(), Vec3d(0));
    std::vector<double> w(m.positions.size(), 0.0);
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const std::uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
        const Vec3d e1 = Vec3d(m.positions[i1] - m.positions[i0]), e2 = Vec3d(m.positions[i2] - m.positions[i0]);
        const Vec2d s1 = Vec2d(m.uvs[i1] - m.uvs[i0]), s2 = Vec2d(m.uvs[i2] - m.uvs[i0]);
        const double det = s1.x * s2.y - s2.x * s1.y;
        if (std::abs(det) < 1e-20) continue;
        const Vec3d pu = (e1 * s2.y - e2 * s1.y) / det, pv = (e2 * s1.x - e1 * s2.x) / det;
        for (std::uint32_t i : {i0, i1, i2}) {
            du[i] += pu;
            dv[i] += pv;
            w[i] += 1;
        }
    }
    for (std::size_t i = 0; i < du.size(); ++i)
        if (w[i] > 0) {
            m.du[i] = Vec3f(du[i] / w[i]);
            m.dv[i] = Vec3f(dv[i] / w[i]);
        }
}

double sampleRepeat(const Image& img, double u, double v) {
    const int w = img.width(), h = img.height();
    const double tx = u * w - 0.5, ty = v * h - 0.5;
    const double fx0 = std::floor(tx), fy0 = std::floor(ty);
    const double fx = tx - fx0, fy = ty - fy0;
    auto wrap = [](double i, int n) {
        const double r = std::fmod(i, double(n));
        return int(r < 0 ? r + n : r);
    };
    const int x0 = wrap(fx0, w), x1 = wrap(fx0 + 1, w), y0 = wrap(fy0, h), y1 = wrap(fy0 + 1, h);
    auto at = [&](int x, int y) { return double(img.at(x, y)[0]); };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
}

Mesh displaceMesh(const Mesh& src, const Image& height, double amount) {
    if (src.uvs.size() != src.positions.size())
        throw Error(Error::Kind::Usage, "--displace: the object has no uv coordinates to read the displacement map with");
    Mesh m = src;
    const double eu = 1.0 / height.width(), ev = 1.0 / height.height();
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const double u = m.uvs[i].x, v = m.uvs[i].y;
        const Vec3d N(src.normals[i]);
        const double h = sampleRepeat(height, u, v);
        const double hu = (sampleRepeat(height, u + eu, v) - sampleRepeat(height, u - eu, v)) / (2 * eu);
        const double hv = (sampleRepeat(height, u, v + ev) - sampleRepeat(height, u, v - ev)) / (2 * ev);
        m.positions[i] = Vec3f(Vec3d(src.positions[i]) + amount * h * N);
        const Vec3d pu = Vec3d(src.du[i]) + amount * hu * N, pv = Vec3d(src.dv[i]) + amount * hv * N;
        Vec3d n = glm::cross(pu, pv);
        const double len = glm::length(n);
        if (glm::length(Vec3d(src.du[i])) < 1e-6 || glm::length(Vec3d(src.dv[i])) < 1e-6 || !(len > 1e-12)) n = N;
        else n = (glm::dot(n, N) < 0 ? -n : n) / len;
        m.normals[i] = Vec3f(n);
    }
    return m;
}

}  // namespace envmap::preview
