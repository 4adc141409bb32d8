#include "envmap/envmap.h"

#include "envmap/error.h"

#include <algorithm>
#include <array>
#include <string>

namespace envmap {

std::string_view toString(Grid g) { return modeName(g); }
std::optional<Grid> parseGrid(std::string_view s) { return parseMode<Grid>(s); }
std::string_view toString(Format f) { return modeName(f); }
std::optional<Format> parseFormat(std::string_view s) { return parseMode<Format>(s); }
std::string_view toString(Layout l) { return modeName(l); }
std::optional<Layout> parseLayout(std::string_view s) { return parseMode<Layout>(s); }

FaceDims faceDims(Format f, int size) {
    if (size <= 0)
        throw Error(Error::Kind::Usage, "size " + std::to_string(size) + " is not positive");
    return visit(f, [&](auto m) {
        using M = decltype(m);
        if (!M::validSize(size))
            throw Error(Error::Kind::Usage, std::string(M::names[0]) + " size " + std::to_string(size) + " " + M::sizeRule);
        return M::dims(size);
    });
}

bool layoutValidFor(Format f, Layout l) {
    if (l == Layout::Auto) return true;
    return visit(f, [&](auto m) {
        using M = decltype(m);
        return std::find(M::shapeLayouts.begin(), M::shapeLayouts.end(), l) != M::shapeLayouts.end() ||
               std::find(M::otherLayouts.begin(), M::otherLayouts.end(), l) != M::otherLayouts.end();
    });
}

Layout defaultLayout(Format f, std::string_view extension) {
    const bool exr = detail::modeNameEquals(extension, ".exr");
    return visit(f, [&](auto m) { return decltype(m)::defaultLayout(exr); });
}

void checkMapSize(Format format, int size, int channels) {
    const FaceDims d = faceDims(format, size);
    const std::int64_t faces = envmap::faceCount(format);
    if (std::int64_t(d.height) * faces > std::int64_t(1) << 30)
        throw Error(Error::Kind::Usage, "size " + std::to_string(size) + " is too large for a " +
                                            std::string(toString(format)) + " map");
    checkImageSize(d.width, std::int64_t(d.height) * faces, channels, "environment map");
}

EnvMap::EnvMap(Format format, int size, int channels, Grid grid) : format_(format), grid_(grid), size_(size) {
    checkMapSize(format, size, channels);
    const FaceDims d = faceDims(format, size);
    storage_ = Image(d.width, d.height * envmap::faceCount(format), channels);
}

bool EnvMap::texelInDomain(int, int x, int y) const {
    if (!isDisk(format_)) return true;
    const double u = gridCentre<double>(grid_, x, faceWidth());
    const double v = gridCentre<double>(grid_, y, faceHeight());
    return uvInDomain(format_, u, v);
}

FaceUV<double> directionToFace(Format f, const Vec3d& d) {
    return visit(f, [&](auto m) { return decltype(m)::toFace(d); });
}

Vec3d faceToDirection(Format f, int face, double u, double v) {
    return visit(f, [&](auto m) { return decltype(m)::toDirection(face, u, v); });
}

bool uvInDomain(Format f, double u, double v) {
    return visit(f, [&](auto m) { return decltype(m)::inDomain(u, v); });
}

namespace cube {
std::string_view faceName(int face) {
    return (face >= 0 && face < kFaces) ? Mapping::faceNames[std::size_t(face)] : "?";
}
}  // namespace cube

}  // namespace envmap
