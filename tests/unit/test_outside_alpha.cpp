// Outside::Alpha (libenvmap/src/convert/coverage.cpp): each texel of a disk format gets the
// exact fraction of its area inside the disk as alpha, on the CPU and the GPU.
#include "convert/kernels.h"

#include <envmap/convert.h>
#include <envmap/formats.h>
#include <envmap/gpu.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace envmap;

// The coverages add up to the disk's area, pi, on either grid and at any size; texels wholly
// inside (every corner in the domain, a convex set) are 1, and every texel agrees with a
// 256 x 256 count of Mapping::inDomain.
TEST(OutsideAlpha, CoverageIsTheExactAreaInsideTheDisk) {
    for (Grid g : {Grid::Cell, Grid::Node})
        for (int n : {1, 2, 3, 7, 64, 1000}) {
            double sum = 0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const Vec2d bu = gridTexelBounds<double>(g, x, n), bv = gridTexelBounds<double>(g, y, n);
                    sum += detail::diskCoverage(g, n, x, y) * 4 * (bu.y - bu.x) * (bv.y - bv.x);
                }
            // Each texel's fraction is a difference of four areas, good to about 1e-16 / its
            // area: the sum of a million of them to about 1e-11.
            EXPECT_NEAR(sum, kPi<double>, 1e-13 + 3e-17 * n * n) << toString(g) << " " << n;
        }
    const int n = 24;
    int partial = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const Vec2d bu = gridTexelBounds<double>(Grid::Cell, x, n), bv = gridTexelBounds<double>(Grid::Cell, y, n);
            int inside = 0;
            const int k = 256;
            for (int j = 0; j < k; ++j)
                for (int i = 0; i < k; ++i)
                    inside += sphere::Mapping::inDomain(bu.x + (i + 0.5) / k * (bu.y - bu.x), bv.x + (j + 0.5) / k * (bv.y - bv.x));
            const double counted = double(inside) / (k * k), exact = detail::diskCoverage(Grid::Cell, n, x, y);
            const bool corners = sphere::Mapping::inDomain(bu.x, bv.x) && sphere::Mapping::inDomain(bu.y, bv.x) &&
                                 sphere::Mapping::inDomain(bu.x, bv.y) && sphere::Mapping::inDomain(bu.y, bv.y);
            if (corners) {
                EXPECT_EQ(exact, 1.0) << x << "," << y;
            }
            EXPECT_NEAR(exact, counted, 2.0 / k) << x << "," << y;
            partial += exact > 0 && exact < 1;
        }
    EXPECT_GT(partial, 4 * n / 2);  // the rim's texels were among them
}

// A constant environment converted with Outside::Alpha: the colour is the constant wherever the
// texel touches the disk and 0 elsewhere, alpha the coverage (times the map's own alpha where it
// has one), for both disk formats and every filter; the GPU gives the same alpha.
TEST(OutsideAlpha, ConversionAddsTheCoverageAsAlpha) {
    for (int channels : {3, 4}) {
        EnvMap src(Format::LatLong, 64, channels);
        for (int y = 0; y < src.faceHeight(); ++y)
            for (int x = 0; x < src.faceWidth(); ++x) {
                float* t = src.face(0).at(x, y);
                for (int c = 0; c < 3; ++c) t[c] = 2.0f;
                if (channels == 4) t[3] = 0.5f;
            }
        for (Format to : {Format::Sphere, Format::Paraboloid})
            for (Filter f : {Filter::Nearest, Filter::Bilinear, Filter::Area}) {
                SCOPED_TRACE(std::string(toString(to)) + " " + std::string(toString(f)) + " " + std::to_string(channels));
                ConvertOptions o;
                o.to = to;
                o.size = 32;
                o.filter = f;
                o.outside = Outside::Alpha;
                const EnvMap out = convert(src, o);
                ASSERT_EQ(out.channels(), 4);
                const int n = out.faceWidth();
                for (int face = 0; face < out.faceCount(); ++face)
                    for (int y = 0; y < n; ++y)
                        for (int x = 0; x < n; ++x) {
                            const float* t = out.face(face).at(x, y);
                            const float a = float(detail::diskCoverage(out.grid(), n, x, y));
                            ASSERT_EQ(t[3], channels == 4 ? 0.5f * a : a) << x << "," << y;
                            for (int c = 0; c < 3; ++c) ASSERT_NEAR(t[c], a > 0 ? 2.0f : 0.0f, 1e-5f) << x << "," << y;
                        }
                if (!gpuInfo().available || f == Filter::Nearest) continue;
                const EnvMap gpu = convertGpu(src, o);
                ASSERT_EQ(gpu.channels(), 4);
                for (int face = 0; face < out.faceCount(); ++face)
                    for (int y = 0; y < n; ++y)
                        for (int x = 0; x < n; ++x)  // the coverage exactly; the source's alpha as interpolated
                            ASSERT_NEAR(gpu.face(face).at(x, y)[3], out.face(face).at(x, y)[3], channels == 4 ? 1e-6f : 0.0f);
            }
    }
    // Formats without an outside are left as they are.
    EnvMap cube(Format::Cube, 4, 3);
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 4;
    o.outside = Outside::Alpha;
    EXPECT_EQ(convert(cube, o).channels(), 3);
}
