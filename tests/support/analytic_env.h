// The analytic test environments live in the library (envmap/synthetic.h) so that the
// benchmarks and `envmap bench` use the same truth; tests keep their short names here.
#pragma once

#include <envmap/synthetic.h>

namespace envmap::test {
using envmap::AnalyticEnv;
using envmap::makeAnalytic;
}  // namespace envmap::test
