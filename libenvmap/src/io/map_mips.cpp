// Mip levels of any map for tiled OpenEXR files: each texel of level l + 1 is the mean of its
// 2 x 2 children at level l weighted by their exact solid angles, so that every level keeps the
// map's integral over each of its texels and a constant map stays constant (the rule of
// io/cube_mips.cpp, for every format of the registry: on the cell grid a texel of a face of
// size n / 2 covers exactly four texels of the face of size n).
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"
#include "envmap/layout.h"

#include <algorithm>
#include <span>
#include <string>
#include <vector>

namespace envmap::io {

namespace {

std::string quoted(const std::string& path) { return "'" + path + "'"; }

}  // namespace

EnvMap halveMap(const EnvMap& m) {
    const Format f = m.format();
    const int n = m.size(), w = m.faceWidth(), h = m.faceHeight(), c = m.channels();
    if (n % 2 || w % 2 || h % 2) return {};
    FaceDims d;
    try {
        d = faceDims(f, n / 2);
    } catch (const Error&) {
        return {};
    }
    if (d.width * 2 != w || d.height * 2 != h) return {};
    EnvMap out(f, n / 2, c, Grid::Cell);
    visit(f, [&](auto mapping) {
        using M = decltype(mapping);
        std::vector<double> omega(std::size_t(w) * std::size_t(h));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) omega[std::size_t(y) * w + x] = M::texelSolidAngle(Grid::Cell, n, x, y);
        for (int face = 0; face < m.faceCount(); ++face)
            for (int y = 0; y < d.height; ++y)
                for (int x = 0; x < d.width; ++x) {
                    double acc[4] = {0, 0, 0, 0}, total = 0;
                    for (int j = 0; j < 2; ++j)
                        for (int i = 0; i < 2; ++i) {
                            const int cx = 2 * x + i, cy = 2 * y + j;
                            const double o = omega[std::size_t(cy) * w + cx];
                            const float* s = m.face(face).at(cx, cy);
                            for (int k = 0; k < c; ++k) acc[k] += o * s[k];
                            total += o;
                        }
                    float* t = out.face(face).at(x, y);
                    for (int k = 0; k < c; ++k) t[k] = total > 0 ? float(acc[k] / total) : 0.0f;  // outside a disk: 0
                }
    });
    return out;
}

namespace {

// The map's solid-angle-weighted mean over the sphere.
std::vector<float> sphereMean(const EnvMap& m) {
    const int c = m.channels();
    std::vector<double> acc(std::size_t(c), 0.0);
    double total = 0;
    visit(m.format(), [&](auto mapping) {
        using M = decltype(mapping);
        for (int face = 0; face < m.faceCount(); ++face)
            for (int y = 0; y < m.faceHeight(); ++y)
                for (int x = 0; x < m.faceWidth(); ++x) {
                    const double o = M::texelSolidAngle(m.grid(), m.size(), x, y);
                    const float* s = m.face(face).at(x, y);
                    for (int k = 0; k < c; ++k) acc[std::size_t(k)] += o * s[k];
                    total += o;
                }
    });
    std::vector<float> r(static_cast<std::size_t>(c));
    for (int k = 0; k < c; ++k) r[std::size_t(k)] = total > 0 ? float(acc[std::size_t(k)] / total) : 0.0f;
    return r;
}

}  // namespace

std::vector<Image> exrMipLevels(std::span<const EnvMap> given, Layout layout, const std::string& path) {
    const EnvMap& map = given[0];
    for (const EnvMap& m : given)
        if (m.grid() != Grid::Cell)
            throw Error(Error::Kind::Usage, quoted(path) + ": --mips needs the cell grid, on which a texel's four children "
                                                           "tile it (the node grid's texels do not nest); convert with --grid cell");
    if (layout == Layout::Separate || layout == Layout::ExrCube)
        throw Error(Error::Kind::Usage, quoted(path) + ": --mips writes one mip-mapped image; layout " +
                                            std::string(toString(layout)) + " is not one (use a single image layout)");
    const Image level0 = packLayout(map, layout);
    // OpenEXR's ROUND_DOWN levels of the packed image (ImfTiledMisc.cpp: floor(log2(max)) + 1).
    const int levels = [&] {
        int l = 1;
        for (int s = std::max(level0.width(), level0.height()); s > 1; s /= 2) ++l;
        return l;
    }();
    std::vector<Image> out;
    EnvMap current = map;
    bool halving = true;
    std::vector<float> mean;
    for (int l = 1; l < levels; ++l) {
        const int w = std::max(1, level0.width() >> l), h = std::max(1, level0.height() >> l);
        if (std::size_t(l) < given.size()) {  // a level given as it is
            Image packed = packLayout(given[std::size_t(l)], layout);
            if (packed.width() != w || packed.height() != h || packed.channels() != map.channels())
                throw Error(Error::Kind::Usage, quoted(path) + ": mip level " + std::to_string(l) + " is " +
                                                    std::to_string(packed.width()) + "x" + std::to_string(packed.height()) +
                                                    "; OpenEXR's level " + std::to_string(l) + " of a " +
                                                    std::to_string(level0.width()) + "x" + std::to_string(level0.height()) +
                                                    " image is " + std::to_string(w) + "x" + std::to_string(h));
            out.push_back(std::move(packed));
            current = given[std::size_t(l)];
            continue;
        }
        if (halving) {
            EnvMap next = halveMap(current);
            if (!next.empty()) {
                next.setLayout(layout);
                Image packed = packLayout(next, layout);
                if (packed.width() == w && packed.height() == h) {
                    out.push_back(std::move(packed));
                    current = std::move(next);
                    continue;
                }
            }
            halving = false;
            // Faces that do not halve before they reach their smallest: a size that is not a
            // power of two.
            if (current.faceWidth() > 2 && current.faceHeight() > 2)
                throw Error(Error::Kind::Usage, quoted(path) + ": --mips needs faces that halve down to one texel "
                                                               "(a power-of-two size); this map's faces are " +
                                                    std::to_string(map.faceWidth()) + "x" +
                                                    std::to_string(map.faceHeight()));
            mean = sphereMean(current);
        }
        Image tail(w, h, map.channels());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) std::copy(mean.begin(), mean.end(), tail.at(x, y));
        out.push_back(std::move(tail));
    }
    return out;
}

}  // namespace envmap::io
