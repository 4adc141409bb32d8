// How `envmap-bench accuracy` scores an output: against the analytic environment's truth
// evaluated on the output's own texel grid (its texel centres and its texel averages), so that
// a tool is never charged for a resampling the benchmark would add. A map whose texels hold the
// truth on its grid scores zero, whatever that grid is.
#pragma once

#include "synthetic.h"

#include <envmap/envmap.h>

namespace envmap::bench {

// Texel averages of `env` over the texels of format f, size, grid g: a k x k midpoint rule in
// each texel, each sub-sample weighted by its solid angle.
EnvMap averagedTruth(Format f, int size, Grid g, const AnalyticEnv& env, int k);

struct Errors {
    double rmseAvg = 0, maxRelAvg = 0;      // against texel averages
    double rmsePoint = 0, maxRelPoint = 0;  // against the value at the texel centre
    double lobeEnergy = 0;                  // relative error of the energy near the sun
    double energy = 0;                      // relative error of the energy over the sphere
};

// Solid-angle-weighted relative errors of `out` against `avgTruth` (averagedTruth on out's
// format, size and grid) and against env at out's texel centres.
Errors measure(const EnvMap& out, const EnvMap& avgTruth, const AnalyticEnv& env);

// measure() against the truth on out's own grid (averagedTruth of order k).
Errors scoreOnOwnGrid(const EnvMap& out, const AnalyticEnv& env, int k);

}  // namespace envmap::bench
