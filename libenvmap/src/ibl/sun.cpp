// Sun extraction (ibl.h): the brightest small source of a map as a directional light, taken out
// of the map so that the map and the light together keep the map's integral.
#include "envmap/ibl.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/formats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace envmap {

namespace {

// Rec. ITU-R BT.709 luminance of linear RGB.
double luminance(const Vec3d& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// Calls fn(face, x, y, direction, rgb, omega) for every texel with a solid angle, in the map's
// order (the sums over it do not depend on threads), RGB with non-finite values read as 0 and
// one or two channels as grey.
template <class Fn> void forEachTexel(const EnvMap& map, Fn&& fn) {
    const int ch = map.channels();
    visit(map.format(), [&](auto m) {
        using M = decltype(m);
        const Grid g = map.grid();
        for (int f = 0; f < map.faceCount(); ++f)
            for (int y = 0; y < map.faceHeight(); ++y)
                for (int x = 0; x < map.faceWidth(); ++x) {
                    const double omega = M::texelSolidAngle(g, map.size(), x, y);
                    if (!(omega > 0)) continue;
                    const float* p = map.face(f).at(x, y);
                    Vec3d v = ch <= 2 ? Vec3d(p[0]) : Vec3d(p[0], p[1], p[2]);
                    for (int k = 0; k < 3; ++k)
                        if (!std::isfinite(v[k])) v[k] = 0;
                    fn(f, x, y,
                       glm::normalize(M::toDirection(f, gridCentre<double>(g, x, map.faceWidth()),
                                                     gridCentre<double>(g, y, map.faceHeight()))),
                       v, omega);
                }
    });
}

// The sun of a map in libenvmap's frame, and the rule that tells its texels: within the cone
// cos >= cosR about `peak`, luminance above `cut`.
struct Found {
    Sun sun;
    Vec3d peak{0.0};
    double cosR = 1, cut = 0;
};

Found locate(const EnvMap& map, const SunOptions& o) {
    Found r;
    double peakLum = -HUGE_VAL, total = 0;
    forEachTexel(map, [&](int, int, int, const Vec3d& d, const Vec3d& rgb, double omega) {
        const double lum = luminance(rgb);
        total += lum * omega;
        if (lum > peakLum) peakLum = lum, r.peak = d;  // the first of equal peaks
    });
    if (peakLum == -HUGE_VAL) return r;
    r.cosR = std::cos(o.radius * kPi<double> / 180.0);
    const double cos2R = std::cos(2.0 * o.radius * kPi<double> / 180.0);
    auto inRing = [&](const Vec3d& d) {
        const double c = glm::dot(d, r.peak);
        return c < r.cosR && c >= cos2R;
    };
    std::vector<double> ring;
    forEachTexel(map, [&](int, int, int, const Vec3d& d, const Vec3d& rgb, double) {
        if (inRing(d)) ring.push_back(luminance(rgb));
    });
    if (ring.empty()) return r;  // a map too coarse to tell a sun from its sky
    std::nth_element(ring.begin(), ring.begin() + std::ptrdiff_t(ring.size() / 2), ring.end());
    const double skyLum = ring[ring.size() / 2];
    // The sky's colour: the ring's texels no brighter than twice its median.
    Vec3d skySum(0.0);
    double skyOmega = 0;
    forEachTexel(map, [&](int, int, int, const Vec3d& d, const Vec3d& rgb, double omega) {
        if (inRing(d) && luminance(rgb) <= 2.0 * skyLum) {
            skySum += rgb * omega;
            skyOmega += omega;
        }
    });
    Sun& sun = r.sun;
    sun.sky = skyOmega > 0 ? skySum / skyOmega : Vec3d(skyLum);
    sun.peakOverSky = skyLum > 0 ? peakLum / skyLum : (peakLum > 0 ? HUGE_VAL : 0.0);
    r.cut = o.threshold * std::max(skyLum, 0.0);
    if (!(peakLum > r.cut) || !(peakLum > 0)) return r;
    Vec3d e(0.0), axis(0.0);
    forEachTexel(map, [&](int, int, int, const Vec3d& d, const Vec3d& rgb, double omega) {
        if (glm::dot(d, r.peak) < r.cosR || !(luminance(rgb) > r.cut)) return;
        const Vec3d excess = rgb - sun.sky;
        e += excess * omega;
        axis += std::max(0.0, luminance(excess)) * omega * d;
        sun.solidAngle += omega;
        ++sun.texels;
    });
    sun.found = true;
    sun.irradiance = e;
    sun.direction = glm::length(axis) > 0 ? glm::normalize(axis) : r.peak;
    sun.radiance = e / sun.solidAngle;
    sun.angularRadius = std::acos(std::clamp(1.0 - sun.solidAngle / (2.0 * kPi<double>), -1.0, 1.0));
    sun.share = total > 0 ? luminance(e) / total : 0.0;
    return r;
}

}  // namespace

void checkSunOptions(const SunOptions& o) {
    if (!(o.radius > 0 && o.radius <= 45)) throw Error(Error::Kind::Usage, "sun extraction: the radius must lie in (0, 45] degrees");
    if (!(o.threshold > 1 && std::isfinite(o.threshold)))
        throw Error(Error::Kind::Usage, "sun extraction: the threshold must be a finite number above 1");
}

Sun findSun(const EnvMap& map, const SunOptions& o) {
    if (map.empty()) throw Error(Error::Kind::Usage, "sun extraction: the map is empty");
    checkSunOptions(o);
    if (map.convention() != Convention::OpenGl) return locate(inConvention(map, Convention::OpenGl, o.threads), o).sun;
    return locate(map, o).sun;
}

Sun extractSun(EnvMap& map, const SunOptions& o) {
    if (map.empty()) throw Error(Error::Kind::Usage, "sun extraction: the map is empty");
    checkSunOptions(o);
    if (map.convention() != Convention::OpenGl) map = inConvention(map, Convention::OpenGl, o.threads);
    const Found r = locate(map, o);
    if (!r.sun.found) return r.sun;
    // The sun's texels, told by the rule that found them on the values before this pass, get
    // the sky's colour.
    const int ch = map.channels();
    std::vector<std::array<int, 3>> taken;
    forEachTexel(map, [&](int f, int x, int y, const Vec3d& d, const Vec3d& rgb, double) {
        if (glm::dot(d, r.peak) >= r.cosR && luminance(rgb) > r.cut) taken.push_back({f, x, y});
    });
    for (const auto& [f, x, y] : taken) {
        float* p = map.face(f).at(x, y);
        for (int k = 0; k < std::min(ch, 3); ++k) p[k] = float(ch <= 2 ? luminance(r.sun.sky) : r.sun.sky[k]);
    }
    return r.sun;
}

}  // namespace envmap
