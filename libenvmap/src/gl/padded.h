// The source texture of the GPU conversion and of the GPU preview: every face of a map grown
// by `pad` texels on every side, each texel exactly what EnvSampler::fetch returns there (the
// neighbouring cube face, the lat-long wrap over the poles, a disk format's guard texels,
// also inside the face outside the disk). The shaders then read the texels the CPU reads,
// and the CPU keeps the single definition of the border rules.
#pragma once

#include "envmap/sampler.h"
#include "gl/gl_api.h"

#include <vector>

namespace envmap::gpu {

struct PadOptions {
    int pad = 0;                 // texels on every side, at most 2 (EnvSampler::fetch's reach)
    bool rgba = false;           // RGBA texels: grey maps replicated, alpha 1; else the map's channels
    bool zeroNonFinite = false;  // NaN and Inf read as 0 (the sampler's repair)
    int threads = 1;             // parallelFor over rows (0: all cores); the result does not depend on it
};

// All faces of sampler.map(), face after face, rows of (width + 2 pad) texels from y = -pad.
std::vector<float> paddedTexels(const EnvSampler& sampler, const PadOptions& options);

// GL_R32F .. GL_RGBA32F and GL_RED .. GL_RGBA for 1 to 4 float channels.
GLenum floatInternalFormat(int channels);
GLenum floatPixelFormat(int channels);

// Uploads paddedTexels(sampler, options) into mip `level`, layers firstLayer .. firstLayer +
// faces - 1, of `texture` (a 2D array or cube map texture with storage for them). Inside a
// gpu::Context::Current scope.
void uploadPadded(GLuint texture, int level, int firstLayer, const EnvSampler& sampler, const PadOptions& options);
// The same for texels already made by paddedTexels.
void uploadPadded(GLuint texture, int level, int firstLayer, const EnvMap& map, const PadOptions& options,
                  const std::vector<float>& texels);

}  // namespace envmap::gpu
