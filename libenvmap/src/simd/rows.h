// SIMD row kernels (internal): whole rows of a per-texel function, with the results of the
// scalar function to a few ulps. simd/*.cpp compile each kernel for several instruction
// sets with Highway when it is found (the CPU picks one at run time), else run the scalar
// function.
#pragma once

#include "envmap/mapping/common.h"

namespace envmap::detail {

// latlong::toFace of dirs[0 .. n).
void locateLatLongRow(int n, const Vec3d* dirs, FaceUV<double>* where);

// The instruction set the kernels run with on this CPU ("AVX3", "AVX2", "SSE4", ... or
// "scalar" without Highway), for benchmark reports.
const char* simdTarget();

}  // namespace envmap::detail
