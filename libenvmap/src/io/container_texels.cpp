// Texels of the texture containers (KTX2, DDS): RGBA or RGB half (IEEE 754 binary16, through
// Imath's half) or float, and the packed unsigned floats of io/packed_float.h, little-endian.
#include "io/io_internal.h"
#include "io/packed_float.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace envmap::io {

int texelBytes(ContainerTexel t) {
    switch (t) {
        case ContainerTexel::Rgba16f: return 8;
        case ContainerTexel::Rgba32f: return 16;
        case ContainerTexel::Rgb16f: return 6;
        case ContainerTexel::Rgb32f: return 12;
        case ContainerTexel::B10G11R11:
        case ContainerTexel::E5B9G9R9: return 4;
    }
    return 0;
}

int texelChannels(ContainerTexel t) {
    return t == ContainerTexel::Rgba16f || t == ContainerTexel::Rgba32f ? 4 : 3;
}

const char* texelTypeName(ContainerTexel t) {
    switch (t) {
        case ContainerTexel::Rgba16f:
        case ContainerTexel::Rgb16f: return "half";
        case ContainerTexel::Rgba32f:
        case ContainerTexel::Rgb32f: return "float";
        case ContainerTexel::B10G11R11: return "b10g11r11";
        case ContainerTexel::E5B9G9R9: return "e5b9g9r9";
    }
    return "";
}

ContainerTexel containerTexelOf(const WriteOptions& options) {
    switch (options.packed) {
        case PackedFloat::B10G11R11: return ContainerTexel::B10G11R11;
        case PackedFloat::E5B9G9R9: return ContainerTexel::E5B9G9R9;
        case PackedFloat::None: break;
    }
    return options.half ? ContainerTexel::Rgba16f : ContainerTexel::Rgba32f;
}

namespace {

void put16(unsigned char* out, std::uint16_t v) { out[0] = static_cast<unsigned char>(v & 0xff), out[1] = static_cast<unsigned char>(v >> 8); }
void put32(unsigned char* out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xff);
}

}  // namespace

void TexelEncoder::put(const float* rgba, bool level0, unsigned char* out) {
    switch (type_) {
        case ContainerTexel::Rgba16f:
        case ContainerTexel::Rgb16f:
            for (int c = 0; c < texelChannels(type_); ++c) {
                float v = rgba[c];
                if (std::isfinite(v) && std::abs(v) > 65504.0f) {
                    clampedHalf_ += level0;
                    v = std::copysign(65504.0f, v);
                }
                put16(out + 2 * c, ::half(v).bits());
            }
            return;
        case ContainerTexel::Rgba32f:
        case ContainerTexel::Rgb32f:
            for (int c = 0; c < texelChannels(type_); ++c) {
                std::uint32_t bits;
                std::memcpy(&bits, &rgba[c], 4);
                put32(out + 4 * c, bits);
            }
            return;
        case ContainerTexel::B10G11R11:
        case ContainerTexel::E5B9G9R9: {
            packed::Losses losses;
            const bool b10 = type_ == ContainerTexel::B10G11R11;
            const std::uint32_t v = b10 ? packed::encodeB10G11R11(rgba, losses) : packed::encodeE5B9G9R9(rgba, losses);
            put32(out, v);
            if (!level0) return;
            clamped_ += losses.clamped, negative_ += losses.negative, nonFinite_ += losses.nonFinite;
            // The rounding error against the brightest channel, for texels the format holds in
            // its normal range and that were not clamped.
            const float top = std::max({rgba[0], rgba[1], rgba[2]});
            if (losses.clamped || losses.nonFinite || !(top >= 0x1p-14f) || !std::isfinite(top)) return;
            float back[3];
            b10 ? packed::decodeB10G11R11(v, back) : packed::decodeE5B9G9R9(v, back);
            for (int c = 0; c < 3; ++c)
                if (rgba[c] >= 0) maxRel_ = std::max(maxRel_, std::abs(double(back[c]) - double(rgba[c])) / double(top));
            return;
        }
    }
}

void TexelEncoder::report(WriteReport& report, bool hadAlpha) const {
    report.clampedHalf += clampedHalf_;
    report.clampedPacked += clamped_;
    report.negativeZeroed += negative_;
    report.nonFiniteZeroed += nonFinite_;
    report.packedMaxRelError = std::max(report.packedMaxRelError, maxRel_);
    if (hadAlpha && texelChannels(type_) == 3) report.alphaDropped = true;
}

void decodeTexel(ContainerTexel type, const unsigned char* in, float* rgba) {
    rgba[3] = 1.0f;
    switch (type) {
        case ContainerTexel::Rgba16f:
        case ContainerTexel::Rgb16f:
            for (int c = 0; c < texelChannels(type); ++c) {
                ::half h;
                h.setBits(std::uint16_t(in[2 * c] | (in[2 * c + 1] << 8)));
                rgba[c] = float(h);
            }
            return;
        case ContainerTexel::Rgba32f:
        case ContainerTexel::Rgb32f:
            for (int c = 0; c < texelChannels(type); ++c) {
                const std::uint32_t bits = le32(in + 4 * c);
                std::memcpy(&rgba[c], &bits, 4);
            }
            return;
        case ContainerTexel::B10G11R11: packed::decodeB10G11R11(le32(in), rgba); return;
        case ContainerTexel::E5B9G9R9: packed::decodeE5B9G9R9(le32(in), rgba); return;
    }
}

void containerHeader(oiio::Header& header, const char* fileFormat, std::uint32_t width, std::uint32_t height,
                     std::uint32_t faces, ContainerTexel type) {
    header.fileFormat = fileFormat;
    header.width = int(width);
    header.height = int(height * faces);
    header.pixelType = texelTypeName(type);
    header.compression = "none";
    header.channelNames = texelChannels(type) == 4 ? std::vector<std::string>{"R", "G", "B", "A"}
                                                   : std::vector<std::string>{"R", "G", "B"};
    if (faces == 6) header.strings = {{"envmap:format", "cube"}, {"envmap:layout", "vstrip"}, {"envmap:grid", "cell"}};
}

bool readContainerRows(std::istream& in, ContainerTexel type, std::uint32_t width, std::uint32_t height,
                       std::uint32_t faces, int channels, float* out,
                       const std::function<std::uint64_t(std::uint32_t face, std::uint32_t y)>& rowOffset, bool flipRows,
                       std::string& error) {
    const std::size_t texel = std::size_t(texelBytes(type));
    std::vector<unsigned char> row(std::size_t(width) * texel);
    float rgba[4];
    for (std::uint32_t f = 0; f < faces; ++f)
        for (std::uint32_t y = 0; y < height; ++y) {
            in.seekg(std::streamoff(rowOffset(f, y)));
            if (!in.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size()))) {
                error = "the file ends inside the level";
                return false;
            }
            const std::uint32_t outY = f * height + (flipRows ? height - 1 - y : y);
            float* d = out + std::size_t(outY) * width * std::size_t(channels);
            for (std::uint32_t x = 0; x < width; ++x, d += channels) {
                decodeTexel(type, &row[std::size_t(x) * texel], rgba);
                std::copy_n(rgba, channels, d);
            }
        }
    return true;
}

}  // namespace envmap::io
