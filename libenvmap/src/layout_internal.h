// Packed layouts read row by row, for writers that take rows (io/exr.cpp): a layout whose
// every row lies in one face (single, vstrip, OpenEXR's cube) needs no packed copy.
#pragma once

#include "envmap/envmap.h"
#include "envmap/layout.h"

#include <cstddef>

namespace envmap::detail {

// Whether every row of packLayout(map, layout) lies in one face of the map.
bool rowsInOneFace(Format format, Layout layout);

// Row y of packLayout(map, layout) where rowsInOneFace: its first texel in the map's storage,
// and in `step` the floats from one texel to the next (negative for a face stored mirrored).
const float* packedRow(const EnvMap& map, Layout layout, int y, std::ptrdiff_t& step);

}  // namespace envmap::detail
