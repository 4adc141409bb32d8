// The irradiance cube by exact convolution (ibl.h): E(n) / pi = (1 / pi) sum_i L_i ∫_texel i (n.l)+ dl
// over the texels of the source cube, the integral exact (n . the texel's cosine vector) for
// texels wholly above the horizon, by quadrature for those it crosses.
#include "envmap/ibl.h"

#include "ibl/ibl_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"

#include <cmath>
#include <string>

namespace envmap {

namespace {

bool powerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

// ∫_texel (n.l)+ dl for a texel that n's horizon crosses: 8 x 8 points weighted by the cube's
// solid-angle density, scaled to the exact solid angle (the integrand is below the texel's
// angular size there, so the rule's error is a small share of a small term).
double horizonTexel(const ibl::SourceTexels& s, int f, int x, int y, std::size_t i, const Vec3d& n) {
    constexpr int k = 8;
    double w = 0, density = 0;
    for (int j = 0; j < k; ++j)
        for (int q = 0; q < k; ++q) {
            const double u = (x + (q + 0.5) / k) / s.size, v = (y + (j + 0.5) / k) / s.size;
            const double rho = cube::Mapping::solidAngleDensity(u, v);
            w += rho * std::max(0.0, glm::dot(n, cube::toDirection(f, u, v)));
            density += rho;
        }
    return w / density * s.omega[i];
}

}  // namespace

EnvMap irradianceCube(const EnvMap& src, const IrradianceOptions& o) {
    if (src.empty()) throw Error(Error::Kind::Usage, "irradiance: the source map is empty");
    if (o.size <= 0) throw Error(Error::Kind::Usage, "irradiance: the face size must be positive");
    if (!powerOfTwo(o.sourceSize))
        throw Error(Error::Kind::Usage, "irradiance: the source cube's face size must be a power of two, not " +
                                            std::to_string(o.sourceSize));
    const EnvMap cube = ibl::rgbCube(src, o.sourceSize, o.threads);
    const ibl::SourceTexels s = ibl::sourceTexels(cube);
    if (o.progress && !o.progress(0.1)) throw Error(Error::Kind::Output, "cancelled");
    EnvMap out(Format::Cube, o.size, 3, Grid::Cell);
    const int t = s.tilesPerSide, n = s.size;
    ibl::forEachCubeTexel(out, o.threads, [&](int, int, int, const Vec3d& d, float* px) {
        Vec3d acc(0.0);
        for (int f = 0; f < 6; ++f)
            for (int ty = 0; ty < t; ++ty)
                for (int tx = 0; tx < t; ++tx) {
                    const std::size_t k = std::size_t((f * t + ty) * t + tx);
                    // Skip tiles wholly below the horizon: angle(axis, d) - radius >= pi / 2.
                    if (std::acos(std::clamp(glm::dot(d, s.tileAxis[k]), -1.0, 1.0)) - s.tileRadius[k] >= 0.5 * kPi<double>)
                        continue;
                    for (int y = ty * s.tile; y < std::min(n, (ty + 1) * s.tile); ++y)
                        for (int x = tx * s.tile; x < std::min(n, (tx + 1) * s.tile); ++x) {
                            const std::size_t i = s.index(f, x, y);
                            const double c = glm::dot(d, s.dir[i]);
                            if (c <= -s.sinRadius[i]) continue;
                            acc += s.rgb[i] * (c >= s.sinRadius[i] ? glm::dot(d, s.cosineVector[i]) : horizonTexel(s, f, x, y, i, d));
                        }
                }
        for (int k = 0; k < 3; ++k) px[k] = float(acc[k] / kPi<double>);
    });
    if (o.progress && !o.progress(1.0)) throw Error(Error::Kind::Output, "cancelled");
    return out;
}

double relativeRmse(const EnvMap& a, const EnvMap& ref) {
    if (a.format() != ref.format() || a.size() != ref.size() || a.grid() != ref.grid() ||
        a.channels() != ref.channels() || a.empty())
        throw Error(Error::Kind::Usage, "relative RMSE: the maps differ in format, size, grid or channels");
    double num = 0, den = 0;
    const int faces = a.faceCount(), w = a.faceWidth(), h = a.faceHeight(), ch = a.channels();
    visit(a.format(), [&](auto m) {
        using M = decltype(m);
        for (int f = 0; f < faces; ++f)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const double omega = M::texelSolidAngle(a.grid(), a.size(), x, y);
                    const float *p = a.face(f).at(x, y), *q = ref.face(f).at(x, y);
                    for (int k = 0; k < ch; ++k) {
                        const double e = double(p[k]) - double(q[k]);
                        num += omega * e * e;
                        den += omega * double(q[k]) * double(q[k]);
                    }
                }
    });
    return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

}  // namespace envmap
