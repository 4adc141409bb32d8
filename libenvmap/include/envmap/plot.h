// Small plots for reports: false-colour maps with a colour bar, and line plots of
// distributions. Rendered on the CPU (OpenImageIO's ImageBufAlgo in plot.cpp); the results are
// linear-light RGB images, so that writeImage's sRGB encoding of 8-bit files shows the
// intended colours. Text needs a TrueType font: fontPath() says which one is used (Debian
// package fonts-dejavu-core), or "" when none is found, in which case plots carry no text.
#pragma once

#include "envmap/export.h"
#include "envmap/image.h"

#include <array>
#include <string>
#include <vector>

namespace envmap::plot {

using Rgb = std::array<float, 3>;  // sRGB-encoded display colour in [0, 1]

// The TTF font used for labels, "" if none was found.
ENVMAP_API std::string fontPath();

struct ColourBarOptions {
    std::string title;     // e.g. "texel solid angle"
    std::string units;     // e.g. "sr" (shown on the bar)
    double lo = 0, hi = 1; // value range of the colour map (values outside are clamped)
    bool logScale = false;
    int minSize = 384;     // the picture is scaled by an integer factor to at least this
    int maxSize = 2048;    // ... and reduced by block means to at most this (longest side)
};

// `values` (channel 0) in false colour (viridis), with a colour bar, tick labels and units.
// Texels where `valid` (channel 0) is 0 are drawn dark grey; `valid` may be empty (all valid).
ENVMAP_API Image falseColour(ConstImageView values, ConstImageView valid, const ColourBarOptions& options);

struct Series {
    std::string label;
    std::vector<double> x, y;
    Rgb colour{0, 0, 0};
    bool markers = false;  // draw each point as a square instead of a polyline (scatter plots)
    bool hollow = false;   // with markers: outlined squares (a second family in the same colour)
};

struct Panel {
    std::string title, xLabel, yLabel;
    bool logX = true;
    std::vector<Series> series;
    int legendWidth = 0;  // > 0: the legend gets a column of this width right of the axes (else inside them)
};

// Panels side by side, each with axes, ticks, a legend and its series as polylines.
ENVMAP_API Image linePlot(const std::vector<Panel>& panels, int panelWidth = 640, int panelHeight = 440,
               const std::string& caption = "");

// Distinct colours for series.
ENVMAP_API Rgb seriesColour(int i);

}  // namespace envmap::plot
