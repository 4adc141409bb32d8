// SIMD row kernels (internal): whole rows of a per-texel function, with the results of the
// scalar function to a few ulps. simd/*.cpp compile each kernel for several instruction
// sets with Highway when it is found (the CPU picks one at run time), else run the scalar
// function.
#pragma once

#include "envmap/mapping/common.h"

#include <cstddef>

namespace envmap::detail {

// latlong::toFace of dirs[0 .. n).
void locateLatLongRow(int n, const Vec3d* dirs, FaceUV<double>* where);

// A map's texels for bilinearRow: faces of width x height texels stacked as rows of one
// image (face f's row y at data + (f height + y) stride), 1, 3 or 4 channels, under 2^31
// floats in all; with `repair`, non-finite texels read as 0. `prefetch` asks for each
// batch's texel rows before its lookups (worth it where the source does not fit the caches).
// Texel coordinates are gridToTexel's: tx = u scaleX - offset (cell grid: u w - 1/2; node
// grid: u (w - 1) - 0).
struct BilinearSource {
    const float* data = nullptr;
    std::ptrdiff_t stride = 0;  // floats from one texel row to the next
    int width = 0, height = 0, channels = 0;
    double scaleX = 0, scaleY = 0, offset = 0.5;
    bool repair = false;
    bool prefetch = false;
};

// EnvSampler's bilinear lookup at where[0 .. n), the same floats, for the places
// whose 2 x 2 texels lie inside their face: writes their channels to out + i * channels.
// The indices of the other places go to rest, in order; returns their count (their out
// entries are left as they were).
int bilinearRow(const BilinearSource& s, int n, const FaceUV<double>* where, float* out, int* rest);

// The instruction set the kernels run with on this CPU ("AVX3", "AVX2", "SSE4", ... or
// "scalar" without Highway), for benchmark reports.
const char* simdTarget();

}  // namespace envmap::detail
