// Internals of solid_angle.cpp exposed to the tests.
#pragma once

#include "envmap/mapping/solid_angle.h"

namespace envmap::detail {

// The paraboloid's span solid angle with `nodes` = 20 (the library's rule) or 40
// Gauss-Legendre points for its rim pieces: the difference bounds the quadrature error.
double paraboloidSpanSolidAngle(TexelSpan sx, TexelSpan sy, int nodes);

}  // namespace envmap::detail
