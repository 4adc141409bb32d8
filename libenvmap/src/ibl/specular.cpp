// The GGX-prefiltered specular chain (ibl.h), split-sum form (Karis 2013: n = v = r), two ways:
//
//   exact       level(n) = sum_i L_i w_i / sum_i w_i over the texels i of the source cube
//               within the cutoff cone about n, w_i = ∫_texel D(h) (n.l)+ dl: the lobe at the
//               texel centre times its exact solid angle, or, within 16 alpha of n where the
//               texel is wide against the lobe (2 / size > alpha / 2), a k x k grid of points
//               inside the texel weighted by the cube's solid-angle density and scaled to the
//               exact solid angle. Dividing by the kept weight keeps a constant map constant.
//   importance  filtered importance sampling (Křivánek and Colbert 2008): `samples` GGX half
//               vectors from the Hammersley points, each l = 2 (n.h) h - n weighted by n.l
//               (Karis 2013's estimator), read from the solid-angle mip pyramid of the source
//               at lod = 1/2 log2(Omega_s / Omega_p) + bias (1 by default), Omega_s = 1 / (N pdf(l)) with
//               pdf(l) = D(h) / 4 under n = v, Omega_p the solid angle of a level-0 texel at
//               the sample's direction: trilinear between two levels, bilinear (seamless,
//               EnvSampler) within each; levels under 8 x 8 faces are not read, and wide
//               lobes take more samples instead (ibl::lobeSampleCount).
#include "envmap/ibl.h"

#include "ibl/ibl_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"
#include "envmap/io.h"
#include "envmap/parallel.h"
#include "envmap/sampler.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <string>

namespace envmap {

namespace {

bool powerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

int log2Of(int n) {
    int l = 0;
    while ((1 << l) < n) ++l;
    return l;
}

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One texel's exact-sum weight (see the header comment). `k` sub-points per side.
double texelWeight(const ibl::SourceTexels& s, int f, int x, int y, std::size_t i, const Vec3d& n, double alpha, int k) {
    if (k <= 1) return ibl::lobeWeight(alpha, glm::dot(n, s.dir[i])) * s.omega[i];
    const int size = s.size;
    double w = 0, density = 0;
    for (int j = 0; j < k; ++j)
        for (int q = 0; q < k; ++q) {
            const double u = (x + (q + 0.5) / k) / size, v = (y + (j + 0.5) / k) / size;
            const double rho = cube::Mapping::solidAngleDensity(u, v);
            w += rho * ibl::lobeWeight(alpha, glm::dot(n, cube::toDirection(f, u, v)));
            density += rho;
        }
    return w / density * s.omega[i];
}

// What the exact sum reads for one level: the cutoff, the core cone and its sub-point count.
struct ExactLobe {
    double alpha, cosCut, cosCore;
    int k;
    std::vector<double> tileCos;
};

ExactLobe exactLobe(const ibl::SourceTexels& s, double alpha, double cutoffAngle) {
    ExactLobe e;
    e.alpha = alpha;
    e.k = std::clamp(int(std::ceil(2.0 * (2.0 / s.size) / alpha)), 1, 8);
    e.cosCore = std::cos(std::min(kPi<double>, 16.0 * alpha));
    e.cosCut = std::cos(cutoffAngle);
    e.tileCos.resize(s.tileRadius.size());
    for (std::size_t j = 0; j < e.tileCos.size(); ++j) e.tileCos[j] = std::cos(std::min(kPi<double>, cutoffAngle + s.tileRadius[j]));
    return e;
}

Vec3d exactAt(const ibl::SourceTexels& s, const ExactLobe& e, const Vec3d& n) {
    const int t = s.tilesPerSide, size = s.size;
    Vec3d acc(0.0);
    double wsum = 0;
    for (int f = 0; f < 6; ++f)
        for (int ty = 0; ty < t; ++ty)
            for (int tx = 0; tx < t; ++tx) {
                const std::size_t tk = std::size_t((f * t + ty) * t + tx);
                if (glm::dot(n, s.tileAxis[tk]) < e.tileCos[tk]) continue;
                for (int y = ty * s.tile; y < std::min(size, (ty + 1) * s.tile); ++y)
                    for (int x = tx * s.tile; x < std::min(size, (tx + 1) * s.tile); ++x) {
                        const std::size_t i = s.index(f, x, y);
                        const double c = glm::dot(n, s.dir[i]);
                        if (c <= e.cosCut || c <= 0) continue;
                        const double w = texelWeight(s, f, x, y, i, n, e.alpha, c > e.cosCore ? e.k : 1);
                        acc += s.rgb[i] * w;
                        wsum += w;
                    }
            }
    return wsum > 0 ? acc / wsum : Vec3d(0.0);
}

void exactLevel(const ibl::SourceTexels& s, EnvMap& out, double alpha, double cutoffAngle, int threads) {
    const ExactLobe e = exactLobe(s, alpha, cutoffAngle);
    ibl::forEachCubeTexel(out, threads, [&](int, int, int, const Vec3d& n, float* px) {
        const Vec3d r = exactAt(s, e, n);
        for (int c = 0; c < 3; ++c) px[c] = float(r[c]);
    });
}

// The sample set of one level (ibl::lobeSamples) and the coarsest pyramid level it reads.
struct SampleSet {
    std::vector<ibl::LobeSample> samples;
    double maxLod = 0;
};

SampleSet sampleSet(std::size_t pyramidLevels, int sourceSize, double alpha, int samples, double lodBias) {
    return {ibl::lobeSamples(alpha, samples, lodBias, sourceSize), ibl::coarsestLod(pyramidLevels, sourceSize)};
}

Vec3d importanceAt(const std::vector<std::unique_ptr<EnvSampler>>& pyramid, const SampleSet& set, const Vec3d& n) {
    // Each sample's level: its pattern's lod (lobeSamples) - 3/2 log2(max |d_i|) at its direction d.
    const ibl::Frame fr = ibl::frameAbout(n);
    Vec3d acc(0.0);
    double wsum = 0;
    float a[4], b[4];
    for (const ibl::LobeSample& smp : set.samples) {
        const Vec3d d = smp.l.x * fr.t + smp.l.y * fr.b + smp.l.z * fr.n;
        const double ma = std::max(std::abs(d.x), std::max(std::abs(d.y), std::abs(d.z)));
        const double lod = std::clamp(smp.lod - 1.5 * std::log2(ma), 0.0, set.maxLod);
        const int l0 = int(std::floor(lod));
        const double fr1 = lod - l0;
        pyramid[std::size_t(l0)]->sample(d, a);
        Vec3d v(a[0], a[1], a[2]);
        if (fr1 > 0 && l0 + 1 < int(pyramid.size())) {
            pyramid[std::size_t(l0 + 1)]->sample(d, b);
            v = v * (1.0 - fr1) + Vec3d(b[0], b[1], b[2]) * fr1;
        }
        acc += v * smp.weight;
        wsum += smp.weight;
    }
    return wsum > 0 ? acc / wsum : Vec3d(0.0);
}

void importanceLevel(const std::vector<std::unique_ptr<EnvSampler>>& pyramid, int sourceSize, EnvMap& out, double alpha,
                     int samples, double lodBias, int threads) {
    const SampleSet set = sampleSet(pyramid.size(), sourceSize, alpha, samples, lodBias);
    ibl::forEachCubeTexel(out, threads, [&](int, int, int, const Vec3d& n, float* px) {
        const Vec3d r = importanceAt(pyramid, set, n);
        for (int c = 0; c < 3; ++c) px[c] = float(r[c]);
    });
}

// Probe texels of a level (face, x, y), spread evenly through the level's texel order, for
// estimating the fast level's error against the exact sum.
struct Probe {
    Vec3d n;
    double omega;
    Vec3d exact;
};

std::vector<Probe> probesOf(const ibl::SourceTexels& texels, int size, double alpha, double cutoffAngle, int count,
                            int threads) {
    const std::int64_t total = 6 * std::int64_t(size) * size;
    const int m = int(std::min<std::int64_t>(count, total));
    std::vector<Probe> probes(static_cast<std::size_t>(m));
    const ExactLobe e = exactLobe(texels, alpha, cutoffAngle);
    parallelFor(m, threads, [&](std::int64_t begin, std::int64_t end, int) {
        for (std::int64_t i = begin; i < end; ++i) {
            // An odd stride through the texels (golden-ratio steps) so the probes cover
            // every face and position rather than one row.
            const std::int64_t idx = std::int64_t(std::floor(std::fmod((double(i) + 0.5) * 0.6180339887498949, 1.0) * double(total)));
            const int f = int(idx / (std::int64_t(size) * size)), rem = int(idx % (std::int64_t(size) * size));
            const int x = rem % size, y = rem / size;
            Probe& p = probes[std::size_t(i)];
            p.n = glm::normalize(cube::toDirection(f, (x + 0.5) / size, (y + 0.5) / size));
            p.omega = cube::texelSolidAngle(Grid::Cell, size, x, y);
            p.exact = exactAt(texels, e, p.n);
        }
    });
    return probes;
}

// The relative RMSE (relativeRmse's measure) of the fast level at the probes.
double probeError(const std::vector<Probe>& probes, const std::vector<std::unique_ptr<EnvSampler>>& pyramid,
                  const SampleSet& set, int threads) {
    std::vector<double> num(probes.size()), den(probes.size());
    parallelFor(std::int64_t(probes.size()), threads, [&](std::int64_t begin, std::int64_t end, int) {
        for (std::int64_t i = begin; i < end; ++i) {
            const Probe& p = probes[std::size_t(i)];
            const Vec3d d = importanceAt(pyramid, set, p.n) - p.exact;
            num[std::size_t(i)] = p.omega * glm::dot(d, d);
            den[std::size_t(i)] = p.omega * glm::dot(p.exact, p.exact);
        }
    });
    double a = 0, b = 0;
    for (std::size_t i = 0; i < probes.size(); ++i) a += num[i], b += den[i];
    return b > 0 ? std::sqrt(a / b) : 0.0;
}

}  // namespace

namespace ibl {

double coarsestLod(std::size_t levels, int sourceSize) {
    return double(std::max(0, std::min(int(levels) - 1, log2Of(sourceSize) - 3)));
}

// `samples`, or more where the lobe is wide, so that the median sample (u1 = 1/2:
// cos^2 theta_h = 1 / (1 + alpha^2), D = (1 + alpha^2)^2 / (4 pi alpha^2)) reads a level no
// coarser than the coarsest one read even at a cube corner (where a level-0 texel is
// 3^(-3/2) of one at a face centre: 1.19 levels); at most 65536.
int lobeSampleCount(double alpha, int samples, double lodBias, int sourceSize, double maxLod) {
    const double a2 = alpha * alpha, dMedian = (1 + a2) * (1 + a2) / (4 * kPi<double> * a2);
    const double omegaCentre = 4.0 / (double(sourceSize) * double(sourceSize));
    const double needed = 4.0 / (dMedian * omegaCentre) * std::pow(4.0, lodBias + 1.5 * std::log2(std::sqrt(3.0)) - maxLod);
    return int(std::clamp(std::ceil(needed), double(samples), double(std::max(samples, 65536))));
}

// Omega_p at the centre of a face is (2 / size)^2; at a unit direction d it is that times
// max(|d.x|, |d.y|, |d.z|)^3 (the gnomonic density, mapping/cube.h), so each sample's level is
// lod = 1/2 log2(Omega_s / Omega_p,centre) - 3/2 log2(max |d_i|) + bias, the first and last
// terms stored here. Levels with faces under 8 texels are not read (coarsestLod): their
// bilinear reconstruction of a small bright source, across edges and corners of 45-degree
// texels, neither keeps its energy nor its place (Filament's cmgen stops at 16:
// --ibl-min-lod-size).
std::vector<LobeSample> lobeSamples(double alpha, int samples, double lodBias, int sourceSize) {
    const double omegaCentre = 4.0 / (double(sourceSize) * double(sourceSize));
    std::vector<LobeSample> set;
    for (int i = 0; i < samples; ++i) {
        const Vec3d h = sampleGgxHalf(alpha, (i + 0.5) / samples, radicalInverse2(std::uint32_t(i)));
        const Vec3d l = 2.0 * h.z * h - Vec3d(0, 0, 1);
        if (l.z <= 0) continue;
        const double pdf = ggxD(alpha, h.z) / 4.0;
        const double omegaS = 1.0 / (samples * pdf);
        set.push_back({l, l.z, 0.5 * std::log2(omegaS / omegaCentre) + lodBias});
    }
    return set;
}

void fastLevelSamples(SpecularLevel& info, const SpecularOptions& o, const EnvMap& source, const std::vector<EnvMap>& pyramid,
                      std::vector<std::unique_ptr<EnvSampler>>& samplers, SourceTexels& texels) {
    const int sourceSize = source.faceWidth();
    if (samplers.empty())
        for (const EnvMap& m : pyramid) samplers.push_back(std::make_unique<EnvSampler>(m, Filter::Bilinear));
    const double maxLod = coarsestLod(samplers.size(), sourceSize);
    if (o.targetError <= 0) {
        info.samples = lobeSampleCount(info.alpha, o.samples, o.lodBias, sourceSize, maxLod);
        return;
    }
    if (texels.dir.empty()) texels = sourceTexels(source);
    const std::vector<Probe> probes =
        probesOf(texels, info.size, info.alpha, lobeCutoffAngle(info.alpha, o.cutoff), o.probes, o.threads);
    int n = lobeSampleCount(info.alpha, 32, o.lodBias, sourceSize, maxLod);
    double err = probeError(probes, samplers, sampleSet(samplers.size(), sourceSize, info.alpha, n, o.lodBias), o.threads);
    while (err > o.targetError && n < 65536) {
        const int next = std::min(65536, 2 * n);
        const double e2 =
            probeError(probes, samplers, sampleSet(samplers.size(), sourceSize, info.alpha, next, o.lodBias), o.threads);
        const bool stalled = e2 > 0.9 * err;
        n = next;
        err = e2;
        if (stalled) break;
    }
    info.samples = n;
    info.estimatedError = err;
    info.targetMet = err <= o.targetError;
}

}  // namespace ibl

std::vector<double> specularRoughness(const SpecularOptions& o) {
    if (!powerOfTwo(o.size))
        throw Error(Error::Kind::Usage, "specular: the face size must be a power of two, not " + std::to_string(o.size));
    if (o.sourceSize != 0 && !powerOfTwo(o.sourceSize))
        throw Error(Error::Kind::Usage, "specular: the source cube's face size must be a power of two, not " +
                                            std::to_string(o.sourceSize));
    const int most = log2Of(o.size) + 1;
    int levels = o.levels;
    if (levels == 0) levels = o.roughness.empty() ? std::max(1, most - 2) : int(o.roughness.size());
    if (levels < 1 || levels > most)
        throw Error(Error::Kind::Usage, "specular: " + std::to_string(levels) + " levels do not fit faces of " +
                                            std::to_string(o.size) + " (1 to " + std::to_string(most) + ")");
    if (o.method == PrefilterMethod::Importance && o.samples < 1)
        throw Error(Error::Kind::Usage, "specular: the sample count must be positive");
    if (!(o.cutoff >= 0 && o.cutoff < 1)) throw Error(Error::Kind::Usage, "specular: the cutoff must be in [0, 1)");
    if (!(o.targetError >= 0 && o.targetError < 1))
        throw Error(Error::Kind::Usage, "specular: the target error must be in (0, 1), or 0 for none");
    if (o.targetError > 0 && (o.probes < 8 || o.probes > 1 << 20))
        throw Error(Error::Kind::Usage, "specular: the probe count must be in [8, 1048576]");
    std::vector<double> r = o.roughness;
    if (r.empty()) {
        for (int l = 0; l < levels; ++l) r.push_back(levels == 1 ? 0.0 : double(l) / double(levels - 1));
    } else if (int(r.size()) != levels) {
        throw Error(Error::Kind::Usage, "specular: " + std::to_string(r.size()) + " roughness values for " +
                                            std::to_string(levels) + " levels");
    }
    for (double v : r)
        if (!(v >= 0 && v <= 1)) throw Error(Error::Kind::Usage, "specular: roughness values must be in [0, 1]");
    return r;
}

SpecularChain prefilterSpecular(const EnvMap& src, const SpecularOptions& o) {
    if (src.empty()) throw Error(Error::Kind::Usage, "specular: the source map is empty");
    const std::vector<double> roughness = specularRoughness(o);
    const int sourceSize = o.sourceSize ? o.sourceSize : o.size;
    const EnvMap source = ibl::rgbCube(src, sourceSize, o.threads);
    const bool exact = o.method == PrefilterMethod::Exact;
    ibl::SourceTexels texels;
    std::vector<EnvMap> pyramid;
    std::vector<std::unique_ptr<EnvSampler>> samplers;
    if (exact) {
        texels = ibl::sourceTexels(source);
    } else {
        pyramid = cubeMipPyramid(source);
        for (const EnvMap& m : pyramid) samplers.push_back(std::make_unique<EnvSampler>(m, Filter::Bilinear));
    }
    // Progress in proportion to each level's texels (a rough share of the work).
    double total = 0, done = 0;
    for (std::size_t l = 0; l < roughness.size(); ++l) total += std::ldexp(1.0, -2 * int(l));

    SpecularChain chain;
    for (std::size_t l = 0; l < roughness.size(); ++l) {
        const double t0 = now();
        const int size = o.size >> l;
        SpecularLevel info;
        info.roughness = roughness[l];
        info.alpha = ibl::alphaOf(roughness[l], o.squareRoughness);
        info.size = size;
        EnvMap level(Format::Cube, size, 3, Grid::Cell);
        if (info.alpha <= 0) {
            // The mirror: the source resampled (the source cube itself at its own size).
            level = size == sourceSize ? source : ibl::rgbCube(src, size, o.threads);
            info.cutoffAngle = 0;
        } else if (exact) {
            info.cutoffAngle = ibl::lobeCutoffAngle(info.alpha, o.cutoff);
            const double full = ibl::lobeEnergy(info.alpha, 0.5 * kPi<double>);
            info.droppedEnergy = std::max(0.0, 1.0 - ibl::lobeEnergy(info.alpha, info.cutoffAngle) / full);
            exactLevel(texels, level, info.alpha, info.cutoffAngle, o.threads);
        } else {
            ibl::fastLevelSamples(info, o, source, pyramid, samplers, texels);
            importanceLevel(samplers, sourceSize, level, info.alpha, info.samples, o.lodBias, o.threads);
        }
        info.seconds = now() - t0;
        chain.levels.push_back(std::move(level));
        chain.info.push_back(info);
        done += std::ldexp(1.0, -2 * int(l));
        if (o.progress && !o.progress(done / total)) throw Error(Error::Kind::Output, "cancelled");
    }
    return chain;
}

}  // namespace envmap
