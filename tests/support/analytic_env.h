// The analytic test environments live in the verification support library
// (bench/accuracy/synthetic.h) so that the tests, the benchmarks and `envmap-bench` use the
// same truth; tests keep their short names here.
#pragma once

#include "synthetic.h"

#include <envmap/io.h>

#include <string>

namespace envmap::test {
using envmap::AnalyticEnv;
using envmap::makeAnalytic;

// The small input of the CLI's prefiltered-lighting and preview tests: a 64-wide lat-long of
// the analytic environment with a lobe of peak 30, written to `path` (returned).
inline std::string writeSmallLobeInput(const std::string& path) {
    AnalyticEnv env;
    env.lobePeak = 30.0;
    writeEnvMap(makeAnalytic(Format::LatLong, 64, env), path);
    return path;
}
}  // namespace envmap::test
