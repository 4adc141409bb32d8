#include "gl/padded.h"

#include "envmap/parallel.h"

#include <algorithm>
#include <cmath>

namespace envmap::gpu {

std::vector<float> paddedTexels(const EnvSampler& sampler, const PadOptions& o) {
    const EnvMap& m = sampler.map();
    const int w = m.faceWidth(), h = m.faceHeight(), c = m.channels(), faces = m.faceCount();
    const int pw = w + 2 * o.pad, ph = h + 2 * o.pad, oc = o.rgba ? 4 : c;
    // Inside the face of a format without guard texels, fetch(face, x, y) is the stored texel.
    const bool guarded = isDisk(m.format());
    std::vector<float> out(std::size_t(pw) * ph * faces * oc);
    parallelFor(std::int64_t(ph) * faces, o.threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t r = b; r < e; ++r) {
            const int face = int(r / ph), y = int(r % ph) - o.pad;
            float* dst = out.data() + std::size_t(r) * pw * oc;
            const float* row = !guarded && y >= 0 && y < h ? m.face(face).row(y) : nullptr;
            for (int px = 0; px < pw; ++px, dst += oc) {
                const int x = px - o.pad;
                const float* t = row && x >= 0 && x < w ? row + std::size_t(x) * c : sampler.fetch(face, x, y);
                if (!o.rgba && !o.zeroNonFinite) {
                    std::copy_n(t, c, dst);
                    continue;
                }
                for (int k = 0; k < oc; ++k) {
                    const float v = k == 3 && o.rgba ? 1.0f : t[o.rgba && c < 3 ? 0 : k];
                    dst[k] = o.zeroNonFinite && !std::isfinite(v) ? 0.0f : v;
                }
            }
        }
    });
    return out;
}

GLenum floatInternalFormat(int channels) {
    static const GLenum f[] = {GL_R32F, GL_RG32F, GL_RGB32F, GL_RGBA32F};
    return f[channels - 1];
}

GLenum floatPixelFormat(int channels) {
    static const GLenum f[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    return f[channels - 1];
}

void uploadPadded(GLuint texture, int level, int firstLayer, const EnvMap& m, const PadOptions& o,
                  const std::vector<float>& texels) {
    const GlApi& g = gl();
    g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    g.TextureSubImage3D(texture, level, 0, 0, firstLayer, m.faceWidth() + 2 * o.pad, m.faceHeight() + 2 * o.pad,
                        m.faceCount(), floatPixelFormat(o.rgba ? 4 : m.channels()), GL_FLOAT, texels.data());
}

void uploadPadded(GLuint texture, int level, int firstLayer, const EnvSampler& sampler, const PadOptions& o) {
    uploadPadded(texture, level, firstLayer, sampler.map(), o, paddedTexels(sampler, o));
}

}  // namespace envmap::gpu
