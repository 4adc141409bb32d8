// The CPU reference renderer: one ray per pixel centre against the analytic sphere or torus
// (or the mesh through Embree), the shading of preview_internal.h and EnvSampler lookups.
#include "preview/preview_internal.h"

#include "envmap/error.h"
#include "envmap/parallel.h"

#include <chrono>
#include <cmath>

namespace envmap::preview {

namespace {

struct Hit {
    double t = 0;
    Vec3d p, n;  // n: unit shading normal (not yet turned to the viewer)
    Vec2d uv{0.0};
};

// The next sign change of the torus' signed distance after t along the ray, by sphere
// tracing (steps of |distance|, never past the surface, at least minStep) and bisection.
bool torusNextRoot(const Vec3d& o, const Vec3d& d, double t, double tEnd, double& root) {
    constexpr double kMinStep = 1e-6;
    double s = torusDistance(o + t * d);
    for (int i = 0; i < 20000; ++i) {
        const double tn = t + std::max(std::abs(s), kMinStep);
        if (tn > tEnd) return false;
        const double sn = torusDistance(o + tn * d);
        if ((s > 0) != (sn > 0)) {
            double a = t, b = tn;
            for (int k = 0; k < 60; ++k) {
                const double m = 0.5 * (a + b);
                if ((torusDistance(o + m * d) > 0) == (s > 0)) a = m;
                else b = m;
            }
            root = 0.5 * (a + b);
            return true;
        }
        t = tn;
        s = sn;
    }
    return false;
}

class CpuRenderer final : public FrameRenderer {
public:
    explicit CpuRenderer(const Scene& s) : s_(s) {
        if (s.analytic == Analytic::None) tracer_ = makeMeshTracer(s.mesh);
    }

    Image render(const PreviewFrame& frame, double* seconds) override {
        const auto t0 = std::chrono::steady_clock::now();
        const PreviewOptions& o = s_.options;
        const Camera cam = makeCamera(o, frame);
        Image img(o.width, o.height, 3);
        parallelFor(o.height, o.threads, [&](std::int64_t b, std::int64_t e, int) {
            for (std::int64_t y = b; y < e; ++y)
                for (int x = 0; x < o.width; ++x) {
                    const Vec3d c = shade(cam, frame, x, int(y));
                    float* p = img.at(x, int(y));
                    p[0] = float(c.x);
                    p[1] = float(c.y);
                    p[2] = float(c.z);
                }
        });
        if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return img;
    }

private:
    bool masked(const Vec2d& uv) const {
        return s_.options.mask && sampleRepeat(*s_.options.mask, uv.x, uv.y) < 0.5;
    }

    bool intersect(const Vec3d& o, const Vec3d& d, Hit& h) const {
        if (s_.analytic == Analytic::Sphere) {
            const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0, disc = b * b - c;
            if (disc < 0) return false;
            const double q = std::sqrt(disc);
            for (double t : {-b - q, -b + q}) {
                if (t <= 0) continue;
                h.t = t;
                h.p = o + t * d;
                h.n = glm::normalize(h.p);
                h.uv = sphereUv(h.n);
                if (!masked(h.uv)) return true;
            }
            return false;
        }
        if (s_.analytic == Analytic::Torus) {
            // Within the bounding sphere of radius R + r.
            const double R = kTorusMajor + kTorusMinor + 1e-3;
            const double b = glm::dot(o, d), c = glm::dot(o, o) - R * R, disc = b * b - c;
            if (disc < 0) return false;
            const double tEnd = -b + std::sqrt(disc);
            double t = std::max(0.0, -b - std::sqrt(disc)), root;
            while (torusNextRoot(o, d, t, tEnd, root)) {
                h.t = root;
                h.p = o + root * d;
                h.n = torusNormal(h.p);
                h.uv = torusUv(h.p);
                if (!masked(h.uv)) return true;
                t = root + 2e-6;
            }
            return false;
        }
        double tnear = 0.0;
        for (int layer = 0; layer < 64; ++layer) {
            MeshHit mh;
            if (!tracer_->intersect(o, d, tnear, mh)) return false;
            const Mesh& m = s_.mesh;
            const std::uint32_t* ix = &m.indices[std::size_t(mh.triangle) * 3];
            const double b0 = 1.0 - mh.b1 - mh.b2;
            h.t = mh.t;
            h.p = o + mh.t * d;
            h.n = glm::normalize(b0 * Vec3d(m.normals[ix[0]]) + mh.b1 * Vec3d(m.normals[ix[1]]) +
                                 mh.b2 * Vec3d(m.normals[ix[2]]));
            if (!m.uvs.empty())
                h.uv = b0 * Vec2d(m.uvs[ix[0]]) + mh.b1 * Vec2d(m.uvs[ix[1]]) + mh.b2 * Vec2d(m.uvs[ix[2]]);
            if (!masked(h.uv)) return true;
            tnear = mh.t * (1.0 + 1e-6) + 1e-6;
        }
        return false;
    }

    Vec3d env(const Vec3d& r1, const Vec3d& r2, double lod, double w) const {
        if (!s_.blend) return s_.env.lookup(r1, lod);
        return (1.0 - w) * s_.env.lookup(r1, lod) + w * s_.env2.lookup(r2, lod);
    }

    Vec3d shade(const Camera& cam, const PreviewFrame& f, int x, int y) const {
        const Vec3d d = cam.ray(x, y);
        Hit h;
        if (!intersect(cam.eye, d, h)) return s_.options.skybox ? env(d, d, 0.0, f.blend) : Vec3d(0.0);
        const PreviewOptions& o = s_.options;
        Vec3d n = h.n;
        if (glm::dot(n, d) > 0) n = -n;  // two-sided
        const double cosTheta = -glm::dot(n, d);
        Vec3d r = reflectDir(d, n);
        if (o.material == PreviewMaterial::Matcap) r = cam.toEye(r);
        const Vec3d r1 = ripple(r, h.uv, o.ripple, f.time, s_.blend ? f.blend : 1.0);
        const Vec3d r2 = s_.blend ? ripple(r, h.uv, o.ripple, f.time, 1.0 - f.blend) : r1;
        if (o.material == PreviewMaterial::Ggx) {
            // The split sum (Karis 2013): the prefiltered radiance, times F0 A + B with SplitSum.
            const Vec3d l = s_.spec.lookup(r1, s_.lod);
            if (o.brdf == PreviewBrdf::None) return l;
            const Vec2d ab = dfgLookup(s_.dfg, cosTheta, o.roughness);
            return (o.specularF0 * ab.x + Vec3d(ab.y)) * l;
        }
        const Vec3d l = env(r1, r2, s_.lod, f.blend);
        if (o.material == PreviewMaterial::Fresnel) return schlick(o.baseColor, cosTheta) * l;
        return l;
    }

    const Scene& s_;
    std::unique_ptr<MeshTracer> tracer_;
};

}  // namespace

std::unique_ptr<FrameRenderer> makeCpuRenderer(const Scene& scene) { return std::make_unique<CpuRenderer>(scene); }

}  // namespace envmap::preview
