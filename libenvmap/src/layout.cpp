// Layouts: moving face texels between an EnvMap (GL-oriented faces stacked in one image)
// and the arrangements used in files. See layout.h for the pictures.
//
// OpenEXR's cube (ExrCube). Source: OpenEXR src/lib/OpenEXR/ImfEnvmap.cpp, namespace CubeMap.
// The file is a 1x6 strip +X,-X,+Y,-Y,+Z,-Z of N x N faces; a position (px, py) in face f maps
// to  dir = f's axis with the other two components a = 2 px/(N-1) - 1, b = 2 py/(N-1) - 1:
//     +X (1, a, b)  -X (-1, a, b)  +Y (a, 1, b)  -Y (a, -1, b)  +Z (a, b, 1)  -Z (a, b, -1)
// and CubeMap::pixelPosition stores it at image column / row (relative to the face):
//     +X (py, N-1-px)   -X (N-1-py, N-1-px)   +Y (px, N-1-py)   -Y (px, py)
//     +Z (N-1-px, N-1-py)   -Z (px, N-1-py).
// With s = column/(N-1), t = row/(N-1) that gives, for the stored face image,
//     +X: (1, 1-2t, 2s-1)   -X: (-1, 1-2t, 1-2s)   +Y: (2s-1, 1, 1-2t)   -Y: (2s-1, -1, 2t-1)
//     +Z: (1-2s, 1-2t, 1)   -Z: (2s-1, 1-2t, -1)
// Against the GL table (mapping/cube.h): ±X and ±Z are the GL faces mirrored left-right,
// ±Y the GL faces mirrored top-bottom, and the grid is Grid::Node (divides by N-1).
#include "envmap/layout.h"
#include "layout_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"

#include <array>
#include <cstring>

namespace envmap {

namespace {

// How a face sits in a packed image: the cell (in face units) and the transform applied to
// the GL face when it is stored there.
enum class Orient : std::uint8_t { Same, FlipX, FlipY, Rot180, Transpose, AntiTranspose };

struct Cell {
    int cx, cy;
    Orient orient;
};

struct CubeLayoutDesc {
    int cellsX, cellsY;
    std::array<Cell, 6> cells;  // indexed by GL face +X, -X, +Y, -Y, +Z, -Z
    int padX = 0, padY = 0;     // texels of padding left and right of the image, above and below each row of cells
    int width(int n) const { return cellsX * n + 2 * padX; }
    int height(int n) const { return cellsY * (n + 2 * padY); }
    int cellX(const Cell& c, int n) const { return padX + c.cx * n; }
    int cellY(const Cell& c, int n) const { return padY + c.cy * (n + 2 * padY); }
};

const CubeLayoutDesc* cubeLayout(Layout l) {
    using O = Orient;
    //                                     +X           -X           +Y           -Y           +Z           -Z
    static const CubeLayoutDesc hcross{4, 3, {{{2, 1, O::Same}, {0, 1, O::Same}, {1, 0, O::Same}, {1, 2, O::Same}, {1, 1, O::Same}, {3, 1, O::Same}}}};
    static const CubeLayoutDesc vcross{3, 4, {{{2, 1, O::Same}, {0, 1, O::Same}, {1, 0, O::Same}, {1, 2, O::Same}, {1, 1, O::Same}, {1, 3, O::Rot180}}}};
    static const CubeLayoutDesc hstrip{6, 1, {{{0, 0, O::Same}, {1, 0, O::Same}, {2, 0, O::Same}, {3, 0, O::Same}, {4, 0, O::Same}, {5, 0, O::Same}}}};
    static const CubeLayoutDesc vstrip{1, 6, {{{0, 0, O::Same}, {0, 1, O::Same}, {0, 2, O::Same}, {0, 3, O::Same}, {0, 4, O::Same}, {0, 5, O::Same}}}};
    static const CubeLayoutDesc exr{1, 6, {{{0, 0, O::FlipX}, {0, 1, O::FlipX}, {0, 2, O::FlipY}, {0, 3, O::FlipY}, {0, 4, O::FlipX}, {0, 5, O::FlipX}}}};
    // ffmpeg's v360 `eac` (libavfilter/vf_v360.c, xyz_to_eac: pixel_pad = 2, the faces'
    // texels at (u_face + u) (1 - 2 u_pad) / 3 + u_pad across and v (1/2 - 2 v_pad) + v_pad +
    // v_face / 2 down), learnt with a direction map (tests/cli/test_peers.cpp): top row
    // +X +Z -X mirrored left-right, bottom row -Y and +Y transposed, -Z anti-transposed.
    static const CubeLayoutDesc eac3x2{3, 2, {{{0, 0, O::FlipX}, {2, 0, O::FlipX}, {2, 1, O::Transpose}, {0, 1, O::Transpose}, {1, 0, O::FlipX}, {1, 1, O::AntiTranspose}}}, 2, 2};
    switch (l) {
        case Layout::HCross: return &hcross;
        case Layout::VCross: return &vcross;
        case Layout::HStrip: return &hstrip;
        case Layout::VStrip: return &vstrip;
        case Layout::ExrCube: return &exr;
        case Layout::Eac3x2: return &eac3x2;
        default: return nullptr;
    }
}

// Stored texel (x, y) of a cell holds GL face texel source(x, y).
inline void sourceTexel(Orient o, int n, int x, int y, int& sx, int& sy) {
    switch (o) {
        case Orient::Same: sx = x; sy = y; break;
        case Orient::FlipX: sx = n - 1 - x; sy = y; break;
        case Orient::FlipY: sx = x; sy = n - 1 - y; break;
        case Orient::Rot180: sx = n - 1 - x; sy = n - 1 - y; break;
        case Orient::Transpose: sx = y; sy = x; break;
        case Orient::AntiTranspose: sx = n - 1 - y; sy = n - 1 - x; break;
    }
}

// Copies a face into a cell (pack) or a cell into a face (unpack). Every orientation here is
// an involution, so the same index map serves both directions.
void moveFace(ConstImageView from, ImageView to, Orient o) {
    const int n = from.width, c = from.channels;
    if (o == Orient::Same) {
        copyPixels(from, to);
        return;
    }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            int sx = x, sy = y;
            sourceTexel(o, n, x, y, sx, sy);
            std::memcpy(to.at(x, y), from.at(sx, sy), sizeof(float) * std::size_t(c));
        }
}

std::string shapeString(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string layoutMismatch(Format f, Layout l, int w, int h, const std::string& expected) {
    return "a " + shapeString(w, h) + " image cannot hold a " + std::string(toString(f)) + " map in layout " +
           std::string(toString(l)) + ": expected " + expected;
}

// The face size N at which an image of width x height holds a map of `format` in the
// single-image layout `l`, if it does.
std::optional<int> layoutFaceSize(Format format, Layout l, int width, int height) {
    const std::int64_t w = width, h = height;
    if (l == Layout::Single) {
        const bool fits = visit(format, [&](auto m) {
            using M = decltype(m);
            return M::validSize(width) && M::dims(width).height == height;
        });
        return fits ? std::optional<int>(width) : std::nullopt;
    }
    if (l == Layout::SideBySide) return w == 2 * h ? std::optional<int>(height) : std::nullopt;
    const CubeLayoutDesc* d = cubeLayout(l);
    if (!d || w <= 2 * d->padX || (w - 2 * d->padX) % d->cellsX != 0) return std::nullopt;
    const std::int64_t n = (w - 2 * d->padX) / d->cellsX;
    return n > 0 && d->cellsY * (n + 2 * d->padY) == h ? std::optional<int>(int(n)) : std::nullopt;
}

// The shape of a single-image map, for messages: "2N x N (width twice the height)".
std::string singleShape(Format format) {
    return visit(format, [](auto m) -> std::string {
        if constexpr (requires { decltype(m)::singleShape; }) return decltype(m)::singleShape;
        else return "N x N";
    });
}

}  // namespace

Image packLayout(const EnvMap& map, Layout layout) {
    if (map.empty()) throw Error(Error::Kind::Usage, "packLayout: the map is empty");
    const Format f = map.format();
    if (layout == Layout::Auto || layout == Layout::Separate || !layoutValidFor(f, layout))
        throw Error(Error::Kind::Usage, "layout " + std::string(toString(layout)) + " cannot hold a " +
                                            std::string(toString(f)) + " map in one image");
    const int w = map.faceWidth(), h = map.faceHeight(), c = map.channels();
    if (layout == Layout::Single) {
        Image out(w, h, c);
        copyPixels(map.face(0), out.view());
        return out;
    }
    if (layout == Layout::SideBySide) {
        Image out(2 * w, h, c);
        copyPixels(map.face(0), out.view().sub(0, 0, w, h));
        copyPixels(map.face(1), out.view().sub(w, 0, w, h));
        return out;
    }
    if (layout == Layout::ExrCube && map.grid() != Grid::Node)
        throw Error(Error::Kind::Usage,
                    "layout exr is OpenEXR's cube, whose texel centres lie on the face edges (grid node); "
                    "this map has grid cell (convert it with grid node)");
    const CubeLayoutDesc* d = cubeLayout(layout);
    Image out(d->width(w), d->height(w), c);  // unused cells stay zero
    for (int i = 0; i < 6; ++i) {
        const Cell& cell = d->cells[std::size_t(i)];
        moveFace(map.face(i), out.view().sub(d->cellX(cell, w), d->cellY(cell, w), w, w), cell.orient);
    }
    if (d->padX > 0 || d->padY > 0) {
        // Padding repeats the nearest texel of its row of cells (the image's edge columns and
        // each row's top and bottom rows), as a clamp-to-edge read of it would.
        for (int row = 0; row < d->cellsY; ++row) {
            const int y0 = d->padY + row * (w + 2 * d->padY), y1 = y0 + w - 1;
            for (int y = y0; y <= y1; ++y)
                for (int p = 0; p < d->padX; ++p) {
                    std::memcpy(out.at(p, y), out.at(d->padX, y), sizeof(float) * std::size_t(c));
                    std::memcpy(out.at(out.width() - 1 - p, y), out.at(out.width() - 1 - d->padX, y), sizeof(float) * std::size_t(c));
                }
            for (int p = 1; p <= d->padY; ++p) {
                std::memcpy(out.at(0, y0 - p), out.at(0, y0), sizeof(float) * std::size_t(out.width()) * std::size_t(c));
                std::memcpy(out.at(0, y1 + p), out.at(0, y1), sizeof(float) * std::size_t(out.width()) * std::size_t(c));
            }
        }
    }
    return out;
}

EnvMap unpackLayout(ConstImageView image, Format format, Layout layout, Grid grid) {
    const int w = image.width, h = image.height;
    if (layout == Layout::Auto || layout == Layout::Separate || !layoutValidFor(format, layout))
        throw Error(Error::Kind::Usage, "layout " + std::string(toString(layout)) + " cannot hold a " +
                                            std::string(toString(format)) + " map in one image");
    if (w <= 0 || h <= 0 || image.channels < 1 || image.channels > 4)
        throw Error(Error::Kind::Input, "unpackLayout: empty image or unsupported channel count");
    if (layout == Layout::ExrCube) grid = Grid::Node;

    EnvMap map;
    switch (layout) {
        case Layout::Single: {
            // The face is the whole image: its size is the width, and the format's shape must fit.
            if (!layoutFaceSize(format, layout, w, h))
                throw Error(Error::Kind::Input, layoutMismatch(format, layout, w, h, singleShape(format)));
            map = EnvMap(format, w, image.channels, grid);
            copyPixels(image, map.face(0));
            break;
        }
        case Layout::SideBySide:
            if (w != 2 * h)
                throw Error(Error::Kind::Input, layoutMismatch(format, layout, w, h, "2N x N (front | back)"));
            map = EnvMap(format, h, image.channels, grid);
            copyPixels(image.sub(0, 0, h, h), map.face(0));
            copyPixels(image.sub(h, 0, h, h), map.face(1));
            break;
        default: {
            const CubeLayoutDesc* d = cubeLayout(layout);
            const std::optional<int> fn = layoutFaceSize(format, layout, w, h);
            if (!fn) {
                auto dim = [](int cells, int pad) {
                    return std::to_string(cells) + "N" + (pad ? " + " + std::to_string(pad) : std::string());
                };
                throw Error(Error::Kind::Input, layoutMismatch(format, layout, w, h,
                                                               dim(d->cellsX, 2 * d->padX) + " x " +
                                                                   dim(d->cellsY, 2 * d->cellsY * d->padY)));
            }
            const int n = *fn;
            map = EnvMap(format, n, image.channels, grid);
            for (int i = 0; i < 6; ++i) {
                const Cell& cell = d->cells[std::size_t(i)];
                moveFace(image.sub(d->cellX(cell, n), d->cellY(cell, n), n, n), map.face(i), cell.orient);
            }
        }
    }
    map.setLayout(layout);
    return map;
}

std::optional<DetectedLayout> detectLayout(int width, int height, std::optional<Format> format) {
    if (width <= 0 || height <= 0) return std::nullopt;
    // The first of the format's shape layouts whose shape this image has; without a format,
    // the first format (in registry order) that the shape alone identifies.
    std::optional<DetectedLayout> found;
    forEachFormat([&](auto m) {
        using M = decltype(m);
        if (found || (format ? *format != M::format : !M::detectedByShape)) return;
        for (Layout l : M::shapeLayouts)
            if (layoutFaceSize(M::format, l, width, height)) {
                found = DetectedLayout{M::format, l};
                return;
            }
    });
    return found;
}

std::string expectedShapes(std::optional<Format> format) {
    if (format) return visit(*format, [](auto m) { return std::string(decltype(m)::shapes); });
    std::string r, needsFrom;
    forEachFormat([&](auto m) {
        using M = decltype(m);
        if (M::detectedByShape) r += (r.empty() ? "" : "; ") + std::string(M::shapes);
        else needsFrom += "; " + std::string(M::shapes) + " (needs --from " + std::string(M::names[0]) + ")";
    });
    return r + needsFrom;
}

std::vector<std::string> separateFaceNames(Format format, FaceNaming naming) {
    std::vector<std::string> names = visit(format, [naming](auto m) {
        using M = decltype(m);
        if constexpr (requires { M::faceNamings; }) {
            const auto& row = M::faceNamings[std::size_t(naming)];
            return std::vector<std::string>(row.begin(), row.end());
        } else {
            return std::vector<std::string>(M::faceNames.begin(), M::faceNames.end());
        }
    });
    if (names.empty())
        throw Error(Error::Kind::Usage, "a " + std::string(toString(format)) +
                                            " map is one image: it has no separate faces");
    return names;
}

}  // namespace envmap

namespace envmap::detail {

bool rowsInOneFace(Format format, Layout layout) {
    if (!layoutValidFor(format, layout)) return false;
    if (layout == Layout::Single) return true;
    const CubeLayoutDesc* d = cubeLayout(layout);
    return d && d->cellsX == 1;
}

const float* packedRow(const EnvMap& map, Layout layout, int y, std::ptrdiff_t& step) {
    const int n = map.faceWidth(), c = map.channels();
    step = c;
    if (layout == Layout::Single) return map.face(0).row(y);
    const CubeLayoutDesc* d = cubeLayout(layout);
    const int cy = y / n, fy = y % n;
    for (int i = 0; i < 6; ++i) {
        const Cell& cell = d->cells[std::size_t(i)];
        if (cell.cy != cy) continue;
        int sx = 0, sy = 0;
        sourceTexel(cell.orient, n, 0, fy, sx, sy);  // where the stored row's first texel comes from
        int ex = 0, ey = 0;
        sourceTexel(cell.orient, n, n - 1, fy, ex, ey);
        step = ex >= sx ? c : -c;
        return map.face(i).at(sx, sy);
    }
    return nullptr;  // an unused cell: packLayout's layouts with one column have none
}

}  // namespace envmap::detail

