// envmap preview --compare: one sheet with the object lit through the four formats at one
// texel budget, each over its difference image against a CPU render of the source map.
//
//   | reference          | cube N       | lat-long W   | sphere S     | paraboloid P |
//   | (source, CPU)      | render       | render       | render       | render       |
//   | legend             | |difference| | |difference| | |difference| | |difference| |
//
// Renders are tone-mapped (exposure, curve); difference images show the mean over the RGB
// channels of |render - reference| x 2^exposure x diffScale on a black-red-yellow-white ramp.
#include "preview/preview_internal.h"

#include "envmap/analyze.h"
#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/plot.h"
#include "oiio/api.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace envmap {

namespace {

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// Display colour of the difference ramp at t in [0, 1], as linear values for an sRGB encode.
void ramp(float t, float* out) {
    t = std::clamp(t, 0.0f, 1.0f);
    const float r = std::min(1.0f, 3.0f * t), g = std::clamp(3.0f * t - 1.0f, 0.0f, 1.0f),
                b = std::clamp(3.0f * t - 2.0f, 0.0f, 1.0f);
    out[0] = srgbToLinear(r);
    out[1] = srgbToLinear(g);
    out[2] = srgbToLinear(b);
}

void blit(Image& dst, const Image& src, int x0, int y0) {
    for (int y = 0; y < src.height(); ++y)
        std::copy_n(src.at(0, y), std::size_t(src.width()) * 3, dst.at(x0, y0 + y));
}

void label(Image& buf, int x, int y, const std::string& s, int size, const std::string& font) {
    if (font.empty() || s.empty()) return;
    const oiio::Api& draw = oiio::module("labelling a preview sheet");
    const oiio::TextBox r = draw.textSize(s, size, font);
    if (!r.defined) return;
    const int W = buf.width(), H = buf.height();
    // OpenImageIO 2.4 asserts on text that leaves the image: draw only what fits.
    if (x + r.xbegin < 0 || x + r.xend >= W || y + r.ybegin < 0 || y + r.yend >= H) return;
    const float white[3] = {1.0f, 1.0f, 1.0f};
    draw.renderText(buf.data(), W, H, x, y, s, size, font, white);
}

std::string count(std::int64_t n) {
    char b[32];
    if (n >= 1000000) std::snprintf(b, sizeof b, "%.2fM", double(n) / 1e6);
    else if (n >= 1000) std::snprintf(b, sizeof b, "%.1fk", double(n) / 1e3);
    else std::snprintf(b, sizeof b, "%lld", (long long)n);
    return b;
}

// The source map converted to format f at `budget` texels (Area filter) and rendered, with
// its RMSE and largest error against the reference render.
CompareEntry renderVersion(const EnvMap& env, const CompareOptions& co, Format f, std::int64_t budget, const Image& ref,
                           Image& img) {
    CompareEntry e;
    e.format = f;
    e.size = sizeForBudget(f, budget);
    if (e.size <= 0)
        throw Error(Error::Kind::Usage, "preview --compare: a budget of " + std::to_string(budget) +
                                            " texels is too small for a " + std::string(toString(f)) + " map");
    e.texels = texelCount(f, e.size);
    ConvertOptions cv;
    cv.to = f;
    cv.size = e.size;
    cv.filter = Filter::Area;
    cv.threads = co.preview.threads;
    const EnvMap version = convert(env, cv);
    PreviewRenderer r(version, co.preview, co.device);
    img = r.render({}, &e.renderSeconds);
    double sum = 0, mx = 0;
    for (std::size_t i = 0; i < img.pixels().size(); ++i) {
        const double d = std::abs(double(img.pixels()[i]) - ref.pixels()[i]);
        sum += d * d;
        mx = std::max(mx, d);
    }
    e.rmse = std::sqrt(sum / double(img.pixels().size()));
    e.maxError = mx;
    return e;
}

// Where the cells of the sheet lie: five columns, a label strip above each of the two rows.
struct SheetLayout {
    int W, H;
    int pad = 4, strip = std::max(20, H / 12), font = std::max(10, strip * 11 / 20);
    int cols = 5, sheetW = cols * W + (cols + 1) * pad, sheetH = 2 * (H + strip) + 3 * pad;
    int row1 = pad + strip, row2 = 2 * pad + 2 * strip + H;
    int base1 = pad + strip * 3 / 4, base2 = row1 + H + pad + strip * 3 / 4;  // label baselines
    int cellX(int c) const { return pad + c * (W + pad); }
};

// The W x H difference ramp of |render - reference| (RGB mean) x scale.
Image differenceImage(const Image& render, const Image& ref, int W, int H, double scale) {
    Image diff(W, H, 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const float* a = render.at(x, y);
            const float* b = ref.at(x, y);
            const double d = (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 3.0;
            ramp(float(d * scale), diff.at(x, y));
        }
    return diff;
}

// The images of the sheet: tone-mapped reference and renders, the difference images below.
Image drawSheet(const SheetLayout& l, const Image& ref, const std::vector<Image>& renders, const CompareOptions& co) {
    Image sheet(l.sheetW, l.sheetH, 3, 0.02f);
    const double scale = std::exp2(co.exposure) * co.diffScale;
    Image shown = ref;
    toneMap(shown, co.exposure, co.tone);
    blit(sheet, shown, l.cellX(0), l.row1);
    for (std::size_t k = 0; k < renders.size(); ++k) {
        Image t = renders[k];
        toneMap(t, co.exposure, co.tone);
        blit(sheet, t, l.cellX(int(k) + 1), l.row1);
        blit(sheet, differenceImage(renders[k], ref, l.W, l.H, scale), l.cellX(int(k) + 1), l.row2);
    }
    return sheet;
}

// Labels, drawn through OpenImageIO on a wrapper of the sheet's pixels.
void drawLabels(Image& sheet, const SheetLayout& l, const EnvMap& env, const CompareOptions& co, const CompareResult& res) {
    Image& buf = sheet;  // drawn on the sheet's pixels through the OpenImageIO module
    label(buf, l.cellX(0) + 4, l.base1,
          "reference: " + formatLabel(env.format()) + " " + std::to_string(env.size()) + " (" + count(std::int64_t(env.texelCount())) +
              ")",
          l.font, res.font);
    char legend[96];
    std::snprintf(legend, sizeof legend, "below: |diff| x %.3g", co.diffScale);
    label(buf, l.cellX(0) + 4, l.base2, legend, l.font, res.font);
    for (std::size_t k = 0; k < res.entries.size(); ++k) {
        const CompareEntry& e = res.entries[k];
        label(buf, l.cellX(int(k) + 1) + 4, l.base1,
              formatLabel(e.format) + " " + std::to_string(e.size) + " (" + count(e.texels) + " texels)", l.font, res.font);
        char b[96];
        std::snprintf(b, sizeof b, "RMSE %.4f  max %.3f", e.rmse, e.maxError);
        label(buf, l.cellX(int(k) + 1) + 4, l.base2, b, l.font, res.font);
    }
}

}  // namespace

CompareResult previewCompare(const EnvMap& env, const CompareOptions& co) {
    using Clock = std::chrono::steady_clock;
    preview::validate(co.preview);
    if (!(co.diffScale > 0.0) || !std::isfinite(co.exposure))
        throw Error(Error::Kind::Usage, "preview --compare: the difference scale must be positive and the exposure finite");
    const std::int64_t budget = co.texelBudget > 0 ? co.texelBudget : texelCount(Format::Cube, 128);
    CompareResult res;
    res.font = plot::fontPath();

    const auto t0 = Clock::now();
    const Image ref = renderPreview(env, co.preview, PreviewDevice::Cpu);
    res.referenceSeconds = std::chrono::duration<double>(Clock::now() - t0).count();

    std::vector<Image> renders;
    for (Format f : kAllFormats) {
        Image img;
        res.entries.push_back(renderVersion(env, co, f, budget, ref, img));
        renders.push_back(std::move(img));
    }

    const SheetLayout layout{co.preview.width, co.preview.height};
    Image sheet = drawSheet(layout, ref, renders, co);
    drawLabels(sheet, layout, env, co, res);
    res.sheet = std::move(sheet);
    return res;
}

}  // namespace envmap
