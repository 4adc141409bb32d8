// Cube maps as mip chains: each texel of level l + 1 is the mean of its 2 x 2 children at
// level l weighted by their exact solid angles (cube::Mapping::texelSolidAngle), so every
// level keeps the map's integral over each of its texels (a constant map stays constant: the
// white furnace holds at every level). The texture containers (KTX2, DDS) write these levels
// as RGBA; the prefiltered lighting (src/ibl/) reads them as its source pyramid.
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"

#include <string>
#include <vector>

namespace envmap {

namespace {

void requireCellCube(const EnvMap& map, const std::string& what) {
    if (map.format() != Format::Cube)
        throw Error(Error::Kind::Usage, what + " holds a cube map; this map is " + std::string(toString(map.format())) +
                                            " (convert it --to cube)");
    if (map.grid() != Grid::Cell)
        throw Error(Error::Kind::Usage, what + " samples on OpenGL's and Direct3D's texel grid (cell); this map has grid "
                                               "node (convert it with --grid cell)");
}

}  // namespace

std::vector<EnvMap> cubeMipPyramid(const EnvMap& cube, int levels) {
    requireCellCube(cube, "a cube mip chain");
    const int n = cube.faceWidth();
    int full = 1;
    while ((n >> (full - 1)) % 2 == 0) ++full;  // halving while the face size is even
    if (levels <= 0) levels = full;
    if (levels > full)
        throw Error(Error::Kind::Usage, "a cube mip chain of " + std::to_string(levels) + " levels needs faces of " +
                                            std::to_string(1 << (levels - 1)) + " x k texels; these faces are " +
                                            std::to_string(n) + " across");
    std::vector<EnvMap> chain;
    chain.reserve(std::size_t(levels));
    chain.push_back(cube);
    for (int l = 1; l < levels; ++l) chain.push_back(io::halveMap(chain.back()));
    return chain;
}

namespace io {

int cubeMipLevels(const EnvMap& map, const std::string& path, bool mips) {
    requireCellCube(map, "'" + path + "': this container");
    const int n = map.faceWidth();
    if (!mips) return 1;
    if (n & (n - 1))
        throw Error(Error::Kind::Usage, "'" + path + "': --mips needs a power-of-two face size (each level half the one "
                                                     "above); this cube's faces are " + std::to_string(n));
    int levels = 1;
    while ((n >> (levels - 1)) > 1) ++levels;
    return levels;
}

// A level as RGBA: grey replicated, alpha 1 where the map has none.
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

std::vector<CubeLevel> cubeMipChain(const EnvMap& map, int levels) {
    std::vector<CubeLevel> chain;
    for (const EnvMap& level : cubeMipPyramid(map, levels)) chain.push_back(rgbaOf(level));
    return chain;
}

std::vector<CubeLevel> cubeLevelsOf(std::span<const EnvMap> levels, const std::string& path) {
    if (levels.empty()) throw Error(Error::Kind::Usage, "'" + path + "': a mip chain needs at least one level");
    const int n0 = levels[0].faceWidth();
    std::vector<CubeLevel> chain;
    for (std::size_t l = 0; l < levels.size(); ++l) {
        const EnvMap& m = levels[l];
        requireCellCube(m, "'" + path + "': this container");
        if ((n0 >> l) < 1 || m.faceWidth() != (n0 >> l) || m.channels() != levels[0].channels())
            throw Error(Error::Kind::Usage, "'" + path + "': level " + std::to_string(l) + " of a mip chain must have " +
                                                std::to_string(n0 >> l) + " x " + std::to_string(n0 >> l) +
                                                " faces and the channels of level 0; it has " +
                                                std::to_string(m.faceWidth()) + " and " + std::to_string(m.channels()));
        chain.push_back(rgbaOf(m));
    }
    return chain;
}

}  // namespace io

}  // namespace envmap
