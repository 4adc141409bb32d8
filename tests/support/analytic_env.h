// The analytic test environments live in the verification support library
// (bench/accuracy/synthetic.h) so that the tests, the benchmarks and `envmap-bench` use the
// same truth; tests keep their short names here.
#pragma once

#include "synthetic.h"

namespace envmap::test {
using envmap::AnalyticEnv;
using envmap::makeAnalytic;
}  // namespace envmap::test
