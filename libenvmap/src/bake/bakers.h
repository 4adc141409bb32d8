// Internal interface between bake() (bake.cpp, always compiled) and the bakers, which are
// compiled only with their back-end: src/bake/embree.cpp (ENVMAP_HAS_EMBREE) and
// src/bake/raster_gl.cpp (ENVMAP_HAS_GL).
#pragma once

#include "envmap/bake.h"
#include "envmap/sampler.h"

#include <memory>
#include <string>

namespace envmap::baking {

struct BakeJob {
    const Scene& scene;
    const BakeOptions& options;  // validated by bake()
    int samplesPerAxis;          // n, with options.spp = n * n
    Vec3f ambient;               // the background's mean radiance
    BakeReport& report;
};

// The background's radiance along unit direction d (black without one), RGB.
class Background {
public:
    explicit Background(const Scene& scene);
    Vec3f operator()(const Vec3d& d) const;
    bool present() const { return sampler_ != nullptr; }

private:
    std::unique_ptr<EnvSampler> sampler_;
};

// The background's mean radiance over the sphere (solid-angle weighted), RGB.
Vec3f backgroundMean(const EnvMap& map);

// A scene made ready once for many probes (the Embree BVH built); bake(job) traces the probe
// at job.options.position.
class PreparedScene {
public:
    virtual ~PreparedScene() = default;
    virtual EnvMap bake(const BakeJob& job) = 0;
    double setupSeconds = 0;
};
std::unique_ptr<PreparedScene> prepareEmbree(const Scene& scene, const BakeOptions& options);

EnvMap bakeEmbree(const BakeJob& job);
bool embreeAvailable(std::string* why);
EnvMap bakeRaster(const BakeJob& job);
bool rasterAvailable(std::string* why);

}  // namespace envmap::baking
