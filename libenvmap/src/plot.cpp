// Plots for reports (envmap/plot.h), drawn with OpenImageIO's ImageBufAlgo (through the
// OpenImageIO module, src/oiio/api.h) in sRGB display values and converted to linear light at
// the end.
#include "envmap/plot.h"

#include "envmap/error.h"
#include "oiio/api.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace envmap::plot {

namespace {

// An RGB float picture being drawn.
struct ImageBuf {
    int width = 0, height = 0;
    std::vector<float> px;
};

enum class TextAlignX { Left, Right, Center };
enum class TextAlignY { Baseline, Top, Bottom, Center };

const oiio::Api& drawing() { return oiio::module("drawing a plot"); }

const Rgb kBackground{1, 1, 1}, kInk{0.1f, 0.1f, 0.1f}, kGrid{0.85f, 0.85f, 0.85f}, kNoData{0.22f, 0.22f, 0.22f};

// viridis (matplotlib, CC0), sampled at 9 points, sRGB
constexpr float kViridis[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                                  {39, 173, 129}, {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};

Rgb viridis(double t) {
    if (!(t >= 0)) t = 0;
    if (t > 1) t = 1;
    const double p = t * 8;
    const int i = std::min(7, int(p));
    const double f = p - i;
    Rgb c;
    for (int k = 0; k < 3; ++k) c[k] = float(((1 - f) * kViridis[i][k] + f * kViridis[i + 1][k]) / 255.0);
    return c;
}

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

Image toLinearImage(const ImageBuf& buf) {
    Image out(buf.width, buf.height, 3);
    const std::vector<float>& px = buf.px;
    for (std::size_t i = 0; i < px.size(); ++i) out.pixels()[i] = srgbToLinear(std::clamp(px[i], 0.0f, 1.0f));
    return out;
}

ImageBuf canvas(int w, int h) {
    ImageBuf buf{w, h, std::vector<float>(std::size_t(w) * std::size_t(h) * 3)};
    for (std::size_t i = 0; i < buf.px.size(); ++i) buf.px[i] = kBackground[i % 3];
    return buf;
}

void text(ImageBuf& buf, int x, int y, const std::string& s, int size, const Rgb& c,
          TextAlignX ax = TextAlignX::Left, TextAlignY ay = TextAlignY::Baseline) {
    const std::string font = fontPath();
    if (font.empty() || s.empty()) return;
    // Align here and keep the text inside the image (OpenImageIO 2.4 asserts on text that
    // leaves it). text_size is relative to the left end of the baseline.
    const oiio::TextBox r = drawing().textSize(s, size, font);
    if (!r.defined) return;
    int bx = x, by = y;
    if (ax == TextAlignX::Right) bx = x - r.xend;
    else if (ax == TextAlignX::Center) bx = x - (r.xbegin + r.xend) / 2;
    if (ay == TextAlignY::Center) by = y - (r.ybegin + r.yend) / 2;
    else if (ay == TextAlignY::Top) by = y - r.ybegin;
    else if (ay == TextAlignY::Bottom) by = y - r.yend;
    const int W = buf.width, H = buf.height;
    bx = std::clamp(bx, -r.xbegin + 1, std::max(-r.xbegin + 1, W - 1 - r.xend));
    by = std::clamp(by, -r.ybegin + 1, std::max(-r.ybegin + 1, H - 1 - r.yend));
    if (bx + r.xbegin < 0 || bx + r.xend >= W || by + r.ybegin < 0 || by + r.yend >= H) return;  // does not fit
    drawing().renderText(buf.px.data(), W, H, bx, by, s, size, font, c.data());  // a failure only loses the label
}

void box(ImageBuf& buf, int x0, int y0, int x1, int y1, const Rgb& c, bool fill) {
    drawing().renderBox(buf.px.data(), buf.width, buf.height, x0, y0, x1, y1, c.data(), fill);
}

void line(ImageBuf& buf, int x0, int y0, int x1, int y1, const Rgb& c) {
    drawing().renderLine(buf.px.data(), buf.width, buf.height, x0, y0, x1, y1, c.data());
}

std::string formatNumber(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

// Tick values: decades (or 1-2-5 within a decade) on a log axis, 1-2-5 steps on a linear one.
std::vector<double> ticks(double lo, double hi, bool logScale) {
    std::vector<double> t;
    if (!(hi > lo)) return {lo};
    if (logScale) {
        const int d0 = int(std::floor(std::log10(lo))), d1 = int(std::ceil(std::log10(hi)));
        const bool fine = d1 - d0 <= 2;
        for (int d = d0; d <= d1; ++d)
            for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
                const double v = m * std::pow(10.0, d);
                if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
            }
        if (t.size() < 2) t = {lo, hi};
        return t;
    }
    const double raw = (hi - lo) / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double v = std::ceil(lo / step) * step; v <= hi * (1 + 1e-12) + 1e-300; v += step) t.push_back(v);
    return t;
}

}  // namespace

std::string fontPath() {
    static const std::string path = [] {
        for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                              "/usr/share/fonts/TTF/DejaVuSans.ttf",
                              "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
                              "/usr/share/fonts/truetype/freefont/FreeSans.ttf"}) {
            std::error_code ec;
            if (std::filesystem::is_regular_file(p, ec)) return std::string(p);
        }
        return std::string();
    }();
    return path;
}

Rgb seriesColour(int i) {
    // Matplotlib's "tab10" palette.
    static const Rgb c[] = {{0.12f, 0.47f, 0.71f}, {1.0f, 0.5f, 0.05f},  {0.17f, 0.63f, 0.17f}, {0.84f, 0.15f, 0.16f},
                            {0.58f, 0.4f, 0.74f},  {0.55f, 0.34f, 0.29f}, {0.89f, 0.47f, 0.76f}, {0.5f, 0.5f, 0.5f},
                            {0.74f, 0.74f, 0.13f}, {0.09f, 0.75f, 0.81f}};
    return c[((i % 10) + 10) % 10];
}

Image falseColour(ConstImageView values, ConstImageView valid, const ColourBarOptions& o) {
    if (values.width <= 0 || values.height <= 0)
        throw Error(Error::Kind::Internal, "falseColour: empty image");
    const bool haveMask = valid.data != nullptr;
    if (haveMask && (valid.width != values.width || valid.height != values.height))
        throw Error(Error::Kind::Internal, "falseColour: mask size differs from the image");
    const int w = values.width, h = values.height, longest = std::max(w, h);
    const int up = longest < o.minSize ? (o.minSize + longest - 1) / longest : 1;
    const int down = longest > o.maxSize ? (longest + o.maxSize - 1) / o.maxSize : 1;
    const int pw = (w * up + down - 1) / down, ph = (h * up + down - 1) / down;

    const bool logScale = o.logScale && o.lo > 0 && o.hi > o.lo;
    auto norm = [&](double v) {
        if (std::isinf(v) && v > 0) return 1.0;
        if (logScale) return std::log(std::max(v, o.lo) / o.lo) / std::log(o.hi / o.lo);
        return o.hi > o.lo ? (v - o.lo) / (o.hi - o.lo) : 0.5;
    };

    const int margin = 16, titleH = 34, barW = 28, labelW = 120;
    const int W = margin + pw + margin + barW + labelW, H = titleH + ph + margin + 8;
    ImageBuf buf = canvas(W, std::max(H, 260));
    const int ox = margin, oy = titleH;
    std::vector<float> row(std::size_t(pw) * 3);
    for (int py = 0; py < ph; ++py) {
        for (int px = 0; px < pw; ++px) {
            // source block of this output pixel
            const int x0 = px * down / up, y0 = py * down / up;
            const int x1 = std::min(w, std::max(x0 + 1, (px + 1) * down / up)), y1 = std::min(h, std::max(y0 + 1, (py + 1) * down / up));
            double sum = 0;
            int n = 0;
            bool inf = false;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    if (haveMask && !(valid.at(x, y)[0] > 0)) continue;
                    const float v = values.at(x, y)[0];
                    if (std::isnan(v)) continue;
                    if (std::isinf(v)) inf = true;
                    else sum += v;
                    ++n;
                }
            const Rgb c = n == 0 ? kNoData : viridis(inf ? 1.0 : norm(sum / n));
            for (int k = 0; k < 3; ++k) row[std::size_t(px) * 3 + k] = c[k];
        }
        std::copy(row.begin(), row.end(), buf.px.begin() + (std::ptrdiff_t(oy + py) * buf.width + ox) * 3);
    }
    text(buf, margin, 24, o.title + (o.units.empty() ? "" : " [" + o.units + "]"), 18, kInk);

    // colour bar
    const int bx = ox + pw + margin, by0 = oy, by1 = oy + std::max(ph, 220) - 1;
    for (int y = by0; y <= by1; ++y) {
        const Rgb c = viridis(1.0 - double(y - by0) / double(by1 - by0));
        line(buf, bx, y, bx + barW - 1, y, c);
    }
    box(buf, bx, by0, bx + barW - 1, by1, kInk, false);
    for (double t : ticks(o.lo, o.hi, logScale)) {
        const double f = norm(t);
        if (!(f >= -1e-9 && f <= 1 + 1e-9)) continue;
        const int y = by1 - int(std::lround(f * (by1 - by0)));
        line(buf, bx + barW, y, bx + barW + 5, y, kInk);
        text(buf, bx + barW + 8, y, formatNumber(t), 13, kInk, TextAlignX::Left, TextAlignY::Center);
    }
    if (!o.units.empty()) text(buf, bx, by1 + 18, o.units, 13, kInk);
    return toLinearImage(buf);
}

Image linePlot(const std::vector<Panel>& panels, int panelWidth, int panelHeight, const std::string& caption) {
    if (panels.empty()) throw Error(Error::Kind::Internal, "linePlot: no panels");
    const int captionH = caption.empty() ? 0 : 30;
    ImageBuf buf = canvas(panelWidth * int(panels.size()), panelHeight + captionH);
    if (!caption.empty()) text(buf, 14, 22, caption, 17, kInk);
    for (std::size_t p = 0; p < panels.size(); ++p) {
        const Panel& pan = panels[p];
        const int px0 = int(p) * panelWidth + 70, px1 = int(p + 1) * panelWidth - 20 - pan.legendWidth;
        const int py0 = captionH + 40, py1 = captionH + panelHeight - 55;
        double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, yhi = 0;
        for (const Series& s : pan.series)
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                if (pan.logX && !(s.x[i] > 0)) continue;
                xlo = std::min(xlo, s.x[i]);
                xhi = std::max(xhi, s.x[i]);
                yhi = std::max(yhi, s.y[i]);
            }
        if (!(xhi > xlo)) {
            xlo = pan.logX ? 1 : 0;
            xhi = pan.logX ? 10 : 1;
        }
        if (!(yhi > 0)) yhi = 1;
        yhi *= 1.08;
        auto X = [&](double x) {
            const double t = pan.logX ? std::log(x / xlo) / std::log(xhi / xlo) : (x - xlo) / (xhi - xlo);
            return px0 + int(std::lround(t * (px1 - px0)));
        };
        auto Y = [&](double y) { return py1 - int(std::lround(y / yhi * (py1 - py0))); };
        for (double t : ticks(xlo, xhi, pan.logX)) {
            line(buf, X(t), py0, X(t), py1, kGrid);
            text(buf, X(t), py1 + 18, formatNumber(t), 12, kInk, TextAlignX::Center);
        }
        for (double t : ticks(0, yhi, false)) {
            line(buf, px0, Y(t), px1, Y(t), kGrid);
            text(buf, px0 - 6, Y(t), formatNumber(t), 12, kInk, TextAlignX::Right, TextAlignY::Center);
        }
        box(buf, px0, py0, px1, py1, kInk, false);
        text(buf, (px0 + px1) / 2, py0 - 12, pan.title, 15, kInk, TextAlignX::Center);
        text(buf, (px0 + px1) / 2, py1 + 40, pan.xLabel, 13, kInk, TextAlignX::Center);
        text(buf, int(p) * panelWidth + 8, py0 - 30, pan.yLabel, 12, kInk);
        int ly = py0 + 18;
        for (const Series& s : pan.series) {
            int lastX = -1, lastY = -1;
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                if (pan.logX && !(s.x[i] > 0)) continue;
                const int x = X(s.x[i]), y = Y(s.y[i]);
                if (s.markers) {  // a square per point, no connecting line
                    box(buf, x - 3, y - 3, x + 3, y + 3, s.colour, !s.hollow);
                    if (s.hollow) box(buf, x - 2, y - 2, x + 2, y + 2, s.colour, false);
                    continue;
                }
                if (lastX >= 0) {
                    line(buf, lastX, lastY, x, y, s.colour);
                    line(buf, lastX, lastY - 1, x, y - 1, s.colour);  // 2 px wide
                }
                lastX = x;
                lastY = y;
            }
            const int lx = pan.legendWidth > 0 ? px1 + 12 : px1 - 170;
            box(buf, lx, ly - 9, lx + 20, ly - 1, s.colour, !(s.markers && s.hollow));
            text(buf, lx + 26, ly, s.label, 13, kInk);
            ly += 18;
        }
    }
    return toLinearImage(buf);
}

}  // namespace envmap::plot
