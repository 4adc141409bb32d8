#include "envmap/envmap.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

namespace envmap {

namespace {

std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
    r.erase(std::remove_if(r.begin(), r.end(), [](char c) { return c == '-' || c == '_'; }), r.end());
    return r;
}

template <class E, std::size_t N>
std::optional<E> lookup(std::string_view s, const std::array<std::pair<const char*, E>, N>& table) {
    const std::string k = lower(s);
    for (const auto& [name, value] : table)
        if (k == name) return value;
    return std::nullopt;
}

}  // namespace

std::string_view toString(Grid g) { return g == Grid::Cell ? "cell" : "node"; }
std::optional<Grid> parseGrid(std::string_view s) {
    static constexpr std::array<std::pair<const char*, Grid>, 4> t{
        {{"cell", Grid::Cell}, {"gl", Grid::Cell}, {"node", Grid::Node}, {"exr", Grid::Node}}};
    return lookup(s, t);
}

std::string_view toString(Format f) {
    switch (f) {
        case Format::Cube: return "cube";
        case Format::LatLong: return "latlong";
        case Format::Sphere: return "sphere";
        case Format::Paraboloid: return "paraboloid";
    }
    return "?";
}

std::optional<Format> parseFormat(std::string_view s) {
    static constexpr std::array<std::pair<const char*, Format>, 9> t{{{"cube", Format::Cube},
                                                                      {"cubemap", Format::Cube},
                                                                      {"latlong", Format::LatLong},
                                                                      {"equirect", Format::LatLong},
                                                                      {"equirectangular", Format::LatLong},
                                                                      {"sphere", Format::Sphere},
                                                                      {"mirrorball", Format::Sphere},
                                                                      {"paraboloid", Format::Paraboloid},
                                                                      {"dualparaboloid", Format::Paraboloid}}};
    return lookup(s, t);
}

std::string_view toString(Layout l) {
    switch (l) {
        case Layout::Auto: return "auto";
        case Layout::Single: return "single";
        case Layout::SideBySide: return "sidebyside";
        case Layout::Separate: return "separate";
        case Layout::HCross: return "hcross";
        case Layout::VCross: return "vcross";
        case Layout::HStrip: return "hstrip";
        case Layout::VStrip: return "vstrip";
        case Layout::ExrCube: return "exr";
    }
    return "?";
}

std::optional<Layout> parseLayout(std::string_view s) {
    static constexpr std::array<std::pair<const char*, Layout>, 11> t{{{"auto", Layout::Auto},
                                                                       {"single", Layout::Single},
                                                                       {"sidebyside", Layout::SideBySide},
                                                                       {"separate", Layout::Separate},
                                                                       {"faces", Layout::Separate},
                                                                       {"hcross", Layout::HCross},
                                                                       {"vcross", Layout::VCross},
                                                                       {"hstrip", Layout::HStrip},
                                                                       {"vstrip", Layout::VStrip},
                                                                       {"exr", Layout::ExrCube},
                                                                       {"exrcube", Layout::ExrCube}}};
    return lookup(s, t);
}

std::string_view toString(Filter f) {
    switch (f) {
        case Filter::Nearest: return "nearest";
        case Filter::Bilinear: return "bilinear";
        case Filter::Bicubic: return "bicubic";
        case Filter::Area: return "area";
    }
    return "?";
}

std::optional<Filter> parseFilter(std::string_view s) {
    static constexpr std::array<std::pair<const char*, Filter>, 5> t{{{"nearest", Filter::Nearest},
                                                                      {"bilinear", Filter::Bilinear},
                                                                      {"linear", Filter::Bilinear},
                                                                      {"bicubic", Filter::Bicubic},
                                                                      {"area", Filter::Area}}};
    return lookup(s, t);
}

std::optional<NanPolicy> parseNanPolicy(std::string_view s) {
    static constexpr std::array<std::pair<const char*, NanPolicy>, 4> t{
        {{"repair", NanPolicy::Repair}, {"zero", NanPolicy::Repair}, {"keep", NanPolicy::Keep}, {"error", NanPolicy::Error}}};
    return lookup(s, t);
}

FaceDims faceDims(Format f, int size) {
    if (size <= 0)
        throw Error(Error::Kind::Usage, "size " + std::to_string(size) + " is not positive");
    if (f == Format::LatLong) {
        if (size < 2 || size % 2 != 0)
            throw Error(Error::Kind::Usage, "lat-long width " + std::to_string(size) +
                                                " must be even and at least 2 (the height is half the width)");
        return {size, size / 2};
    }
    return {size, size};
}

bool layoutValidFor(Format f, Layout l) {
    switch (l) {
        case Layout::Auto: return true;
        case Layout::Single: return f == Format::LatLong || f == Format::Sphere;
        case Layout::SideBySide: return f == Format::Paraboloid;
        case Layout::Separate: return f == Format::Cube || f == Format::Paraboloid;
        case Layout::HCross:
        case Layout::VCross:
        case Layout::HStrip:
        case Layout::VStrip:
        case Layout::ExrCube: return f == Format::Cube;
    }
    return false;
}

Layout defaultLayout(Format f, std::string_view extension) {
    std::string ext = lower(extension);
    switch (f) {
        case Format::Cube: return ext == ".exr" ? Layout::ExrCube : Layout::HCross;
        case Format::Paraboloid: return Layout::SideBySide;
        default: return Layout::Single;
    }
}

EnvMap::EnvMap(Format format, int size, int channels, Grid grid) : format_(format), grid_(grid), size_(size) {
    const FaceDims d = faceDims(format, size);
    const std::int64_t faces = envmap::faceCount(format);
    if (std::int64_t(d.height) * faces > std::int64_t(1) << 30)
        throw Error(Error::Kind::Usage, "size " + std::to_string(size) + " is too large for a " +
                                            std::string(toString(format)) + " map");
    checkImageSize(d.width, std::int64_t(d.height) * faces, channels, "environment map");
    storage_ = Image(d.width, d.height * int(faces), channels);
}

bool EnvMap::texelInDomain(int, int x, int y) const {
    if (format_ != Format::Sphere && format_ != Format::Paraboloid) return true;
    const double u = gridCentre<double>(grid_, x, faceWidth());
    const double v = gridCentre<double>(grid_, y, faceHeight());
    return uvInDomain(format_, u, v);
}

FaceUV<double> directionToFace(Format f, const Vec3d& d) {
    switch (f) {
        case Format::Cube: return cube::toFace(d);
        case Format::LatLong: return latlong::toFace(d);
        case Format::Sphere: return sphere::toFace(d);
        case Format::Paraboloid: return paraboloid::toFace(d);
    }
    return {};
}

Vec3d faceToDirection(Format f, int face, double u, double v) {
    switch (f) {
        case Format::Cube: return cube::toDirection(face, u, v);
        case Format::LatLong: return latlong::toDirection(u, v);
        case Format::Sphere: return sphere::toDirection(u, v);
        case Format::Paraboloid: return paraboloid::toDirection(face, u, v);
    }
    return {0, 0, 1};
}

bool uvInDomain(Format f, double u, double v) {
    switch (f) {
        case Format::Sphere: return sphere::inDomain(u, v);
        case Format::Paraboloid: return paraboloid::inDomain(u, v);
        default: return u >= 0 && u <= 1 && v >= 0 && v <= 1;
    }
}

namespace cube {
std::string_view faceName(int face) {
    static constexpr std::array<const char*, 6> names{"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    return (face >= 0 && face < 6) ? names[face] : "?";
}
}  // namespace cube

}  // namespace envmap
