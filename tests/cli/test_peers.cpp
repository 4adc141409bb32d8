// Peers of `envmap-bench accuracy` (bench/accuracy/bench_peers.cpp): the conventions learnt
// from each installed peer fit its output exactly, a direction map comes back through runPeers
// as our own direction map, and a smooth analytic map agrees with libenvmap's conversion.
// Each peer is skipped when it is not installed.
#include "bench_peers.h"
#include "bench_score.h"

#include <envmap/convert.h>
#include <envmap/io.h>
#include <envmap/mapping/sphere.h>
#include "support/cli_run.h"
#include "support/directions.h"
#include "synthetic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace envmap;
using envmap::bench::PeerRun;

bool installed(const std::string& peer) {
    const auto v = bench::installedPeers();
    return std::find(v.begin(), v.end(), peer) != v.end();
}

struct Pair {
    Format from, to;
};

std::vector<Pair> pairsOf(const std::string& peer) {
    if (peer == "exrenvmap") return {{Format::LatLong, Format::Cube}, {Format::Cube, Format::LatLong}};
    if (peer == "cmgen") return {{Format::LatLong, Format::Cube}};
    return {{Format::LatLong, Format::Cube}, {Format::Cube, Format::LatLong}, {Format::LatLong, Format::Sphere},
            {Format::Sphere, Format::LatLong}, {Format::Cube, Format::Sphere}, {Format::Sphere, Format::Cube}};
}

EnvMap directions(Format f, int size, Grid g = Grid::Cell) { return test::directionMap(f, size, g); }

// Degrees between the direction a texel of a direction map holds, encoded as (d + 1) / 2
// (v360 clips to [0, 1]), and `want`.
double encodedAngleDeg(const float* t, const Vec3d& want) {
    const Vec3d got = glm::normalize(Vec3d(2.0 * t[0] - 1, 2.0 * t[1] - 1, 2.0 * t[2] - 1));
    return std::acos(std::clamp(glm::dot(got, want), -1.0, 1.0)) * 180 / kPi<double>;
}

struct Spread {
    double median, p99;
};
Spread spreadOf(std::vector<double> e) {
    std::sort(e.begin(), e.end());
    return {e[e.size() / 2], e[e.size() * 99 / 100]};
}

// The median error of a direction-encoded lat-long against its own texel directions, over
// every third texel of the rows 8 texels or more from the poles (where v360's clipped
// encoding bends).
double latLongMedianError(const EnvMap& m) {
    const int w = m.faceWidth(), h = m.faceHeight();
    std::vector<double> e;
    for (int y = 8; y < h - 8; y += 3)
        for (int x = 0; x < w; x += 3)
            e.push_back(encodedAngleDeg(m.face(0).at(x, y), faceToDirection(Format::LatLong, 0, gridCentre<double>(m.grid(), x, w),
                                                                           gridCentre<double>(m.grid(), y, h))));
    return spreadOf(std::move(e)).median;
}

// Texels whose centre direction is well defined (sphere: away from the singular rim).
bool usable(const EnvMap& m, int face, int x, int y) {
    if (m.format() != Format::Sphere) return true;
    const Vec2d q = sphere::toDisk(gridCentre<double>(m.grid(), x, m.faceWidth()),
                                   gridCentre<double>(m.grid(), y, m.faceHeight()));
    (void)face;
    return q.x * q.x + q.y * q.y < 0.81;
}

double pitch(Format f, int w) { return f == Format::Cube ? 2.0 / w : f == Format::LatLong ? 2 * kPi<double> / w : 4.0 / w; }

void checkConventions(const std::string& peer) {
    if (!installed(peer)) GTEST_SKIP() << peer << " is not installed";
    for (const Pair& p : pairsOf(peer)) {
        const bench::PeerConvention c = bench::learnPeer(peer, p.from, p.to);
        SCOPED_TRACE(c.describe());
        ASSERT_TRUE(c.ok) << c.error;
        // An exact index permutation: the direction written into each texel is within a small
        // fraction of a texel of our texel centre (the other grid is half a texel off at edges).
        EXPECT_LT(c.meanResidual, 0.1);
        EXPECT_LT(c.maxResidual, 0.5);
        std::cout << "[ learnt   ] " << c.describe() << "\n";
    }
}

TEST(PeerConventions, ExrenvmapFitsExactly) { checkConventions("exrenvmap"); }
TEST(PeerConventions, FfmpegV360FitsExactly) { checkConventions("ffmpeg-v360"); }
TEST(PeerConventions, CmgenFitsExactly) { checkConventions("cmgen"); }

// A direction map through runPeers (the same path as the benchmark: the peer's texels moved,
// never resampled, on the peer's own grid) is our own direction map of the target format on
// that grid: median angle below half an output texel, 99th percentile below one texel (sphere
// sources: median only). The numbers
// are printed; docs/peers.md quotes them (ffmpeg's bilinear reads across cube-strip seams).
void checkDirectionsComeBack(const std::string& peer) {
    if (!installed(peer)) GTEST_SKIP() << peer << " is not installed";
    for (const Pair& p : pairsOf(peer)) {
        const int outSize = p.to == Format::Cube ? 32 : 128;
        const EnvMap src = directions(p.from, defaultSize(Format::Cube, 64, p.from));
        const std::vector<PeerRun> runs = bench::runPeers(src, p.to, outSize, 0, {peer});
        ASSERT_FALSE(runs.empty()) << peer << " gave nothing for " << toString(p.from) << " -> " << toString(p.to);
        for (const PeerRun& r : runs) {
            if (r.peer != peer) continue;
            SCOPED_TRACE(peer + " " + r.filter + " " + std::string(toString(p.from)) + " -> " +
                         std::string(toString(p.to)));
            ASSERT_EQ(r.output.format(), p.to);
            ASSERT_EQ(r.output.size(), outSize);
            ASSERT_EQ(r.output.grid(), bench::learnPeer(peer, p.from, p.to).grid);
            const EnvMap want = directions(p.to, outSize, r.output.grid());
            std::vector<double> err;
            for (int f = 0; f < want.faceCount(); ++f)
                for (int y = 0; y < want.faceHeight(); ++y)
                    for (int x = 0; x < want.faceWidth(); ++x) {
                        if (!usable(want, f, x, y)) continue;
                        const float* a = r.output.face(f).at(x, y);
                        const float* b = want.face(f).at(x, y);
                        const Vec3d da(a[0], a[1], a[2]), db(b[0], b[1], b[2]);
                        const double ang = std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
                        err.push_back(ang / pitch(p.to, want.faceWidth()));
                    }
            std::sort(err.begin(), err.end());
            const double median = err[err.size() / 2], p99 = err[err.size() * 99 / 100], mx = err.back();
            const double over = double(err.end() - std::upper_bound(err.begin(), err.end(), 1.0)) / double(err.size());
            std::cout << "[ dirs     ] " << peer << " " << r.filter << " " << toString(p.from) << " -> " << toString(p.to)
                      << ": angle to ours in texels: median " << median << ", 99% " << p99 << ", max " << mx
                      << ", share over 1 texel " << over << "\n";
            // The bulk lands on our texel centres (a wrong face, flip or shift is tens of
            // texels off). From a lat-long or cube, 99 % of texels are within one texel; a
            // sphere map's rim spreads directions near -Z, so there only the median counts.
            EXPECT_LT(median, 0.5);
            if (p.from != Format::Sphere) {
                EXPECT_LT(p99, 1.0);
            }
        }
    }
}

TEST(PeerDirections, ExrenvmapComesBackAsOurs) { checkDirectionsComeBack("exrenvmap"); }
TEST(PeerDirections, FfmpegV360ComesBackAsOurs) { checkDirectionsComeBack("ffmpeg-v360"); }
TEST(PeerDirections, CmgenComesBackAsOurs) { checkDirectionsComeBack("cmgen"); }

// A smooth analytic map (values 0.2..2.2, no sun) converted by the peer agrees with the
// analytic values at our texel centres and with libenvmap's bilinear conversion: solid-angle
// weighted relative RMSE below 2 %, for every filter of every peer. (A peer misplacing its
// output by half a texel, or any face turned, would give about 5 % and more.)
double relRmse(const EnvMap& a, const EnvMap& b) {
    double se = 0, st = 0;
    for (int f = 0; f < a.faceCount(); ++f)
        for (int y = 0; y < a.faceHeight(); ++y)
            for (int x = 0; x < a.faceWidth(); ++x) {
                if (!a.texelInDomain(f, x, y) || !usable(a, f, x, y)) continue;
                const double v = gridCentre<double>(a.grid(), y, a.faceHeight());
                const double w = a.format() == Format::LatLong ? std::cos(kPi<double> * (0.5 - v)) : 1.0;
                for (int c = 0; c < 3; ++c) {
                    const double d = a.face(f).at(x, y)[c] - b.face(f).at(x, y)[c];
                    se += w * d * d;
                    st += w * double(b.face(f).at(x, y)[c]) * b.face(f).at(x, y)[c];
                }
            }
    return std::sqrt(se / st);
}

void checkAgreement(const std::string& peer) {
    if (!installed(peer)) GTEST_SKIP() << peer << " is not installed";
    const AnalyticEnv env;  // smooth only
    for (const Pair& p : pairsOf(peer)) {
        const int outSize = p.to == Format::Cube ? 32 : 128;
        const EnvMap src = makeAnalytic(p.from, defaultSize(Format::Cube, 64, p.from), env);
        const std::vector<PeerRun> runs = bench::runPeers(src, p.to, outSize, 0, {peer});
        ASSERT_FALSE(runs.empty());
        for (const PeerRun& r : runs) {
            if (r.peer != peer) continue;
            // Truth and libenvmap on the peer's own grid.
            const EnvMap truth = makeAnalytic(p.to, outSize, env, 3, r.output.grid());
            ConvertOptions o;
            o.to = p.to;
            o.size = outSize;
            o.grid = r.output.grid();
            const EnvMap ours = convert(src, o);
            const double oursErr = relRmse(ours, truth);
            SCOPED_TRACE(peer + " " + r.filter + " " + std::string(toString(p.from)) + " -> " +
                         std::string(toString(p.to)));
            const double eTruth = relRmse(r.output, truth), eOurs = relRmse(r.output, ours);
            std::cout << "[ agree    ] " << peer << " " << r.filter << " t" << r.threads << " " << toString(p.from)
                      << " -> " << toString(p.to) << ": rmse vs truth " << eTruth << ", vs libenvmap " << eOurs
                      << " (libenvmap vs truth " << oursErr << "); " << r.note << "\n";
            EXPECT_LT(eTruth, 0.02);
            EXPECT_LT(eOurs, 0.02);
        }
    }
}

TEST(PeerAgreement, ExrenvmapSmoothMap) { checkAgreement("exrenvmap"); }
TEST(PeerAgreement, FfmpegV360SmoothMap) { checkAgreement("ffmpeg-v360"); }
TEST(PeerAgreement, CmgenSmoothMap) { checkAgreement("cmgen"); }


// The octahedral maps of ffmpeg's v360 and cmgen, texel for texel: a direction-encoded
// lat-long ((d + 1) / 2: v360 clips to [0, 1]) converted by each peer shows at every texel a
// fixed relabelling of our `octahedral` texel direction (docs/conventions.md): ffmpeg
// (z, -x, y), cmgen --no-mirror (z, y, x). Both are reflections of our pbrt-v4 frame, so
// `--from octahedral --matrix` with the relabelling's matrix (docs/conventions.md) reads
// either peer's file as the environment it was made from: converted back to a lat-long, every
// texel holds its own direction again (and without the matrix it does not).
TEST(PeerOctahedral, PeersShowFixedRelabellingsOfOurTexelDirections) {
    struct Case {
        const char* peer;
        Vec3d (*relabel)(const Vec3d&);
        const char* matrix;  // the relabelling, row-major
        double median;       // degrees, measured 0.10 (ffmpeg, bilinear), 0.26 (cmgen's filtered skybox)
    };
    const Case cases[] = {{"ffmpeg-v360", [](const Vec3d& d) { return Vec3d(d.z, -d.x, d.y); }, "0,0,1,-1,0,0,0,1,0", 0.2},
                          {"cmgen", [](const Vec3d& d) { return Vec3d(d.z, d.y, d.x); }, "0,0,1,0,1,0,1,0,0", 0.4}};
    for (const Case& c : cases) {
        if (!installed(c.peer)) {
            std::cout << "[ skipped  ] " << c.peer << " is not installed\n";
            continue;
        }
        SCOPED_TRACE(c.peer);
        test::TempDir dir;
        EnvMap src = directions(Format::LatLong, 1024);
        for (float& v : src.storage().pixels()) v = 0.5f * (v + 1.0f);
        writeEnvMap(src, dir / "dirs.exr");
        const int n = 256;
        std::string cmd, out;
        if (std::string(c.peer) == "ffmpeg-v360") {
            out = dir / "oct.exr";
            cmd = "ffmpeg -hide_banner -nostdin -loglevel error -y -i '" + (dir / "dirs.exr") +
                  "' -vf v360=input=e:output=octahedron:interp=line:w=256:h=256 -pix_fmt gbrpf32le -frames:v 1 -update 1 '" +
                  out + "'";
        } else {
            out = dir / "cm/dirs/skybox.exr";
            cmd = "cmgen -q --format=exr --type=octahedron --size=256 --no-mirror --extract='" + (dir / "cm") + "' '" +
                  (dir / "dirs.exr") + "' > /dev/null 2>&1";
        }
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        ReadOptions ro;
        ro.format = Format::Octahedral;
        const EnvMap got = readEnvMap(out, ro);
        ASSERT_EQ(got.faceWidth(), n);
        std::vector<double> err;
        for (int y = 0; y < n; y += 2)
            for (int x = 0; x < n; x += 2)
                err.push_back(encodedAngleDeg(got.face(0).at(x, y),
                                              c.relabel(faceToDirection(Format::Octahedral, 0, (x + 0.5) / n, (y + 0.5) / n))));
        const auto [median, p99] = spreadOf(std::move(err));
        std::cout << "[ octahedral ] " << c.peer << ": median " << median << " deg, 99th percentile " << p99 << " deg\n";
        EXPECT_LT(median, c.median);
        EXPECT_LT(p99, 4 * c.median);

        // Read back with the matrix: each lat-long texel holds its own direction.
        auto readBack = [&](const std::string& options) {
            const auto r = test::runEnvmap("convert '" + out + "' '" + (dir / "back.exr") +
                                               "' --from octahedral --to latlong --size 512 --quiet " + options,
                                           dir);
            EXPECT_EQ(r.code, 0) << r.err;
            return latLongMedianError(readEnvMap(dir / "back.exr"));
        };
        const double withMatrix = readBack(std::string("--matrix ") + c.matrix), without = readBack("");
        std::cout << "[ octahedral ] " << c.peer << " read back with --matrix " << c.matrix << ": median " << withMatrix
                  << " deg (without: " << without << " deg)\n";
        EXPECT_LT(withMatrix, 2 * c.median);
        EXPECT_GT(without, 20.0);

        // Written for ffmpeg with the transpose (the inverse relabelling), ffmpeg's own
        // octahedron reader turns our map back into the direction map.
        if (std::string(c.peer) != "ffmpeg-v360") continue;
        const auto w = test::runEnvmap("convert '" + (dir / "dirs.exr") + "' '" + (dir / "for_ffmpeg.exr") +
                                           "' --to octahedral --size 256 --quiet --matrix 0,-1,0,0,0,1,1,0,0",
                                       dir);
        ASSERT_EQ(w.code, 0) << w.err;
        const std::string back = "ffmpeg -hide_banner -nostdin -loglevel error -y -i '" + (dir / "for_ffmpeg.exr") +
                                 "' -vf v360=input=octahedron:output=e:interp=line:w=512:h=256 -pix_fmt gbrpf32le -frames:v 1 "
                                 "-update 1 '" + (dir / "ffback.exr") + "'";
        ASSERT_EQ(std::system(back.c_str()), 0) << back;
        ReadOptions ll;
        ll.format = Format::LatLong;
        const double median2 = latLongMedianError(readEnvMap(dir / "ffback.exr", ll));
        std::cout << "[ octahedral ] written for ffmpeg, read by ffmpeg: median " << median2 << " deg\n";
        EXPECT_LT(median2, 0.5);  // two bilinear resamplings (ours to 256, ffmpeg's to 512): measured 0.36
    }
}

// The scoring (bench_score.h) judges a map on its own texel grid: a map holding the truth on
// its grid, cell or node, scores zero (its texel averages: rmse avg, energy and sun exactly 0;
// its centre values: rmse point within float rounding), and the same truth resampled onto the other grid does not, which is the error a
// benchmark that resampled a peer's output would have charged to the peer.
TEST(PeerScoring, TheTruthOnItsOwnGridScoresZero) {
    AnalyticEnv env;
    env.lobePeak = 1000.0;
    env.lobeWidthDeg = 2.0;
    const int k = 4;
    for (const Format f : {Format::Cube, Format::LatLong, Format::Sphere})
        for (const Grid g : {Grid::Cell, Grid::Node}) {
            SCOPED_TRACE(std::string(toString(f)) + " " + std::string(toString(g)));
            const int size = f == Format::Cube ? 24 : 64;
            const EnvMap avg = bench::averagedTruth(f, size, g, env, k);
            const bench::Errors e = bench::scoreOnOwnGrid(avg, env, k);
            EXPECT_EQ(e.rmseAvg, 0.0);
            EXPECT_EQ(e.maxRelAvg, 0.0);
            EXPECT_EQ(e.energy, 0.0);
            EXPECT_EQ(e.lobeEnergy, 0.0);
            EXPECT_LT(bench::scoreOnOwnGrid(makeAnalytic(f, size, env, 3, g), env, k).rmsePoint, 1e-7);  // float rounding
            ConvertOptions o;
            o.to = f;
            o.size = size;
            o.filter = Filter::Bicubic;
            o.grid = g == Grid::Cell ? Grid::Node : Grid::Cell;
            EXPECT_GT(bench::scoreOnOwnGrid(convert(avg, o), env, k).rmseAvg, 1e-4);
        }
}

// The envmap CLI as the benchmark runs it: a process on EXR files whose output, read back on
// the grid the CLI chose for .exr (node: OpenEXR's cube), is exactly libenvmap's in-process
// conversion onto that grid; the time is the whole process's.
TEST(PeerScoring, TheCliAsAProcessIsTheKernelOnItsGrid) {
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::LatLong, 128, env);
    const PeerRun r = bench::runEnvmapCli(src, Format::Cube, 16, Filter::Bilinear, 1, 0, 1e300, ENVMAP_CLI);
    EXPECT_EQ(r.peer, "envmap");
    EXPECT_EQ(r.filter, "bilinear (default)");
    EXPECT_EQ(r.runs, 1);
    EXPECT_GT(r.seconds, 0.0);
    ASSERT_EQ(r.output.grid(), Grid::Node);
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 16;
    o.grid = Grid::Node;
    const EnvMap kernel = convert(src, o);
    ASSERT_EQ(r.output.storage().pixels().size(), kernel.storage().pixels().size());
    EXPECT_EQ(r.output.storage().pixels(), kernel.storage().pixels());
    EXPECT_NE(r.note.find("time includes process start and EXR I/O"), std::string::npos) << r.note;
}

// runPeers hands a peer the source on the grid it reads (peerInputGrid): exrenvmap reads a
// lat-long on OpenEXR's node grid, and given the same map on that grid its output is several
// times closer to the truth than from the cell-grid source, half a source texel off for it.
TEST(PeerScoring, EachPeerIsGivenTheSourceOnTheGridItReads) {
    if (!installed("exrenvmap")) GTEST_SKIP() << "exrenvmap is not installed";
    const AnalyticEnv env;  // smooth only
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    std::vector<Grid> asked;
    const auto sourceOn = [&](Grid g) {
        asked.push_back(g);
        return makeAnalytic(Format::LatLong, 256, env, 3, g);
    };
    const std::vector<PeerRun> fair = bench::runPeers(src, Format::Cube, 32, 0, {"exrenvmap"}, 1e300, sourceOn);
    const std::vector<PeerRun> off = bench::runPeers(src, Format::Cube, 32, 0, {"exrenvmap"});
    EXPECT_EQ(asked, std::vector<Grid>{Grid::Node});
    ASSERT_EQ(fair.size(), off.size());
    ASSERT_FALSE(fair.empty());
    for (std::size_t i = 0; i < fair.size(); ++i) {
        SCOPED_TRACE(fair[i].filter);
        EXPECT_NE(fair[i].note.find("input on the node grid"), std::string::npos) << fair[i].note;
        const EnvMap truth = makeAnalytic(Format::Cube, 32, env, 3, fair[i].output.grid());
        const double eFair = relRmse(fair[i].output, truth), eOff = relRmse(off[i].output, truth);
        std::cout << "[ grid     ] exrenvmap " << fair[i].filter << ": rmse from a node-grid source " << eFair
                  << ", from a cell-grid one " << eOff << "\n";
        EXPECT_LT(eFair, 0.5 * eOff);
    }
    EXPECT_EQ(bench::peerInputGrid("exrenvmap", Format::Cube), Grid::Node);
    EXPECT_EQ(bench::peerInputGrid("ffmpeg-v360", Format::LatLong), Grid::Node);
    EXPECT_EQ(bench::peerInputGrid("ffmpeg-v360", Format::Cube), Grid::Cell);
    EXPECT_EQ(bench::peerInputGrid("cmgen", Format::LatLong), Grid::Cell);
}

}  // namespace

namespace {

// ffmpeg's v360 `eac` at (3N + 4) x (2N + 8), read with --from eac (its padded frame is
// detected from the shape): every texel of our equi-angular cube holds its own direction, and
// the map read back as a lat-long is the direction map it was made from.
TEST(PeerEac, FfmpegsEquiAngularCubeReadsAsOurs) {
    if (!installed("ffmpeg-v360")) {
        std::cout << "[ skipped  ] ffmpeg is not installed\n";
        return;
    }
    test::TempDir dir;
    EnvMap src = directions(Format::LatLong, 1024);
    for (float& v : src.storage().pixels()) v = 0.5f * (v + 1.0f);
    writeEnvMap(src, dir / "dirs.exr");
    const int n = 96;
    const std::string cmd = "ffmpeg -hide_banner -nostdin -loglevel error -y -i '" + (dir / "dirs.exr") +
                            "' -vf v360=input=e:output=eac:interp=line:w=" + std::to_string(3 * n + 4) +
                            ":h=" + std::to_string(2 * n + 8) + " -pix_fmt gbrpf32le -frames:v 1 -update 1 '" +
                            (dir / "eac.exr") + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const auto info = test::runEnvmap("info '" + (dir / "eac.exr") + "' --from eac", dir);
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_NE(info.out.find("eac3x2"), std::string::npos) << info.out;
    ReadOptions ro;
    ro.format = Format::Eac;
    const EnvMap got = readEnvMap(dir / "eac.exr", ro);
    ASSERT_EQ(got.faceWidth(), n);
    std::vector<double> err;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; y += 2)
            for (int x = 0; x < n; x += 2)
                err.push_back(encodedAngleDeg(got.face(f).at(x, y), faceToDirection(Format::Eac, f, (x + 0.5) / n, (y + 0.5) / n)));
    const auto [median, p99] = spreadOf(std::move(err));
    std::cout << "[ eac ] ffmpeg-v360 eac read as ours: median " << median << " deg, 99th percentile " << p99 << " deg\n";
    // A texel is 0.94 degrees at the face centre; the lat-long source's texels 0.35.
    EXPECT_LT(median, 0.2);
    EXPECT_LT(p99, 0.8);

    // Written with --layout eac3x2, ffmpeg's eac reader gives the direction map back.
    const auto w = test::runEnvmap("convert '" + (dir / "dirs.exr") + "' '" + (dir / "ours.exr") +
                                       "' --to eac --size " + std::to_string(n) + " --layout eac3x2 --quiet",
                                   dir);
    ASSERT_EQ(w.code, 0) << w.err;
    const std::string back = "ffmpeg -hide_banner -nostdin -loglevel error -y -i '" + (dir / "ours.exr") +
                             "' -vf v360=input=eac:output=e:interp=line:w=512:h=256 -pix_fmt gbrpf32le -frames:v 1 -update 1 '" +
                             (dir / "ffback.exr") + "'";
    ASSERT_EQ(std::system(back.c_str()), 0) << back;
    ReadOptions ll;
    ll.format = Format::LatLong;
    const double back2 = latLongMedianError(readEnvMap(dir / "ffback.exr", ll));
    std::cout << "[ eac ] written as eac3x2, read by ffmpeg: median " << back2 << " deg\n";
    EXPECT_LT(back2, 0.5);
}


// The ffmpeg, filament and openexr rows of convention.h against the installed tools, both ways:
// a direction-encoded lat-long converted by the tool reads, with --in-convention, as the
// environment it was made from (converted back to a lat-long, every texel holds its own
// direction), and a map written with --convention is read by the tool as that environment.
// Without the convention the same files read tens of degrees off, so the rows are what the
// tools do.
struct ToolRun {
    test::TempDir& dir;
    // Converts the tool's (or our) file to a lat-long with `args` and returns the median angle
    // of its texels against their own directions.
    double oursToLatLong(const std::string& in, const std::string& args) const {
        const auto r = test::runEnvmap("convert '" + in + "' '" + (dir / "back.exr") +
                                           "' --to latlong --size 512 --filter bilinear --quiet " + args,
                                       dir);
        EXPECT_EQ(r.code, 0) << r.err;
        return r.code == 0 ? latLongMedianError(readEnvMap(dir / "back.exr")) : 180.0;
    }
    void run(const std::string& cmd) const { ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd; }
    std::string encodedDirections() const {
        EnvMap src = directions(Format::LatLong, 1024);
        for (float& v : src.storage().pixels()) v = 0.5f * (v + 1.0f);
        writeEnvMap(src, dir / "dirs.exr");
        return dir / "dirs.exr";
    }
};

std::string ffmpegCmd(const std::string& in, const std::string& filter, const std::string& out) {
    return "ffmpeg -hide_banner -nostdin -loglevel error -y -i '" + in + "' -vf v360=" + filter +
           ":interp=line -pix_fmt gbrpf32le -frames:v 1 -update 1 '" + out + "'";
}

TEST(PeerConventionOption, FfmpegV360ReadsAndWritesTheFfmpegConvention) {
    if (!installed("ffmpeg-v360")) GTEST_SKIP() << "ffmpeg is not installed";
    test::TempDir dir;
    const ToolRun t{dir};
    const std::string dirs = t.encodedDirections();
    struct Case {
        Format format;
        const char* v360;
        int n;             // our --size
        std::string wh;    // v360's w and h
        bool mirrored;     // whether reading without the convention is wrong
    };
    const Case cases[] = {{Format::Cube, "c6x1", 64, "w=384:h=64", true},
                          {Format::Sphere, "ball", 256, "w=256:h=256", true},
                          {Format::Octahedral, "octahedron", 256, "w=256:h=256", true},
                          {Format::Eac, "eac", 96, "w=292:h=200", false}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.v360);
        const std::string from = " --from " + std::string(toString(c.format));
        // ffmpeg's output, read in its convention.
        t.run(ffmpegCmd(dirs, std::string("input=e:output=") + c.v360 + ":" + c.wh, dir / "ff.exr"));
        const double read = t.oursToLatLong(dir / "ff.exr", from + " --in-convention ffmpeg");
        const double plain = t.oursToLatLong(dir / "ff.exr", from);
        // Ours in its convention, read by ffmpeg.
        const auto w = test::runEnvmap("convert '" + dirs + "' '" + (dir / "ours.exr") + "' --to " +
                                           std::string(toString(c.format)) + " --size " + std::to_string(c.n) +
                                           " --convention ffmpeg --quiet",
                                       dir);
        ASSERT_EQ(w.code, 0) << w.err;
        t.run(ffmpegCmd(dir / "ours.exr", std::string("input=") + c.v360 + ":output=e:w=512:h=256", dir / "ffback.exr"));
        ReadOptions ll;
        ll.format = Format::LatLong;
        const double written = latLongMedianError(readEnvMap(dir / "ffback.exr", ll));
        std::cout << "[ ffmpeg ] " << c.v360 << ": ffmpeg's read with --in-convention ffmpeg " << read
                  << " deg (without: " << plain << "), ours with --convention ffmpeg read by ffmpeg " << written << " deg\n";
        EXPECT_LT(read, 0.5);
        EXPECT_LT(written, 0.6);  // two bilinear resamplings
        if (c.mirrored) {
            EXPECT_GT(plain, 20.0);
        }
    }
}

TEST(PeerConventionOption, CmgenOutputsReadInTheFilamentConvention) {
    if (!installed("cmgen")) GTEST_SKIP() << "cmgen is not installed";
    test::TempDir dir;
    const ToolRun t{dir};
    const std::string dirs = t.encodedDirections();
    // cmgen's default output (mirrored for Filament; no --no-mirror): cube faces px..nz and
    // the octahedral skybox.
    t.run("cmgen -q --format=exr --size=64 --extract='" + (dir / "cube") + "' '" + dirs + "' > /dev/null 2>&1");
    t.run("cmgen -q --format=exr --type=octahedron --size=256 --extract='" + (dir / "oct") + "' '" + dirs +
          "' > /dev/null 2>&1");
    const std::string faces = dir / "cube/dirs/%.exr", oct = dir / "oct/dirs/skybox.exr";
    const double cube = t.oursToLatLong(faces, "--in-convention filament");
    const double cubePlain = t.oursToLatLong(faces, "--in-convention ffmpeg");  // the --no-mirror cube's convention
    const double octa = t.oursToLatLong(oct, "--from octahedral --in-convention filament");
    const double octaPlain = t.oursToLatLong(oct, "--from octahedral");
    std::cout << "[ cmgen ] cube faces read with --in-convention filament " << cube << " deg (as ffmpeg's: " << cubePlain
              << "); octahedron " << octa << " deg (as opengl's: " << octaPlain << ")\n";
    EXPECT_LT(cube, 0.6);
    EXPECT_LT(octa, 0.6);
    EXPECT_GT(cubePlain, 20.0);
    EXPECT_GT(octaPlain, 20.0);
}

TEST(PeerConventionOption, ExrenvmapReadsAndWritesTheOpenExrConvention) {
    if (!installed("exrenvmap")) GTEST_SKIP() << "exrenvmap is not installed";
    test::TempDir dir;
    const ToolRun t{dir};
    const std::string dirs = t.encodedDirections();
    // exrenvmap's cube, read in its convention (its envmap attribute says the same).
    t.run("exrenvmap -li -c -w 64 '" + dirs + "' '" + (dir / "exr_cube.exr") + "' > /dev/null 2>&1");
    const double read = t.oursToLatLong(dir / "exr_cube.exr", "--in-convention openexr");
    // Ours in the convention (its node grid and cube layout, in a PNG-free float file named
    // .exr), read by exrenvmap as a cube.
    const auto w = test::runEnvmap("convert '" + dirs + "' '" + (dir / "ours.exr") +
                                       "' --to cube --size 64 --convention openexr --quiet",
                                   dir);
    ASSERT_EQ(w.code, 0) << w.err;
    const auto info = test::runEnvmap("info '" + (dir / "ours.exr") + "'", dir);
    EXPECT_NE(info.out.find("layout exr"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("grid:     node"), std::string::npos) << info.out;
    t.run("exrenvmap -ci -l -w 512 '" + (dir / "ours.exr") + "' '" + (dir / "exr_ll.exr") + "' > /dev/null 2>&1");
    ReadOptions ll;
    ll.format = Format::LatLong;
    ll.grid = Grid::Node;  // exrenvmap's lat-long
    const double written = latLongMedianError(readEnvMap(dir / "exr_ll.exr", ll));
    std::cout << "[ exrenvmap ] its cube read with --in-convention openexr " << read
              << " deg; ours with --convention openexr read by exrenvmap " << written << " deg\n";
    EXPECT_LT(read, 0.5);
    EXPECT_LT(written, 0.5);
}

}  // namespace
