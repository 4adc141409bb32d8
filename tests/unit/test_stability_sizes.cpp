// Stiff and extreme cases, sizes: 1x1 faces (2x1 lat-long) answer every stiff direction within
// the source's range; absurd and overflowing sizes are refused before any allocation.
#include "support/stability_cases.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <string>

namespace envmap {

using namespace stability;

// ---------------------------------------------------------------------------------------------
// Sizes

namespace {
int smallest(Format f) { return f == Format::LatLong ? 2 : 1; }
}  // namespace

// From 1x1 faces (2x1 lat-long) up: every point filter answers every stiff direction with a
// value inside the source's range, and every conversion between tiny maps is finite.
TEST(StabilitySizes, TinyMapsAnswerEveryStiffDirectionWithinTheSourceRange) {
    const AnalyticEnv env;
    for (Format f : kFormats)
        for (Grid g : {Grid::Cell, Grid::Node})
            for (int k = 0; k < 3; ++k) {
                const int n = smallest(f) * (k + 1);
                const EnvMap m = makeAnalytic(f, n, env, 2, g);
                float lo = INFINITY, hi = -INFINITY;
                for (float v : m.storage().pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic}) {
                    const EnvSampler s(m, filter);
                    float out[2];
                    for (const StiffCase& c : stiffCases()) {
                        s.sample(c.d(), out);
                        for (float v : out)
                            ASSERT_TRUE(v >= lo * (1 - 1e-6f) && v <= hi * (1 + 1e-6f))
                                << toString(f) << " n=" << n << " " << toString(g) << " " << toString(filter) << " "
                                << c.name << ": " << v;
                    }
                }
                for (Format to : kFormats)
                    for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area}) {
                        ConvertOptions o;
                        o.to = to;
                        o.size = smallest(to);
                        o.filter = filter;
                        o.grid = g;
                        const EnvMap out = convert(m, o);
                        for (float v : out.storage().pixels())
                            ASSERT_TRUE(std::isfinite(v) && v >= lo * (1 - 1e-6f) && v <= hi * (1 + 1e-6f))
                                << toString(f) << " -> " << toString(to) << " " << toString(filter) << ": " << v;
                    }
            }
}

// Found by these tests (fixed in f75e55b): when no texel centre of a sphere map lies inside its
// disk (node grid, size 2), the rim mean averaged an empty ring and was 0, so lookups blended
// towards 0, outside the range of the data.
TEST(StabilitySizes, SphereMapWithNoTexelInsideItsDiskStaysInRange) {
    const EnvMap m = makeAnalytic(Format::Sphere, 2, AnalyticEnv(), 1, Grid::Node);
    float lo = INFINITY, hi = -INFINITY, out;
    for (float v : m.storage().pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
    const EnvSampler s(m, Filter::Bilinear);
    for (const StiffCase& c : stiffCases()) {
        s.sample(c.d(), &out);
        EXPECT_TRUE(out >= lo && out <= hi) << c.name << ": " << out << " outside [" << lo << ", " << hi << "]";
    }
}

// Absurd and overflowing sizes are Error(Usage) before anything is allocated (an attempted
// allocation of these sizes would be std::bad_alloc or std::length_error instead).
TEST(StabilitySizes, AbsurdAndOverflowingSizesAreRefusedBeforeAllocation) {
    auto refused = [](const std::function<void()>& f, const std::string& what) {
        try {
            f();
            ADD_FAILURE() << what << ": accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), Error::Kind::Usage) << what;
            EXPECT_FALSE(std::string(e.what()).empty());
        } catch (const std::exception& e) {
            ADD_FAILURE() << what << ": " << e.what() << " instead of Error(Usage)";
        }
    };
    for (Format f : kFormats) {
        for (int size : {INT_MAX, INT_MAX - 1, 1 << 30, 1 << 20, 0, -1, INT_MIN}) {
            const std::string what = std::string(toString(f)) + " size " + std::to_string(size);
            refused([&] { EnvMap m(f, size, 3); }, "EnvMap " + what);
            if (size > 0) {  // ConvertOptions::size <= 0 means "matched to the source"
                ConvertOptions o;
                o.to = f;
                o.size = size;
                refused([&] { (void)convert(EnvMap(Format::Cube, 1, 1), o); }, "convert " + what);
            }
        }
        // analyzeSampling allocates nothing per texel: only sizes faceDims refuses are errors.
        for (int size : {0, -1, INT_MIN}) refused([&] { (void)analyzeSampling(f, size, Grid::Cell); }, "analyzeSampling");
    }
    refused([] { (void)analyzeSampling(Format::LatLong, INT_MAX, Grid::Cell); }, "analyzeSampling odd lat-long");
    refused([] { Image i(INT_MAX, INT_MAX, 4); }, "Image INT_MAX^2");
    refused([] { Image i((1 << 17) + 1, 1 << 17, 1); }, "Image of kMaxPixels + 2^17 pixels");
    refused([] { checkImageSize(std::int64_t(1) << 31, std::int64_t(1) << 31, 3); }, "checkImageSize 2^62");
    refused([] { Image i(1, 1, 0); }, "0 channels");
    refused([] { Image i(1, 1, 5); }, "5 channels");
    // The budget helpers do not overflow either.
    for (Format f : kFormats) {
        const int n = sizeForBudget(f, std::numeric_limits<std::int64_t>::max());
        EXPECT_GT(n, 0) << toString(f);
        EXPECT_GT(texelCount(f, n), 0) << toString(f);
    }
}

}  // namespace envmap
