// measureSolidAngleAccuracy (solid_angle_accuracy.h): the library's texel solid angles
// against the binary128 reference, texel by texel.
#include "solid_angle_accuracy.h"

#include "solid_angle_reference.h"

#include <envmap/analyze.h>
#include <envmap/parallel.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace envmap {

SolidAngleAccuracy measureSolidAngleAccuracy(Format f, Grid g, int size, std::int64_t maxTexels, int threads) {
    using reference::Quad;
    const FaceDims dims = faceDims(f, size);
    const int w = dims.width, h = dims.height;
    SolidAngleAccuracy acc;
    acc.format = f;
    acc.grid = g;
    acc.size = size;
    std::vector<std::pair<int, int>> texels;
    acc.allTexels = std::int64_t(w) * h <= std::max<std::int64_t>(maxTexels, 1);
    if (acc.allTexels) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) texels.push_back({x, y});
    } else {
        const int k = std::max(2, int(std::sqrt(double(maxTexels))));
        auto pick = [](int i, int k2, int n) { return int((std::int64_t(i) * (n - 1)) / (k2 - 1)); };
        std::vector<int> xs, ys;
        for (int i = 0; i < k; ++i) {
            xs.push_back(pick(i, k, w));
            ys.push_back(pick(i, std::min(k, h), h));
        }
        xs.push_back(w / 2);
        ys.push_back(h / 2);
        std::sort(xs.begin(), xs.end());
        xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
        std::sort(ys.begin(), ys.end());
        ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
        for (int y : ys) {
            for (int x : xs) texels.push_back({x, y});
            for (int x = 0; x < w; ++x)  // the rim crossings of this row (none off the disk formats)
                if (texelCoverage(f, g, size, x, y) == DiskCoverage::Partial) texels.push_back({x, y});
        }
    }
    // A full texel of this size: references below 1e-25 of it are the reference's own rounding
    // around a texel that only touches the rim (exact value 0).
    const double faceTotal = 4 * kPi<double> / faceCount(f);  // every face of a map has the same share
    const double nominal = faceTotal / (double(w) * h);
    struct Result {
        double lib, errLib, errDouble, errFloat;
        bool partial;
    };
    std::vector<Result> res(texels.size());
    parallelFor(std::int64_t(texels.size()), threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t i = b; i < e; ++i) {
            const auto [x, y] = texels[i];
            const Quad ref = reference::texelSolidAngle<Quad>(f, g, size, x, y);
            const bool zero = !(ref > Quad(1e-25 * nominal)) && !(ref < Quad(-1e-25 * nominal));
            // relative error, in Quad so that it resolves fractions of an ulp
            auto rel = [&](double v) {
                if (zero) return v == 0 ? 0.0 : std::abs(v) / nominal;
                const Quad d = (Quad(v) - ref) / ref;
                return std::abs(double(d));
            };
            const double lib = texelSolidAngle(f, g, size, 0, x, y);
            res[i] = {lib, rel(lib), rel(reference::texelSolidAngle<double>(f, g, size, x, y)),
                      rel(double(reference::texelSolidAngle<float>(f, g, size, x, y))),
                      texelCoverage(f, g, size, x, y) == DiskCoverage::Partial};
        }
    });
    // The face total in binary128: a few thousand doubles add up exactly enough that the sum
    // rounds to the same double as an exact one.
    Quad sum = 0;
    for (std::size_t i = 0; i < res.size(); ++i) {
        const Result& r = res[i];
        sum += Quad(r.lib);
        if (r.errLib > acc.maxRelError) {
            acc.maxRelError = r.errLib;
            acc.worstX = texels[i].first;
            acc.worstY = texels[i].second;
        }
        if (r.partial) acc.maxRelErrorPartial = std::max(acc.maxRelErrorPartial, r.errLib);
        acc.maxRelErrorNaiveDouble = std::max(acc.maxRelErrorNaiveDouble, r.errDouble);
        acc.maxRelErrorNaiveFloat = std::max(acc.maxRelErrorNaiveFloat, r.errFloat);
        acc.partialChecked += r.partial ? 1 : 0;
    }
    acc.texelsChecked = std::int64_t(res.size());
    if (acc.allTexels) acc.faceTotalRelError = std::abs(double(sum) - faceTotal) / faceTotal;
    return acc;
}

}  // namespace envmap
