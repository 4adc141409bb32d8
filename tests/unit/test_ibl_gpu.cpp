// The fast specular chain on the GPU (gpu.h: prefilterSpecularGpu) against the CPU one
// (prefilterSpecular): the same chain to float rounding on a smooth analytic map and on a
// small bright sun, per level; the white furnace; seams; the sample counts and the device of
// each level; Error(Usage) for the exact method. The seamless cube map lookup (the texture
// unit's filtering, OpenGL 4.5 section 8.13) is measured beside it. Tests GTEST_SKIP with
// the reason when no GL context can be made (on Mesa machines llvmpipe through
// EGL_MESA_platform_surfaceless must work).
#include "support/analytic_env.h"
#include "support/ibl_maps.h"

#include <envmap/error.h>
#include <envmap/features.h>
#include <envmap/formats.h>
#include <envmap/gpu.h>
#include <envmap/ibl.h>
#include <envmap/io.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>

#ifdef ENVMAP_HAS_GL
#include "ibl/ibl_gpu_internal.h"
#endif

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace envmap;
using envmap::test::constantMap;
using envmap::test::maxRelativeDeviation;
using envmap::test::seamRatio;
using envmap::test::smallBrightSun;

namespace {

#define REQUIRE_GPU()                                                                    \
    do {                                                                                 \
        if (!gpuAvailable()) { GTEST_SKIP() << "no GPU context: " << gpuInfo().reason; } \
    } while (0)

SpecularOptions chainOptions(int size, int levels) {
    SpecularOptions o;
    o.size = size;
    o.levels = levels;
    return o;
}

EnvMap smoothMap() {
    AnalyticEnv env;
    env.lobePeak = 50.0;  // a 3-degree lobe over the smooth field
    return makeAnalytic(Format::LatLong, 256, env);
}

// Per level: GPU against CPU relative RMSE, the same sizes, sample counts and devices.
std::vector<double> gpuAgainstCpu(const EnvMap& src, const SpecularOptions& o, const char* what) {
    const SpecularChain cpu = prefilterSpecular(src, o);
    const SpecularChain gpu = prefilterSpecularGpu(src, o);
    std::vector<double> e;
    EXPECT_EQ(gpu.levels.size(), cpu.levels.size());
    for (std::size_t l = 0; l < std::min(cpu.levels.size(), gpu.levels.size()); ++l) {
        EXPECT_EQ(gpu.info[l].size, cpu.info[l].size) << what << " level " << l;
        EXPECT_EQ(gpu.info[l].samples, cpu.info[l].samples) << what << " level " << l;
        EXPECT_EQ(gpu.info[l].alpha, cpu.info[l].alpha) << what << " level " << l;
        EXPECT_EQ(cpu.info[l].device, Device::Cpu) << what << " level " << l;
        EXPECT_EQ(gpu.info[l].device, gpu.info[l].alpha > 0 ? Device::Gpu : Device::Cpu) << what << " level " << l;
        e.push_back(relativeRmse(gpu.levels[l], cpu.levels[l]));
        std::cout << what << " level " << l << " (" << cpu.info[l].size << "^2, r " << cpu.info[l].roughness << ", "
                  << cpu.info[l].samples << " samples): GPU vs CPU relative RMSE " << e.back() << "\n";
    }
    return e;
}

// The bound on GPU against CPU, relative RMSE per level. Measured on llvmpipe: 1.5e-7 to
// 1.9e-6 (the shader's float against the C++'s double: directions, frames, log2, weights and
// a float sum of up to 4179 samples). 1e-4 leaves room for a GPU's own float rounding (GLSL
// 4.50 section 4.7.1 allows log2 and division a few ULP) and stays below what one rule
// changed gives: a lod one level off 3e-4 to 2.8e-3 on the smooth map and 0.011 to 0.053 on
// the sun, one sample fewer 7e-4 and 0.012 (BoundSeparatesAWrongLevelOrPattern).
constexpr double kGpuBound = 1e-4;

}  // namespace

TEST(IblGpu, MatchesCpuOnASmoothMap) {
    REQUIRE_GPU();
    const std::vector<double> e = gpuAgainstCpu(smoothMap(), chainOptions(32, 4), "smooth");
    ASSERT_EQ(e.size(), 4u);
    EXPECT_EQ(e[0], 0.0);  // the mirror level is the CPU's resampling on both
    for (std::size_t l = 1; l < e.size(); ++l) EXPECT_LT(e[l], kGpuBound) << "level " << l;
}

TEST(IblGpu, MatchesCpuOnASmallBrightSun) {
    REQUIRE_GPU();
    SpecularOptions o = chainOptions(32, 4);
    const std::vector<double> e = gpuAgainstCpu(smallBrightSun(), o, "sun");
    ASSERT_EQ(e.size(), 4u);
    EXPECT_EQ(e[0], 0.0);
    for (std::size_t l = 1; l < e.size(); ++l) EXPECT_LT(e[l], kGpuBound) << "level " << l;
}

TEST(IblGpu, MatchesCpuOnAPhotographAt64) {
    REQUIRE_GPU();
    // data/forest.exr (a 2:1 lat-long), the default chain of --size 64: 5 levels, 64 to 4.
    const EnvMap src = readEnvMap(std::string(ENVMAP_SOURCE_DIR) + "/data/forest.exr");
    const std::vector<double> e = gpuAgainstCpu(src, chainOptions(64, 0), "forest");
    ASSERT_EQ(e.size(), 5u);
    EXPECT_EQ(e[0], 0.0);
    for (std::size_t l = 1; l < e.size(); ++l) EXPECT_LT(e[l], kGpuBound) << "level " << l;
}

TEST(IblGpu, MatchesCpuWithOtherOptions) {
    REQUIRE_GPU();
    // Linear alpha, a coarser source than level 0, explicit roughness (no mirror level, so
    // level 0 is drawn), fewer samples and another bias: every rule the two share.
    SpecularOptions o = chainOptions(32, 3);
    o.roughness = {0.1, 0.4, 0.9};
    o.squareRoughness = false;
    o.sourceSize = 16;
    o.samples = 64;
    o.lodBias = 0.5;
    const std::vector<double> e = gpuAgainstCpu(smoothMap(), o, "options");
    for (std::size_t l = 0; l < e.size(); ++l) EXPECT_LT(e[l], kGpuBound) << "level " << l;
}

TEST(IblGpu, WhiteFurnaceEveryLevel) {
    REQUIRE_GPU();
    const SpecularChain chain = prefilterSpecularGpu(constantMap(Format::LatLong, 128, 0.7f), chainOptions(32, 4));
    ASSERT_EQ(chain.levels.size(), 4u);
    for (std::size_t l = 0; l < chain.levels.size(); ++l)
        EXPECT_LT(maxRelativeDeviation(chain.levels[l], 0.7), 5e-4) << "level " << l;
}

TEST(IblGpu, SeamsContinuousAtEveryLevel) {
    REQUIRE_GPU();
    AnalyticEnv env;
    env.lobePeak = 20.0;
    env.lobeWidthDeg = 10.0;
    env.lobeDir = glm::normalize(Vec3d(1, 1, 1));  // on a cube corner: three faces share it
    const SpecularChain chain = prefilterSpecularGpu(makeAnalytic(Format::LatLong, 256, env), chainOptions(32, 4));
    for (std::size_t l = 0; l < chain.levels.size(); ++l) EXPECT_LT(seamRatio(chain.levels[l]), 2.0) << "level " << l;
}

TEST(IblGpu, ExactMethodIsAUsageError) {
    // Checked before any context is asked for: the same answer whether one can be made or not
    // (a build without the GL back-end answers Error(Unsupported) to every GPU call).
    if (!buildFeatures().gl) GTEST_SKIP() << "the GL back-end is not built";
    SpecularOptions o = chainOptions(16, 2);
    o.method = PrefilterMethod::Exact;
    try {
        prefilterSpecularGpu(constantMap(Format::LatLong, 32, 1.0f), o);
        FAIL() << "no error";
    } catch (const Error& err) {
        EXPECT_EQ(err.kind(), Error::Kind::Usage) << err.what();
        EXPECT_NE(std::string(err.what()).find("exact"), std::string::npos) << err.what();
    }
}

#ifdef ENVMAP_HAS_GL
TEST(IblGpu, SeamlessCubeMapLookupMeasured) {
    REQUIRE_GPU();
    // The texture unit's own trilinear seamless cube filtering (OpenGL 4.5 section 8.13.1)
    // in place of EnvSampler's lookup (the padded pyramid read with texelFetch and float
    // weights, what prefilterSpecularGpu uses). It depends on the implementation's corner
    // rule (the spec leaves it open; EnvSampler and Mesa take the mean of the three texels)
    // and its filter weights' precision (fixed point on most hardware, float in llvmpipe).
    // Measured on llvmpipe: the same 1e-6 as the padded lookup; the bound is loose for
    // hardware filtering, tight enough that a face or row mismatch of the upload fails it.
    AnalyticEnv corner;  // a 10-degree lobe on a cube corner, where three faces meet
    corner.lobePeak = 20.0;
    corner.lobeWidthDeg = 10.0;
    corner.lobeDir = glm::normalize(Vec3d(1, 1, 1));
    for (const std::string what : {"smooth", "sun", "corner"}) {
        const EnvMap src = what == "sun" ? smallBrightSun() : what == "corner" ? makeAnalytic(Format::LatLong, 256, corner) : smoothMap();
        const SpecularOptions o = chainOptions(32, 4);
        const SpecularChain cpu = prefilterSpecular(src, o);
        GpuContext& ctx = GpuContext::shared();
        const SpecularChain padded = ibl::prefilterSpecularGpu(ctx, src, o, ibl::PyramidLookup::Padded, nullptr);
        const SpecularChain cube = ibl::prefilterSpecularGpu(ctx, src, o, ibl::PyramidLookup::SeamlessCube, nullptr);
        for (std::size_t l = 1; l < cpu.levels.size(); ++l) {
            const double ep = relativeRmse(padded.levels[l], cpu.levels[l]);
            const double ec = relativeRmse(cube.levels[l], cpu.levels[l]);
            std::cout << what << " level " << l << ": padded " << ep << ", seamless cube map " << ec
                      << ", cube vs padded " << relativeRmse(cube.levels[l], padded.levels[l]) << " (" << gpuInfo().glRenderer
                      << ")\n";
            EXPECT_LT(ep, kGpuBound) << what << " level " << l;
            EXPECT_LT(ec, 2e-2) << what << " level " << l;
        }
    }
}
#endif

TEST(IblGpu, BoundSeparatesAWrongLevelOrPattern) {
    // kGpuBound has power: CPU chains one rule apart (a lod one level off, one sample fewer
    // in the pattern) differ by over twice it on the smooth map and ten times on the sun.
    for (const char* what : {"smooth", "sun"}) {
        const double margin = std::string(what) == "sun" ? 10.0 : 2.0;
        const EnvMap src = std::string(what) == "sun" ? smallBrightSun() : smoothMap();
        SpecularOptions o = chainOptions(32, 4);
        const SpecularChain base = prefilterSpecular(src, o);
        o.lodBias = 2.0;
        const SpecularChain lod = prefilterSpecular(src, o);
        o.lodBias = 1.0;
        o.samples = 255;
        const SpecularChain fewer = prefilterSpecular(src, o);
        for (std::size_t l = 1; l < base.levels.size(); ++l) {
            const double el = relativeRmse(lod.levels[l], base.levels[l]), ef = relativeRmse(fewer.levels[l], base.levels[l]);
            std::cout << what << " level " << l << ": lod + 1 " << el << ", 255 samples " << ef << "\n";
            EXPECT_GT(el, margin * kGpuBound) << what << " level " << l;
            if (l == 1) {
                EXPECT_GT(ef, margin * kGpuBound) << what;  // the only level that takes `samples` as given
            }
        }
    }
}

TEST(IblGpu, TargetErrorChoosesTheCpusCounts) {
    REQUIRE_GPU();
    // The count from a requested error is chosen on the CPU's probes for both devices: the same
    // samples per level, the same estimate, and the GPU's levels the CPU's to rounding.
    SpecularOptions o = chainOptions(32, 4);
    o.targetError = 0.005;
    const SpecularChain cpu = prefilterSpecular(smoothMap(), o);
    const SpecularChain gpu = prefilterSpecularGpu(smoothMap(), o);
    ASSERT_EQ(gpu.levels.size(), cpu.levels.size());
    for (std::size_t l = 1; l < cpu.levels.size(); ++l) {
        EXPECT_EQ(gpu.info[l].samples, cpu.info[l].samples) << l;
        EXPECT_EQ(gpu.info[l].estimatedError, cpu.info[l].estimatedError) << l;
        EXPECT_GT(cpu.info[l].estimatedError, 0.0) << l;
        EXPECT_LT(relativeRmse(gpu.levels[l], cpu.levels[l]), 1e-4) << l;
    }
}
