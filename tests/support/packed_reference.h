// Decoders of the packed unsigned floats written from the specifications alone, for tests
// that check libenvmap's encoders and texture containers: Vulkan 1.3 "Unsigned 11-Bit and
// 10-Bit Floating-Point Numbers" (value 2^(e-15) (1 + m / 2^M); e = 0: 2^-14 m / 2^M; e = 31:
// Inf or NaN) and OpenGL 4.5 section 8.5.2, RGB9_E5 (value m 2^(e - 15 - 9)).
#pragma once

#include <cmath>
#include <cstdint>

namespace envmap::test {

inline double smallFloatValue(std::uint32_t bits, int mantissaBits) {
    const std::uint32_t e = bits >> mantissaBits, m = bits & ((1u << mantissaBits) - 1);
    const double scale = std::ldexp(1.0, -mantissaBits);
    if (e == 0) return std::ldexp(m * scale, -14);
    if (e == 31) return m ? NAN : INFINITY;
    return std::ldexp(1.0 + m * scale, int(e) - 15);
}

// Channel c (0 R, 1 G, 2 B) of a B10G11R11 word: R bits 0-10, G 11-21 (11-bit), B 22-31 (10-bit).
inline double b10g11r11Value(std::uint32_t v, int c) {
    return c == 2 ? smallFloatValue(v >> 22, 5) : smallFloatValue((v >> (11 * c)) & 0x7FFu, 6);
}

// Channel c of an E5B9G9R9 word: 9-bit mantissas at bits 0, 9, 18, the exponent at 27-31.
inline double e5b9g9r9Value(std::uint32_t v, int c) {
    return std::ldexp(double((v >> (9 * c)) & 511u), int(v >> 27) - 24);
}

}  // namespace envmap::test
