// A program outside the tree using an installed libenvmap (scripts/test-install builds it
// through find_package(envmap) and through pkg-config). It converts a constant lat-long map
// to a cube in memory and checks that the cube's texel solid angles, and the radiance they
// weight, integrate to 4 pi; that an Error thrown inside the library is caught here with its
// kind; and, given a file, that it reads as an environment map.
#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/io.h>

#include <cmath>
#include <cstdio>
#include <numbers>

int main(int argc, char** argv) {
    using namespace envmap;
    int failures = 0;
    auto check = [&](bool ok, const char* what) {
        std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
        failures += ok ? 0 : 1;
    };

    EnvMap src(Format::LatLong, 64, 3);
    for (float& v : src.storage().pixels()) v = 1.0f;
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 16;
    o.filter = Filter::Area;
    const EnvMap cube = convert(src, o);
    double omega = 0.0, radiance = 0.0;
    for (int f = 0; f < cube.faceCount(); ++f)
        for (int y = 0; y < cube.faceHeight(); ++y)
            for (int x = 0; x < cube.faceWidth(); ++x) {
                const double w = texelSolidAngle(cube.format(), cube.grid(), cube.size(), f, x, y);
                omega += w;
                radiance += w * cube.face(f).at(x, y)[0];
            }
    const double fourPi = 4 * std::numbers::pi;
    std::printf("cube %dx%d x %d faces: solid angle %.12f, integrated radiance %.9f (4 pi = %.12f)\n",
                cube.faceWidth(), cube.faceHeight(), cube.faceCount(), omega, radiance, fourPi);
    check(std::abs(omega - fourPi) < 1e-9, "texel solid angles sum to 4 pi");
    check(std::abs(radiance - fourPi) < 1e-4, "a constant environment integrates to 4 pi");

    try {
        (void)readEnvMap("/nonexistent/libenvmap-consumer.exr");
        check(false, "reading a missing file throws");
    } catch (const Error& e) {
        check(e.kind() == Error::Kind::Input, "a missing file throws envmap::Error(Input)");
    }

    if (argc > 1) {
        const EnvMap m = readEnvMap(argv[1]);
        std::printf("%s: %s, size %d, %d channels\n", argv[1], std::string(toString(m.format())).c_str(), m.size(),
                    m.channels());
        check(m.size() > 0 && !m.empty(), "the file reads as an environment map");
    }
    return failures == 0 ? 0 : 1;
}
