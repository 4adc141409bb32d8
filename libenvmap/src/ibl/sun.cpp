// Sun extraction (ibl.h): the brightest small source of a map as a directional light, taken out
// of the map so that the map and the light together keep the map's integral.
#include "envmap/ibl.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/formats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace envmap {

namespace {

// Rec. ITU-R BT.709 luminance of linear RGB.
double luminance(const Vec3d& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

struct Texel {
    int face, x, y;
    Vec3d dir, rgb;
    double omega;
};

}  // namespace

Sun extractSun(EnvMap& map, const SunOptions& o) {
    if (map.empty()) throw Error(Error::Kind::Usage, "sun extraction: the map is empty");
    if (!(o.radius > 0 && o.radius <= 45)) throw Error(Error::Kind::Usage, "sun extraction: the radius must lie in (0, 45] degrees");
    if (!(o.threshold > 1 && std::isfinite(o.threshold)))
        throw Error(Error::Kind::Usage, "sun extraction: the threshold must be a finite number above 1");
    if (map.convention() != Convention::OpenGl) map = inConvention(map, Convention::OpenGl, o.threads);
    const int ch = map.channels();
    auto rgbAt = [&](int f, int x, int y) {
        const float* p = map.face(f).at(x, y);
        Vec3d v = ch <= 2 ? Vec3d(p[0]) : Vec3d(p[0], p[1], p[2]);
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(v[k])) v[k] = 0;
        return v;
    };
    // Every texel with a solid angle, in the map's order (the sums below do not depend on threads).
    std::vector<Texel> texels;
    texels.reserve(std::size_t(map.faceCount()) * std::size_t(map.faceWidth()) * std::size_t(map.faceHeight()));
    visit(map.format(), [&](auto m) {
        using M = decltype(m);
        const Grid g = map.grid();
        for (int f = 0; f < map.faceCount(); ++f)
            for (int y = 0; y < map.faceHeight(); ++y)
                for (int x = 0; x < map.faceWidth(); ++x) {
                    const double omega = M::texelSolidAngle(g, map.size(), x, y);
                    if (!(omega > 0)) continue;
                    const Vec3d d = glm::normalize(
                        M::toDirection(f, gridCentre<double>(g, x, map.faceWidth()), gridCentre<double>(g, y, map.faceHeight())));
                    texels.push_back({f, x, y, d, rgbAt(f, x, y), omega});
                }
    });
    Sun sun;
    if (texels.empty()) return sun;
    const Texel& peak = *std::max_element(texels.begin(), texels.end(),
                                          [](const Texel& a, const Texel& b) { return luminance(a.rgb) < luminance(b.rgb); });
    const double cosR = std::cos(o.radius * kPi<double> / 180.0), cos2R = std::cos(2.0 * o.radius * kPi<double> / 180.0);
    std::vector<double> ring;
    double total = 0;
    for (const Texel& t : texels) {
        total += luminance(t.rgb) * t.omega;
        const double c = glm::dot(t.dir, peak.dir);
        if (c < cosR && c >= cos2R) ring.push_back(luminance(t.rgb));
    }
    if (ring.empty()) return sun;  // a map too coarse to tell a sun from its sky
    std::nth_element(ring.begin(), ring.begin() + std::ptrdiff_t(ring.size() / 2), ring.end());
    const double skyLum = ring[ring.size() / 2];
    // The sky's colour: the ring's texels no brighter than twice its median.
    Vec3d skySum(0.0);
    double skyOmega = 0;
    for (const Texel& t : texels) {
        const double c = glm::dot(t.dir, peak.dir);
        if (c < cosR && c >= cos2R && luminance(t.rgb) <= 2.0 * skyLum) {
            skySum += t.rgb * t.omega;
            skyOmega += t.omega;
        }
    }
    const Vec3d sky = skyOmega > 0 ? skySum / skyOmega : Vec3d(skyLum);
    sun.sky = sky;
    const double peakLum = luminance(peak.rgb);
    sun.peakOverSky = skyLum > 0 ? peakLum / skyLum : (peakLum > 0 ? HUGE_VAL : 0.0);
    const double cut = o.threshold * std::max(skyLum, 0.0);
    if (!(peakLum > cut) || !(peakLum > 0)) return sun;
    Vec3d e(0.0), axis(0.0);
    for (const Texel& t : texels) {
        if (glm::dot(t.dir, peak.dir) < cosR || !(luminance(t.rgb) > cut)) continue;
        const Vec3d excess = t.rgb - sky;
        e += excess * t.omega;
        axis += std::max(0.0, luminance(excess)) * t.omega * t.dir;
        sun.solidAngle += t.omega;
        ++sun.texels;
        float* p = map.face(t.face).at(t.x, t.y);
        for (int k = 0; k < std::min(ch, 3); ++k) p[k] = float(ch <= 2 ? luminance(sky) : sky[k]);
    }
    sun.found = true;
    sun.irradiance = e;
    sun.direction = glm::length(axis) > 0 ? glm::normalize(axis) : peak.dir;
    sun.radiance = e / sun.solidAngle;
    sun.angularRadius = std::acos(std::clamp(1.0 - sun.solidAngle / (2.0 * kPi<double>), -1.0, 1.0));
    sun.share = total > 0 ? luminance(e) / total : 0.0;
    return sun;
}

}  // namespace envmap
