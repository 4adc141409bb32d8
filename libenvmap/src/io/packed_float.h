// The two packed unsigned-float texel formats of the texture containers, encoded and decoded
// as the specifications define them:
//
//   B10G11R11 (VK_FORMAT_B10G11R11_UFLOAT_PACK32, DXGI_FORMAT_R11G11B10_FLOAT): R in bits 0-10
//     and G in bits 11-21 as 11-bit unsigned floats (5-bit exponent, bias 15, 6-bit mantissa),
//     B in bits 22-31 as a 10-bit one (5-bit mantissa). Denormals, +Inf and NaN as in IEEE 754
//     (Vulkan 1.3, "Unsigned 11-Bit Floating-Point Numbers" and "Unsigned 10-Bit ..."; OpenGL
//     4.5 section 2.3.4.4). Largest finite values 65024 (11-bit) and 64512 (10-bit).
//   E5B9G9R9 (VK_FORMAT_E5B9G9R9_UFLOAT_PACK32, DXGI_FORMAT_R9G9B9E5_SHAREDEXP): 9-bit
//     mantissas of R, G, B in bits 0-8, 9-17, 18-26 and one shared 5-bit exponent (bias 15) in
//     bits 27-31, no implied leading one; encoded by the algorithm of OpenGL 4.5 section
//     8.5.2 (EXT_texture_shared_exponent), which rounds half up. Largest value 65408; no Inf
//     or NaN.
//
// Rounding is to nearest (ties to even for B10G11R11, as a float-to-float conversion rounds;
// half up for E5B9G9R9, as the GL algorithm says). Values the format cannot hold are counted:
// negatives become 0, finite values beyond the largest become the largest, NaN (and for
// E5B9G9R9 +Inf) become 0 and the largest.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace envmap::io::packed {

// What an encode could not keep, to add to a WriteReport.
struct Losses {
    std::int64_t negative = 0;   // negative channels written as 0
    std::int64_t clamped = 0;    // finite channels beyond the largest value, written as it
    std::int64_t nonFinite = 0;  // NaN (and +Inf where the format has none) written as 0 / the largest
};

// An unsigned float with a 5-bit exponent (bias 15) and `M` mantissa bits.
template <int M> struct SmallFloat {
    static constexpr std::uint32_t kInf = 31u << M;
    static constexpr std::uint32_t kMaxFinite = (30u << M) | ((1u << M) - 1);
    static constexpr float kMax = float((2.0 - std::ldexp(1.0, -M)) * 32768.0);

    static std::uint32_t encode(float v, Losses& losses) {
        if (std::isnan(v)) return kInf | 1u;  // a quiet NaN
        if (v <= 0.0f) {
            losses.negative += v < 0.0f;
            return 0;
        }
        if (std::isinf(v)) return kInf;
        int e;
        std::frexp(v, &e);
        --e;  // v = m * 2^e with m in [1, 2)
        // The quantum at this exponent; denormals share the smallest normal's (2^-14).
        const int qe = std::max(e, -14) - M;
        const double m = std::nearbyint(std::ldexp(double(v), -qe));  // ties to even
        // Normal numbers: m in [2^M, 2^(M+1)], the field (e + 15) << M plus the mantissa; the
        // carry of m = 2^(M+1) into the exponent is the same sum. Denormals: the field is m
        // itself (m = 2^M is the smallest normal, field 1 << M).
        const double bits = e < -14 ? m : std::ldexp(1.0, M) * double(e + 15) + m - std::ldexp(1.0, M);
        if (bits > double(kMaxFinite)) {
            ++losses.clamped;
            return kMaxFinite;
        }
        return std::uint32_t(bits);
    }

    static float decode(std::uint32_t bits) {
        const std::uint32_t e = (bits >> M) & 31u, m = bits & ((1u << M) - 1);
        if (e == 31) return m ? NAN : INFINITY;
        if (e == 0) return float(std::ldexp(double(m), -14 - M));
        return float(std::ldexp(double(m + (1u << M)), int(e) - 15 - M));
    }
};
using Float11 = SmallFloat<6>;
using Float10 = SmallFloat<5>;

inline std::uint32_t encodeB10G11R11(const float* rgb, Losses& losses) {
    return Float11::encode(rgb[0], losses) | (Float11::encode(rgb[1], losses) << 11) |
           (Float10::encode(rgb[2], losses) << 22);
}

inline void decodeB10G11R11(std::uint32_t v, float* rgb) {
    rgb[0] = Float11::decode(v & 0x7FFu);
    rgb[1] = Float11::decode((v >> 11) & 0x7FFu);
    rgb[2] = Float10::decode(v >> 22);
}

// OpenGL 4.5 section 8.5.2: N = 9 mantissa bits, B = 15, Emax = 31.
inline constexpr float kE5B9G9R9Max = 511.0f / 512.0f * 65536.0f;  // 65408

inline std::uint32_t encodeE5B9G9R9(const float* rgb, Losses& losses) {
    constexpr int N = 9, B = 15;
    float c[3];
    for (int k = 0; k < 3; ++k) {
        float v = rgb[k];
        if (std::isnan(v)) ++losses.nonFinite, v = 0.0f;
        else if (std::isinf(v) && v > 0) ++losses.nonFinite, v = kE5B9G9R9Max;
        else if (v < 0.0f) ++losses.negative, v = 0.0f;
        else if (v > kE5B9G9R9Max) ++losses.clamped, v = kE5B9G9R9Max;
        c[k] = v;
    }
    const float maxc = std::max({c[0], c[1], c[2]});
    int floorLog2 = -B - 1;
    if (maxc > 0.0f) {
        int e;
        std::frexp(maxc, &e);
        floorLog2 = std::max(floorLog2, e - 1);
    }
    int expShared = floorLog2 + 1 + B;
    if (std::floor(double(maxc) / std::ldexp(1.0, expShared - B - N) + 0.5) == double(1 << N)) ++expShared;
    std::uint32_t out = std::uint32_t(expShared) << 27;
    for (int k = 0; k < 3; ++k) {
        const auto s = std::uint32_t(std::floor(double(c[k]) / std::ldexp(1.0, expShared - B - N) + 0.5));
        out |= std::min(s, 511u) << (9 * k);
    }
    return out;
}

inline void decodeE5B9G9R9(std::uint32_t v, float* rgb) {
    const int e = int(v >> 27) - 15 - 9;
    for (int k = 0; k < 3; ++k) rgb[k] = float(std::ldexp(double((v >> (9 * k)) & 511u), e));
}

}  // namespace envmap::io::packed
