// The packed unsigned floats of the texture containers (libenvmap/src/io/packed_float.h),
// against the decoders of tests/support/packed_reference.h, written from the specifications.
#include "io/packed_float.h"
#include "support/packed_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

using namespace envmap::io::packed;

using envmap::test::b10g11r11Value;
using envmap::test::smallFloatValue;

namespace {

double smallFloat(std::uint32_t bits, int mantissaBits) { return smallFloatValue(bits, mantissaBits); }
double sharedExponent(std::uint32_t v, int channel) { return envmap::test::e5b9g9r9Value(v, channel); }

}  // namespace

// Every 11-bit and 10-bit code decodes to the specification's value and encodes back to itself.
TEST(PackedFloat, EverySmallFloatCodeRoundTrips) {
    for (std::uint32_t bits = 0; bits < 2048; ++bits) {
        const double want = smallFloat(bits, 6);
        const float got = Float11::decode(bits);
        if (std::isnan(want)) {
            EXPECT_TRUE(std::isnan(got)) << bits;
            continue;
        }
        ASSERT_EQ(double(got), want) << bits;
        Losses l;
        EXPECT_EQ(Float11::encode(got, l), bits) << bits;
    }
    for (std::uint32_t bits = 0; bits < 1024; ++bits) {
        const double want = smallFloat(bits, 5);
        if (std::isnan(want)) continue;
        ASSERT_EQ(double(Float10::decode(bits)), want) << bits;
        Losses l;
        EXPECT_EQ(Float10::encode(Float10::decode(bits), l), bits) << bits;
    }
    EXPECT_EQ(Float11::kMax, 65024.0f);
    EXPECT_EQ(Float10::kMax, 64512.0f);
}

// Encoding rounds to the nearest code, ties to the even one, over the whole range (denormals
// included); what the format cannot hold is counted.
TEST(PackedFloat, SmallFloatsRoundToNearestAndCountWhatTheyCannotHold) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> logv(-20.0, 16.0);
    for (int i = 0; i < 200000; ++i) {
        const float v = float(std::exp2(logv(rng)));
        Losses l;
        const std::uint32_t b = Float11::encode(v, l);
        const double q = smallFloat(b, 6);
        if (v >= 65024.0f) {
            EXPECT_EQ(b, Float11::kMaxFinite);
            continue;
        }
        // No code lies nearer: the neighbours are at least as far.
        const double below = b > 0 ? smallFloat(b - 1, 6) : -INFINITY, above = smallFloat(b + 1, 6);
        ASSERT_LE(std::abs(q - v), std::abs(below - v)) << v;
        ASSERT_LE(std::abs(q - v), std::abs(above - v)) << v;
        if (std::abs(q - v) == std::abs(above - v) || std::abs(q - v) == std::abs(below - v)) {
            EXPECT_EQ(b & 1u, 0u) << "tie to even at " << v;
        }
        EXPECT_EQ(l.clamped + l.negative + l.nonFinite, 0) << v;
    }
    // A tie: halfway between 1 and 1 + 1/64 goes to 1 (even), between 1 + 1/64 and 1 + 2/64 up.
    Losses l;
    EXPECT_EQ(smallFloat(Float11::encode(1.0f + 1.0f / 128, l), 6), 1.0);
    EXPECT_EQ(smallFloat(Float11::encode(1.0f + 3.0f / 128, l), 6), 1.0 + 2.0 / 64);
    // Beyond the largest finite value: clamped and counted; negatives 0 and counted; NaN and
    // +Inf kept.
    EXPECT_EQ(Float11::encode(1e6f, l), Float11::kMaxFinite);
    EXPECT_EQ(l.clamped, 1);
    EXPECT_EQ(Float10::encode(-3.0f, l), 0u);
    EXPECT_EQ(l.negative, 1);
    EXPECT_TRUE(std::isnan(Float11::decode(Float11::encode(NAN, l))));
    EXPECT_TRUE(std::isinf(Float11::decode(Float11::encode(INFINITY, l))));
    EXPECT_EQ(l.nonFinite, 0);
    // The packing: R in bits 0-10, G in 11-21, B in 22-31.
    const float rgb[3] = {1.0f, 2.0f, 0.5f};
    const std::uint32_t p = encodeB10G11R11(rgb, l);
    EXPECT_EQ(b10g11r11Value(p, 0), 1.0);
    EXPECT_EQ(b10g11r11Value(p, 1), 2.0);
    EXPECT_EQ(b10g11r11Value(p, 2), 0.5);
    float back[3];
    decodeB10G11R11(p, back);
    EXPECT_EQ(back[0], 1.0f);
    EXPECT_EQ(back[1], 2.0f);
    EXPECT_EQ(back[2], 0.5f);
}

// RGB9_E5 by OpenGL's algorithm: the shared exponent is the brightest channel's, each
// mantissa the channel rounded at that exponent, so every channel's error is at most half a
// step of 2^(e - 24) and the brightest channel's relative error at most 2^-9.
TEST(PackedFloat, SharedExponentFollowsTheOpenGlAlgorithm) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> logv(-18.0, 15.9), ratio(-12.0, 0.0);
    for (int i = 0; i < 200000; ++i) {
        const double top = std::exp2(logv(rng));
        float rgb[3];
        for (float& c : rgb) c = float(top * std::exp2(ratio(rng)));
        rgb[i % 3] = float(top);
        Losses l;
        const std::uint32_t v = encodeE5B9G9R9(rgb, l);
        EXPECT_EQ(l.clamped + l.negative + l.nonFinite, 0);
        const double step = std::ldexp(1.0, int(v >> 27) - 24);
        float back[3];
        decodeE5B9G9R9(v, back);
        for (int c = 0; c < 3; ++c) {
            ASSERT_EQ(double(back[c]), sharedExponent(v, c));
            ASSERT_LE(std::abs(double(back[c]) - rgb[c]), 0.5 * step + 1e-30) << rgb[c];
        }
        if (top >= std::ldexp(1.0, -15)) {
            ASSERT_LE(std::abs(back[i % 3] - top) / top, std::ldexp(1.0, -9)) << top;
        }
        // The exponent is the smallest that holds the brightest channel (its mantissa >= 256,
        // unless the exponent is already the smallest).
        if ((v >> 27) > 0) {
            EXPECT_GE((v >> (9 * (i % 3))) & 511u, 256u) << top;
        }
    }
    Losses l;
    const float big[3] = {1e9f, -1.0f, NAN};
    const std::uint32_t v = encodeE5B9G9R9(big, l);
    EXPECT_EQ(sharedExponent(v, 0), double(kE5B9G9R9Max));
    EXPECT_EQ(sharedExponent(v, 1), 0.0);
    EXPECT_EQ(sharedExponent(v, 2), 0.0);
    EXPECT_EQ(l.clamped, 1);
    EXPECT_EQ(l.negative, 1);
    EXPECT_EQ(l.nonFinite, 1);
    EXPECT_EQ(kE5B9G9R9Max, 65408.0f);
    const float zero[3] = {0, 0, 0};
    EXPECT_EQ(encodeE5B9G9R9(zero, l), 0u);
}
