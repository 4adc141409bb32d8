// Cube maps as RGBA levels for the texture containers (KTX2, DDS), with their mip chains
// reduced in solid angle: each texel of level l + 1 is the mean of its 2 x 2 children at level
// l weighted by their exact solid angles (cube::Mapping::texelSolidAngle), so every level
// keeps the map's integral over each of its texels (a constant map stays constant: the white
// furnace holds at every level).
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"

#include <string>
#include <vector>

namespace envmap::io {

namespace {

// Level 0 as RGBA: grey replicated, alpha 1 where the map has none.
CubeLevel rgbaOf(const EnvMap& map) {
    const int n = map.faceWidth(), c = map.channels();
    CubeLevel out(6, std::vector<float>(std::size_t(n) * std::size_t(n) * 4));
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float* s = map.face(f).at(x, y);
                float* d = &out[std::size_t(f)][(std::size_t(y) * std::size_t(n) + std::size_t(x)) * 4];
                if (c <= 2) d[0] = d[1] = d[2] = s[0];
                else d[0] = s[0], d[1] = s[1], d[2] = s[2];
                d[3] = c == 2 ? s[1] : c == 4 ? s[3] : 1.0f;
            }
    return out;
}

// Level l + 1 from level l (size n, even): solid-angle-weighted means of 2 x 2 children.
CubeLevel reduce(const CubeLevel& fine, int n) {
    const int m = n / 2;
    std::vector<double> omega(std::size_t(n) * std::size_t(n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) omega[std::size_t(y) * n + x] = cube::Mapping::texelSolidAngle(Grid::Cell, n, x, y);
    CubeLevel out(6, std::vector<float>(std::size_t(m) * std::size_t(m) * 4));
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x) {
                double acc[4] = {0, 0, 0, 0}, w = 0;
                for (int j = 0; j < 2; ++j)
                    for (int i = 0; i < 2; ++i) {
                        const int cx = 2 * x + i, cy = 2 * y + j;
                        const double o = omega[std::size_t(cy) * n + cx];
                        const float* s = &fine[std::size_t(f)][(std::size_t(cy) * std::size_t(n) + std::size_t(cx)) * 4];
                        for (int k = 0; k < 4; ++k) acc[k] += o * s[k];
                        w += o;
                    }
                float* d = &out[std::size_t(f)][(std::size_t(y) * std::size_t(m) + std::size_t(x)) * 4];
                for (int k = 0; k < 4; ++k) d[k] = float(acc[k] / w);
            }
    return out;
}

}  // namespace

int cubeMipLevels(const EnvMap& map, const std::string& path, bool mips) {
    if (map.format() != Format::Cube)
        throw Error(Error::Kind::Usage, "'" + path + "': this container holds a cube map; this map is " +
                                            std::string(toString(map.format())) + " (convert it --to cube)");
    if (map.grid() != Grid::Cell)
        throw Error(Error::Kind::Usage, "'" + path + "': texture cube maps sample on OpenGL's and Direct3D's texel grid "
                                                     "(cell); this map has grid node (convert it with --grid cell)");
    const int n = map.faceWidth();
    if (!mips) return 1;
    if (n & (n - 1))
        throw Error(Error::Kind::Usage, "'" + path + "': --mips needs a power-of-two face size (each level half the one "
                                                     "above); this cube's faces are " + std::to_string(n));
    int levels = 1;
    while ((n >> (levels - 1)) > 1) ++levels;
    return levels;
}

std::vector<CubeLevel> cubeMipChain(const EnvMap& map, int levels) {
    std::vector<CubeLevel> chain;
    chain.push_back(rgbaOf(map));
    for (int l = 1; l < levels; ++l) chain.push_back(reduce(chain.back(), map.faceWidth() >> (l - 1)));
    return chain;
}

}  // namespace envmap::io
