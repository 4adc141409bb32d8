// Images: an owning linear-float image and non-owning views over it.
//
// Pixels are interleaved float32, `channels` per pixel (1..4), rows top to bottom. Values
// are scene-linear; colour transforms happen at the file boundary (envmap/io.h). A view is a
// window (x0, y0, width, height) into some image, with the row stride of its parent, so that
// a cube map is six face views over one allocation (EnvMap) and layouts pack views without
// copying through temporaries.
#pragma once

#include "envmap/export.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace envmap {

// Largest number of pixels an image may have. Checked before any allocation so that an
// absurd or overflowing size is refused with a message rather than a bad_alloc.
inline constexpr std::int64_t kMaxPixels = std::int64_t(1) << 34;  // 16 Gi pixels

struct ImageView {
    float* data = nullptr;
    int width = 0, height = 0, channels = 0;
    std::ptrdiff_t rowStride = 0;  // in floats

    float* row(int y) const { return data + std::ptrdiff_t(y) * rowStride; }
    float* at(int x, int y) const { return row(y) + std::ptrdiff_t(x) * channels; }
    ImageView sub(int x0, int y0, int w, int h) const { return {at(x0, y0), w, h, channels, rowStride}; }
};

struct ConstImageView {
    const float* data = nullptr;
    int width = 0, height = 0, channels = 0;
    std::ptrdiff_t rowStride = 0;

    ConstImageView() = default;
    ConstImageView(const float* d, int w, int h, int c, std::ptrdiff_t s)
        : data(d), width(w), height(h), channels(c), rowStride(s) {}
    ConstImageView(const ImageView& v)  // NOLINT: a mutable view is also a const one
        : data(v.data), width(v.width), height(v.height), channels(v.channels), rowStride(v.rowStride) {}

    const float* row(int y) const { return data + std::ptrdiff_t(y) * rowStride; }
    const float* at(int x, int y) const { return row(y) + std::ptrdiff_t(x) * channels; }
    ConstImageView sub(int x0, int y0, int w, int h) const { return {at(x0, y0), w, h, channels, rowStride}; }
};

class ENVMAP_API Image {
public:
    Image() = default;
    // Throws Error(Usage) for non-positive sizes, channels outside 1..4, or more than kMaxPixels.
    Image(int width, int height, int channels, float fill = 0.0f);

    int width() const { return width_; }
    int height() const { return height_; }
    int channels() const { return channels_; }
    bool empty() const { return pixels_.empty(); }
    std::size_t pixelCount() const { return std::size_t(width_) * std::size_t(height_); }

    float* data() { return pixels_.data(); }
    const float* data() const { return pixels_.data(); }
    float* at(int x, int y) { return pixels_.data() + (std::size_t(y) * width_ + x) * channels_; }
    const float* at(int x, int y) const { return pixels_.data() + (std::size_t(y) * width_ + x) * channels_; }

    ImageView view() { return {pixels_.data(), width_, height_, channels_, std::ptrdiff_t(width_) * channels_}; }
    ConstImageView view() const { return {pixels_.data(), width_, height_, channels_, std::ptrdiff_t(width_) * channels_}; }
    std::vector<float>& pixels() { return pixels_; }
    const std::vector<float>& pixels() const { return pixels_; }

private:
    int width_ = 0, height_ = 0, channels_ = 0;
    std::vector<float> pixels_;
};

// Throws Error(Usage) unless 0 < width, height, width * height <= kMaxPixels and 1 <= channels <= 4.
ENVMAP_API void checkImageSize(std::int64_t width, std::int64_t height, int channels, const char* what = "image");

// Copies src into dst (same size and channels; throws Error(Internal) otherwise).
ENVMAP_API void copyPixels(ConstImageView src, ImageView dst);

}  // namespace envmap
