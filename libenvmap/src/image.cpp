#include "envmap/image.h"

#include "envmap/error.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <new>
#include <string>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace envmap {

void checkImageSize(std::int64_t width, std::int64_t height, int channels, const char* what) {
    if (width <= 0 || height <= 0)
        throw Error(Error::Kind::Usage, std::string(what) + ": size " + std::to_string(width) + "x" +
                                            std::to_string(height) + " is not positive");
    if (channels < 1 || channels > 4)
        throw Error(Error::Kind::Usage, std::string(what) + ": " + std::to_string(channels) +
                                            " channels; expected 1 to 4");
    // width, height < 2^31 each, so the product cannot overflow int64.
    if (width * height > kMaxPixels)
        throw Error(Error::Kind::Usage, std::string(what) + ": " + std::to_string(width) + "x" +
                                            std::to_string(height) + " exceeds the limit of " +
                                            std::to_string(kMaxPixels) + " pixels");
}

namespace {

// Large images ask for transparent huge pages before their first touch: a 75 MB cube is then
// about 40 page faults instead of 18,000, which on a virtual machine cost more than the
// conversion that fills it (Linux's THP in "madvise" mode, Debian's default; elsewhere a no-op).
void adviseHugePages(void* data, std::size_t bytes) {
#ifdef __linux__
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    if (bytes < 2 * kHuge) return;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace

Image::Image(int width, int height, int channels, float fill) {
    checkImageSize(width, height, channels);
    width_ = width;
    height_ = height;
    channels_ = channels;
    const std::size_t values = std::size_t(width) * std::size_t(height) * std::size_t(channels);
    try {
        pixels_.reserve(values);
        adviseHugePages(pixels_.data(), values * sizeof(float));
        pixels_.assign(values, fill);
    } catch (const std::bad_alloc&) {
        throw OutOfMemory(values * sizeof(float), "a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                                                      std::to_string(channels) + " float image");
    }
}

void copyPixels(ConstImageView src, ImageView dst) {
    if (src.width != dst.width || src.height != dst.height || src.channels != dst.channels)
        throw Error(Error::Kind::Internal, "copyPixels: views differ in size or channels");
    const std::size_t rowBytes = std::size_t(src.width) * src.channels * sizeof(float);
    for (int y = 0; y < src.height; ++y) std::memcpy(dst.row(y), src.row(y), rowBytes);
}

}  // namespace envmap
