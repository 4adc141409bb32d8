// The split-sum DFG table (ibl.h): for v = (sqrt(1 - mu^2), 0, mu) and n = +Z,
//   A = 1/N sum (1 - Fc) G_vis,  B = 1/N sum Fc G_vis,  G_vis = G2(v, l) (v.h) / ((n.h) (n.v)),
// over N half vectors h drawn from D(h) (n.h) (Hammersley points), l = 2 (v.h) h - v: the
// estimator of ∫ f(l) (n.l) dl with pdf(l) = D (n.h) / (4 v.h) (Karis 2013). G2 is Smith's
// height-correlated masking-shadowing for GGX, 1 / (1 + Lambda(v) + Lambda(l)) with
// Lambda = (sqrt(1 + alpha^2 tan^2) - 1) / 2 (Heitz 2014, eq. 72 and 99).
#include "envmap/ibl.h"

#include "ibl/ibl_internal.h"

#include "envmap/error.h"
#include "envmap/parallel.h"

#include <cmath>

namespace envmap {

namespace {

double smithLambda(double alpha, double cosTheta) {
    const double c2 = cosTheta * cosTheta;
    const double tan2 = std::max(0.0, 1.0 - c2) / std::max(c2, 1e-300);
    return 0.5 * (std::sqrt(1.0 + alpha * alpha * tan2) - 1.0);
}

}  // namespace

Image dfgTable(const DfgOptions& o) {
    if (o.size <= 0 || o.samples <= 0) throw Error(Error::Kind::Usage, "DFG table: size and samples must be positive");
    Image out(o.size, o.size, 3);
    const int n = o.size;
    parallelFor(n, o.threads, [&](std::int64_t begin, std::int64_t end, int) {
        for (std::int64_t j = begin; j < end; ++j) {
            const double r = (double(j) + 0.5) / n, alpha = std::max(ibl::alphaOf(r, o.squareRoughness), 1e-4);
            for (int i = 0; i < n; ++i) {
                const double mu = (i + 0.5) / n;
                const Vec3d v{std::sqrt(1.0 - mu * mu), 0.0, mu};
                double a = 0, b = 0;
                for (int k = 0; k < o.samples; ++k) {
                    const Vec3d h = ibl::sampleGgxHalf(alpha, (k + 0.5) / o.samples, ibl::radicalInverse2(std::uint32_t(k)));
                    const double vh = glm::dot(v, h);
                    const Vec3d l = 2.0 * vh * h - v;
                    if (l.z <= 0 || vh <= 0) continue;
                    const double g2 = 1.0 / (1.0 + smithLambda(alpha, mu) + smithLambda(alpha, l.z));
                    const double gvis = g2 * vh / (h.z * mu);
                    const double fc = std::pow(1.0 - vh, 5.0);
                    a += (1.0 - fc) * gvis;
                    b += fc * gvis;
                }
                float* p = out.at(i, int(j));
                p[0] = float(a / o.samples);
                p[1] = float(b / o.samples);
                p[2] = float((a + b) / o.samples);
            }
        }
    }, 1);
    return out;
}

Image sheenTable(const DfgOptions& o) {
    if (o.size <= 0 || o.samples <= 0) throw Error(Error::Kind::Usage, "sheen table: size and samples must be positive");
    Image out(o.size, o.size, 1);
    const int n = o.size;
    parallelFor(n, o.threads, [&](std::int64_t begin, std::int64_t end, int) {
        for (std::int64_t j = begin; j < end; ++j) {
            const double r = (double(j) + 0.5) / n, alpha = std::max(ibl::alphaOf(r, o.squareRoughness), 1e-4);
            const double exponent = 1.0 / (2.0 + 1.0 / alpha);  // sin theta_h = u^exponent
            for (int i = 0; i < n; ++i) {
                const double mu = (i + 0.5) / n;
                const Vec3d v{std::sqrt(1.0 - mu * mu), 0.0, mu};
                double e = 0;
                for (int k = 0; k < o.samples; ++k) {
                    // pdf(h) = D(h) (n.h): the CDF of sin theta_h is s^(2 + 1/alpha).
                    const double s = std::pow((k + 0.5) / o.samples, exponent);
                    const double c = std::sqrt(std::max(0.0, (1.0 - s) * (1.0 + s)));
                    const double phi = 2.0 * kPi<double> * ibl::radicalInverse2(std::uint32_t(k));
                    const Vec3d h{s * std::cos(phi), s * std::sin(phi), c};
                    const double vh = glm::dot(v, h);
                    const double nl = 2.0 * vh * c - mu;  // (2 (v.h) h - v).z
                    if (nl <= 0 || vh <= 0 || c <= 0) continue;
                    const double vis = 1.0 / (4.0 * (nl + mu - nl * mu));
                    e += 4.0 * vis * nl * vh / c;
                }
                out.at(i, int(j))[0] = float(e / o.samples);
            }
        }
    }, 1);
    return out;
}

}  // namespace envmap
