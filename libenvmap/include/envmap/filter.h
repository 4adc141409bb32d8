// Reconstruction filters and the treatment of non-finite texels: the modes shared by the
// sampler (sampler.h), the CPU and GPU conversions (convert.h, gpu.h) and the bakers.
#pragma once

#include "envmap/modes.h"

#include <cstdint>
#include <optional>
#include <string_view>

namespace envmap {

enum class Filter : std::uint8_t {
    Nearest,   // the texel containing the point
    Bilinear,  // continuous everywhere on the sphere (EnvSampler)
    Bicubic,   // Catmull-Rom over 4x4 texels, clamped to the central 2x2 texels' range
    Area,      // the solid-angle-weighted mean over the output texel's footprint (convert only)
};
inline constexpr ModeName<Filter> kFilterNames[] = {{"nearest", Filter::Nearest},
                                                    {"bilinear", Filter::Bilinear},
                                                    {"bicubic", Filter::Bicubic},
                                                    {"area", Filter::Area},
                                                    {"linear", Filter::Bilinear}};
constexpr std::span<const ModeName<Filter>> modeNames(Filter) { return kFilterNames; }
constexpr std::string_view modeKind(Filter) { return "filter"; }
inline std::string_view toString(Filter f) { return modeName(f); }
inline std::optional<Filter> parseFilter(std::string_view s) { return parseMode<Filter>(s); }

// How non-finite source texels are treated (the same by every filter and device).
enum class NanPolicy : std::uint8_t {
    Repair,  // read as 0 by every filter tap; the default (the CLI reports the count)
    Keep,    // passed through: a NaN reaches every output texel whose filter touches it
    Error,   // conversion fails with Error(Numeric) naming the count
};
inline constexpr ModeName<NanPolicy> kNanPolicyNames[] = {
    {"repair", NanPolicy::Repair}, {"keep", NanPolicy::Keep}, {"error", NanPolicy::Error}, {"zero", NanPolicy::Repair}};
constexpr std::span<const ModeName<NanPolicy>> modeNames(NanPolicy) { return kNanPolicyNames; }
constexpr std::string_view modeKind(NanPolicy) { return "NaN policy"; }
inline std::string_view toString(NanPolicy p) { return modeName(p); }
inline std::optional<NanPolicy> parseNanPolicy(std::string_view s) { return parseMode<NanPolicy>(s); }

// What output texels outside a disk format's domain hold.
enum class Outside : std::uint8_t {
    Extend,  // paraboloid: the continuation of the mapping; sphere: the rim's direction (-Z)
    Zero,    // zero in every channel
    // Zero colour outside, and alpha = the texel's coverage: the exact fraction of its area
    // inside the disk, multiplied into the map's own alpha or added as a channel (1 -> 2, 3 -> 4
    // channels). Straight alpha: a rim texel's colour is that of its inside. Other formats have
    // no outside and get no channel.
    Alpha,
};
inline constexpr ModeName<Outside> kOutsideNames[] = {
    {"extend", Outside::Extend}, {"zero", Outside::Zero}, {"alpha", Outside::Alpha}};
constexpr std::span<const ModeName<Outside>> modeNames(Outside) { return kOutsideNames; }
constexpr std::string_view modeKind(Outside) { return "outside policy"; }
inline std::string_view toString(Outside o) { return modeName(o); }

}  // namespace envmap
