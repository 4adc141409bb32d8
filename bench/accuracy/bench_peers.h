// Peers for `envmap-bench accuracy`: OpenEXR's exrenvmap, ffmpeg's v360 filter and
// Filament's cmgen, run on the same source as libenvmap when they are installed. Each
// peer's conventions (face order and orientation, lat-long centre and texel grid) are learnt
// from what it writes for a map whose texels hold their own direction, not assumed.
// docs/peers.md holds what was measured.
#pragma once

#include <envmap/envmap.h>
#include <envmap/filter.h>
#include <envmap/ibl.h>
#include <envmap/image.h>

#include <functional>
#include <string>
#include <vector>

namespace envmap::bench {

struct PeerRun {
    std::string peer;    // "exrenvmap", "ffmpeg-v360", "cmgen", or "envmap" (the CLI)
    std::string filter;  // the options it ran with, as named in the tables ("(default)" marks its own)
    int threads = 1;     // threads the peer used (1 where it is single-threaded)
    double seconds = 0;  // median wall time of the runs, process start to output written
    int runs = 0;        // timed runs behind the median
    // The peer's texels moved (never resampled) into our format `to`, face order and
    // orientation, on the peer's own texel grid (learnt: PeerConvention::grid).
    EnvMap output;
    std::string note;    // e.g. "clips HDR to half", "single-threaded"
    double cpuSeconds = 0;   // median user+system CPU time of the process
};

// The benchmark's repetition rule, for libenvmap's cases and the peers' alike: a warm-up, then
// up to `runs` timed runs, stopping once the timed runs add up to `budget` seconds. The warm-up
// is itself the one timed run when runs is 0 or when it alone took longer than the budget.
// `run` performs one run and returns its wall seconds; `keep` is called after each timed run.
inline void budgetedRuns(int runs, double budget, const std::function<double()>& run,
                         const std::function<void()>& keep) {
    double spent = 0;
    for (int i = 0; i <= runs && spent <= budget; ++i) {
        const double dt = run();
        if (i == 0 && runs > 0 && dt <= budget) continue;
        keep();
        spent += dt;
    }
}

// Every installed peer that can convert src into `to` at `size`; none when none is installed.
// Each variant runs once as a warm-up, then `runs` timed times (runs = 0: one run, timed, for
// tests), stopping early once the timed runs add up to `budget` seconds (a warm-up that alone
// takes longer is the one timed run). `only`, when not empty, names the peers to run. A peer
// that fails on a case is left out (a line on stderr says why).
// `sourceOn`, when given, returns the same source on another texel grid: a peer that reads its
// input on a grid other than src's (peerInputGrid) is given the source on that grid, so that
// it is not charged for a misregistration of the input.
std::vector<PeerRun> runPeers(const EnvMap& src, Format to, int size, int runs,
                              const std::vector<std::string>& only = {}, double budget = 1e300,
                              const std::function<EnvMap(Grid)>& sourceOn = {});

// The texel grid of the source a peer is given, reading `from`: the one on which it reads its
// input best, as measured (relative RMSE with a cell / a node source, lat-long 4096 -> cube 256
// and cube 1024 -> lat-long 1024 wide): exrenvmap node for both (OpenEXR's ImfEnvmap places
// texel k at k / (size - 1); -f 1 1: 0.018 / 0.0016 from a lat-long); ffmpeg's v360 node for a
// lat-long (interp=line 0.018 / 0.0019) and cell for a cube (0.0020 / 0.014); cmgen cell (0.023
// / 0.038 from a lat-long; Filament truncates node positions to the texel below, which neither
// grid matches).
Grid peerInputGrid(const std::string& peer, Format from);

// What was learnt about one peer converting `from` into `to` (cached per process).
struct PeerConvention {
    std::string peer;
    Format from = Format::LatLong, to = Format::Cube;
    bool ok = false;
    std::string error;             // why learning failed, when !ok
    Grid grid = Grid::Cell;        // where the centres of the peer's output texels sit
    std::vector<std::string> faces;  // per output slot: "slot k -> our face F, transform"
    double meanResidual = 0;       // mean / max angle between the direction the peer wrote into a
    double maxResidual = 0;        // texel and our texel's centre direction, in output texels
    std::string encoding;          // how directions were fed ("raw" or "0.5+0.5d")
    std::string hdr;               // what a constant (-0.5, 2, 1e5) map came back as
    std::string describe() const;  // one paragraph for docs and test logs
};

// The envmap CLI as a process, timed as the peers are (process start, reading src from an EXR
// file, converting, writing the EXR output): `envmap convert in.exr out.exr --to TO --size
// SIZE --filter FILTER --threads THREADS`, its output read back as written (an OpenEXR cube or
// lat-long on the node grid, as the CLI chooses for .exr). `exe` is the envmap binary; "" finds
// it as $ENVMAP_CLI, else `envmap` beside this executable, else on PATH. Throws
// Error(Unsupported) when there is none.
PeerRun runEnvmapCli(const EnvMap& src, Format to, int size, Filter filter, int threads, int runs,
                     double budget = 1e300, const std::string& exe = "");

// How many peer runs (variants of installed peers) runPeers makes for from -> to at `size`.
std::size_t peerCaseCount(Format from, Format to, int size);

// Peers found on PATH among "exrenvmap", "ffmpeg-v360", "cmgen".
std::vector<std::string> installedPeers();
// Learns (or returns the cached) conventions of `peer` for from -> to.
PeerConvention learnPeer(const std::string& peer, Format from, Format to);

// ---- cmgen's prefiltered IBL (envmap-bench ibl) -----------------------------------------

// Filament's cmgen prefiltering a lat-long for image-based lighting, run as a process:
//   cmgen -q --format=exr --size=N --no-mirror --ibl-samples=S --ibl-ld=DIR in.exr
// (every other option its default, --ibl-min-lod-size=16 among them). It writes faces of N
// down to 16 x 16, level m of M at perceptual roughness r_m = 1 - sqrt(1 - m / (M - 1))
// (Filament's lodToPerceptualRoughness, the inverse of lod = r (2 - r)) with alpha = r^2.
// Each level's six files are moved into our face order and orientation as learnt for its
// --no-mirror --extract cube (learnPeer; docs/peers.md: px nx py ny pz nz = our -X +X +Y -Y +Z
// -Z, each flipped left-right), on the grid learnt there, never resampled.
struct CmgenIbl {
    std::vector<EnvMap> levels;     // level m: faces of N >> m, our conventions, cmgen's grid
    std::vector<double> roughness;  // r_m
    std::string options;            // the options given, as the tables name them
    double seconds = 0, cpuSeconds = 0;  // the process: start, reading the EXR, all levels, writing
};
// `latlong` is written as it is (a float ZIP OpenEXR, no tags: cmgen reads the texels as a
// lat-long on the cell grid, peerInputGrid). Error(Unsupported) when cmgen is not installed.
CmgenIbl runCmgenIbl(const Image& latlong, int size, int samples);

// cmgen's order-2 SH of a lat-long: `cmgen -q --sh=3 --sh-window=no --sh-output=FILE in.exr`
// (no window, as projectSh has none), its text read back and turned into libenvmap's basis and
// frame: cmgen's basis has the Condon-Shortley phase and its default (mirrored) frame, so ours
// are condonShortleyPhase of its coefficients (ibl.h; measured in tests/cli/test_ibl.cpp).
struct CmgenSh {
    ShCoefficients radiance;  // libenvmap's basis and frame, L_lm
    std::string options;
    double seconds = 0;
};
CmgenSh runCmgenSh(const Image& latlong);

// cmgen's level rule: r_m of level m of `count` levels (0 for a single level).
double cmgenLevelRoughness(int m, int count);

}  // namespace envmap::bench
