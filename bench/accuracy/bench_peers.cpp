// Peers of `envmap-bench accuracy`: exrenvmap (OpenEXR), ffmpeg's v360 filter, cmgen
// (Filament), each run as a process on files when it is on PATH.
//
// Nothing about a peer's face order, face orientation, lat-long centre or texel grid is
// assumed. For every conversion from -> to, the peer is first fed a map whose texels hold
// their own direction (in our conventions); what it writes then says, per output texel, which
// of our directions it put there. Each output "slot" (a face's square in a strip, a face
// file, the whole lat-long) is matched against every face of our format under every index
// transform that moves texels without resampling (the 8 symmetries of a square; for a
// lat-long the 4 flips times quarter-turn shifts of longitude) on both texel grids, and the
// best fit is kept if it is exact to a fraction of a texel. Benchmark outputs are then moved
// through that fit into an EnvMap in our conventions on the peer's own texel grid, never
// resampled: the benchmark scores each output against the truth on that grid (bench_score.h).
//
// Inputs other than lat-long are packed with the peer's own output convention for that format
// (learnt from a lat-long -> format run first), so one learning serves both directions.
// docs/peers.md records what was learnt.
#include "bench_peers.h"

#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/io.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/sphere.h>

#include <fcntl.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>

namespace envmap::bench {

namespace {

namespace fs = std::filesystem;

// ---- processes ---------------------------------------------------------------------------

std::string findOnPath(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::stringstream ss(path ? path : "/usr/local/bin:/usr/bin:/bin");
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        if (dir.empty()) continue;
        const std::string p = dir + "/" + name;
        if (::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) return p;
    }
    return "";
}

std::string exeOf(const std::string& peer) {
    if (peer == "exrenvmap") return findOnPath("exrenvmap");
    if (peer == "ffmpeg-v360") return findOnPath("ffmpeg");
    if (peer == "cmgen") return findOnPath("cmgen");
    return "";
}

// CPUs this process may run on.
std::vector<int> allowedCpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::vector<int> cpus;
    if (::sched_getaffinity(0, sizeof set, &set) == 0)
        for (int c = 0; c < CPU_SETSIZE; ++c)
            if (CPU_ISSET(c, &set)) cpus.push_back(c);
    if (cpus.empty()) cpus.push_back(0);
    return cpus;
}

struct ProcResult {
    int code = -1;            // exit status, 128 + signal when killed
    double wall = 0, cpu = 0;  // seconds; cpu = user + system of the child
};

// Runs argv[0] (an absolute path) with stdout and stderr into `log`, stdin from /dev/null,
// restricted to the first `cores` allowed CPUs when cores > 0.
ProcResult runProcess(const std::vector<std::string>& args, const std::string& log, int cores) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    cpu_set_t set;
    CPU_ZERO(&set);
    const bool pin = cores > 0;
    if (pin) {
        const std::vector<int> cpus = allowedCpus();
        for (int i = 0; i < cores && i < int(cpus.size()); ++i) CPU_SET(cpus[std::size_t(i)], &set);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(Error::Kind::Internal, "cannot start " + args[0] + ": fork failed");
    if (pid == 0) {  // only async-signal-safe calls until exec
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
        }
        const int in = ::open("/dev/null", O_RDONLY);
        if (in >= 0) ::dup2(in, 0);
        if (pin) ::sched_setaffinity(0, sizeof set, &set);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    int status = 0;
    struct rusage ru {};
    while (::wait4(pid, &status, 0, &ru) < 0)
        if (errno != EINTR) throw Error(Error::Kind::Internal, "lost the process of " + args[0]);
    ProcResult r;
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    return r;
}

std::string tail(const std::string& path, std::size_t n = 400) {
    std::ifstream f(path);
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (s.size() > n) s = "..." + s.substr(s.size() - n);
    for (char& c : s)
        if (c == '\n') c = ' ';
    return s;
}

class TempDir {
public:
    TempDir() {
        std::string t = (fs::temp_directory_path() / "envmap-peers-XXXXXX").string();
        if (!::mkdtemp(t.data())) throw Error(Error::Kind::Output, "cannot create a temporary folder under " + fs::temp_directory_path().string());
        path_ = t;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string operator/(const std::string& name) const { return (path_ / name).string(); }

private:
    fs::path path_;
};

// ---- how a peer's files hold a format ------------------------------------------------------

struct Slot {
    int file = 0, x0 = 0, y0 = 0;
};
struct Packing {
    std::vector<std::array<int, 2>> files;  // width, height of each file
    std::vector<Slot> slots;                // one per face, in the peer's order
    int w = 0, h = 0;                       // slot size (= our face size)
};

const char* kCmgenFaces[6] = {"px", "nx", "py", "ny", "pz", "nz"};

Packing packingOf(const std::string& peer, Format f, int size) {
    const FaceDims d = faceDims(f, size);
    Packing p;
    p.w = d.width;
    p.h = d.height;
    if (f != Format::Cube) {
        p.files.push_back({d.width, d.height});
        p.slots.push_back({});
        return p;
    }
    const int n = d.width;
    if (peer == "exrenvmap") {  // one N x 6N strip
        p.files.push_back({n, 6 * n});
        for (int k = 0; k < 6; ++k) p.slots.push_back({0, 0, k * n});
    } else if (peer == "ffmpeg-v360") {  // c6x1: one 6N x N strip
        p.files.push_back({6 * n, n});
        for (int k = 0; k < 6; ++k) p.slots.push_back({0, k * n, 0});
    } else {  // cmgen --extract: px nx py ny pz nz files
        for (int k = 0; k < 6; ++k) {
            p.files.push_back({n, n});
            p.slots.push_back({k, 0, 0});
        }
    }
    return p;
}

// An index transform from a slot texel (x, y) to texel (x', y') of our face `face`.
struct Orient {
    int face = 0;
    bool transpose = false, flipX = false, flipY = false;
    int shift = 0;  // lat-long: longitude shift in quarters of the width
};

inline void applyOrient(const Orient& o, int x, int y, int w, int h, int& ox, int& oy) {
    int a = x, b = y;
    if (o.transpose) std::swap(a, b);
    if (o.flipX) a = w - 1 - a;
    if (o.flipY) b = h - 1 - b;
    if (o.shift) a = (a + o.shift * (w / 4)) % w;
    ox = a;
    oy = b;
}

std::vector<Orient> orientCandidates(Format f, int w) {
    std::vector<Orient> c;
    for (int face = 0; face < faceCount(f); ++face)
        for (int t = 0; t < (f == Format::LatLong ? 1 : 2); ++t)
            for (int fx = 0; fx < 2; ++fx)
                for (int fy = 0; fy < 2; ++fy)
                    for (int s = 0; s < (f == Format::LatLong && w % 4 == 0 ? 4 : 1); ++s)
                        c.push_back({face, t == 1, fx == 1, fy == 1, s});
    return c;
}

std::string describeOrient(Format f, const Orient& o) {
    std::string s = f == Format::Cube ? "our " + std::string(cube::faceName(o.face)) : std::string(toString(f));
    std::vector<std::string> ops;
    if (o.transpose) ops.push_back("transposed");
    if (o.flipX) ops.push_back("flipped left-right");
    if (o.flipY) ops.push_back("flipped top-bottom");
    if (o.shift) ops.push_back("longitude shifted by " + std::to_string(90 * o.shift) + " degrees");
    if (ops.empty()) ops.push_back("as is");
    for (std::size_t i = 0; i < ops.size(); ++i) s += (i ? ", " : " ") + ops[i];
    return s;
}

// Angular size of one output texel near the middle of a face, for residuals in texels.
double texelPitch(Format f, int w) {
    return visit(f, [&](auto m) { return decltype(m)::centreTexelAngle(w); });
}

// ---- values in files ---------------------------------------------------------------------

// Values go to a peer as lo + (hi - lo) * stored; raw means lo = 0, hi = 1.
struct Encoding {
    bool unit = false;
    double lo = 0, hi = 1;
    float enc(float v) const { return unit ? float((v - lo) / (hi - lo)) : v; }
    float dec(float v) const { return unit ? float(lo + (hi - lo) * v) : v; }
};

// The peer's files for map m (format f) packed per `orients` (identity for a lat-long).
std::vector<Image> packInput(const EnvMap& m, const Packing& p, const std::vector<Orient>& orients, const Encoding& e) {
    std::vector<Image> files;
    for (const auto& fs : p.files) files.emplace_back(fs[0], fs[1], 3);
    for (std::size_t s = 0; s < p.slots.size(); ++s) {
        const Slot& sl = p.slots[s];
        const Orient o = s < orients.size() ? orients[s] : Orient{};
        const ConstImageView src = m.face(o.face);
        for (int y = 0; y < p.h; ++y)
            for (int x = 0; x < p.w; ++x) {
                int ox, oy;
                applyOrient(o, x, y, p.w, p.h, ox, oy);
                const float* v = src.at(ox, oy);
                float* d = files[std::size_t(sl.file)].at(sl.x0 + x, sl.y0 + y);
                for (int c = 0; c < 3; ++c) d[c] = e.enc(v[std::min(c, src.channels - 1)]);
            }
    }
    return files;
}

// Moves the peer's texels into an EnvMap of format f in our face order and orientation.
EnvMap unpackOutput(const std::vector<Image>& files, const Packing& p, const std::vector<Orient>& orients, Format f,
                    int size, Grid g, const Encoding& e) {
    EnvMap m(f, size, 3, g);
    for (std::size_t s = 0; s < p.slots.size(); ++s) {
        const Slot& sl = p.slots[s];
        const Orient& o = orients[s];
        const ImageView dst = m.face(o.face);
        const Image& img = files[std::size_t(sl.file)];
        for (int y = 0; y < p.h; ++y)
            for (int x = 0; x < p.w; ++x) {
                int ox, oy;
                applyOrient(o, x, y, p.w, p.h, ox, oy);
                const float* v = img.at(sl.x0 + x, sl.y0 + y);
                float* d = dst.at(ox, oy);
                for (int c = 0; c < 3; ++c) d[c] = e.dec(v[std::min(c, img.channels() - 1)]);
            }
    }
    return m;
}

// ---- running a peer ----------------------------------------------------------------------

// One way of running a peer: its default settings, or a named non-default one.
struct Variant {
    std::string filter;  // the peer's filter as its options name it: v360's interp, exrenvmap's -f
    int threads = 1;     // threads it may use
    int cores = 0;       // > 0: pinned to that many CPUs
    std::string label;   // the table's name: the options given, "(default)" where they are the peer's own
};

int allCores() { return int(allowedCpus().size()); }

std::vector<Variant> variantsOf(const std::string& peer) {
    const int n = allCores();
    std::vector<Variant> v;
    if (peer == "exrenvmap") {
        // Its defaults (exrenvmap -h): a 5 x 5 sampled filter of radius 1 ("-f 1 5"), ZIP output;
        // and point sampling ("-f 1 1", a single sample per texel), its sharpest. It has no
        // threads.
        v.push_back({"1 5", 1, 1, "-f 1 5 -z zip (default)"});
        v.push_back({"1 1", 1, 1, "-f 1 1 -z zip"});
    } else if (peer == "ffmpeg-v360") {
        // interp: line (bilinear) is v360's default; -pix_fmt gbrpf32le is needed for a float
        // EXR output (else it writes 16-bit integers).
        for (const char* i : {"line", "near", "cubic", "lanc"}) {
            const std::string label = std::string("interp=") + i + (std::string(i) == "line" ? " (default)" : "");
            if (n > 1) v.push_back({i, n, 0, label});
            v.push_back({i, 1, 1, label});
        }
    } else if (peer == "cmgen") {
        // --extract has no filter option: its box filter over Hammersley samples is the only
        // setting. Filament's JobSystem starts a thread per core and has no option for fewer:
        // the single-thread row pins the process to one CPU.
        if (n > 1) v.push_back({"box", n, 0, "--extract (default; no filter option)"});
        v.push_back({"box", 1, 1, "--extract (default; no filter option)"});
    }
    return v;
}

bool peerSupports(const std::string& peer, Format from, Format to, int size) {
    if (from == to) return false;
    if (peer == "exrenvmap")
        return (from == Format::LatLong && to == Format::Cube) || (from == Format::Cube && to == Format::LatLong);
    if (peer == "ffmpeg-v360") {
        auto ok = [](Format f) { return f == Format::LatLong || f == Format::Cube || f == Format::Sphere; };
        return ok(from) && ok(to);
    }
    if (peer == "cmgen")  // equirect -> cube faces; --size takes powers of two
        return from == Format::LatLong && to == Format::Cube && size > 0 && (size & (size - 1)) == 0;
    return false;
}

const char* v360Name(Format f) { return f == Format::LatLong ? "e" : f == Format::Cube ? "c6x1" : "ball"; }

// Writes the input files, returns the path to pass.
std::string writeInput(const std::string& peer, const std::vector<Image>& files, Format from, const TempDir& dir) {
    const std::string in = dir / "in.exr";
    std::vector<std::pair<std::string, std::string>> attrs;
    if (peer == "exrenvmap")  // OpenEXR's envmap attribute (OIIO writes it from textureformat)
        attrs.emplace_back("textureformat", from == Format::Cube ? "CubeFace Environment" : "LatLong Environment");
    writeImage(files.at(0), in, {}, attrs);
    return in;
}

std::vector<std::string> commandOf(const std::string& peer, const std::string& exe, Format from, Format to, int size,
                                   const Variant& v, const std::string& in, const TempDir& dir) {
    const FaceDims d = faceDims(to, size);
    if (peer == "exrenvmap") {
        std::vector<std::string> c{exe, from == Format::Cube ? "-ci" : "-li", to == Format::Cube ? "-c" : "-l", "-w",
                                   std::to_string(d.width)};
        if (v.filter != "1 5") {  // the default filter is given as no option at all
            const auto space = v.filter.find(' ');
            c.insert(c.end(), {"-f", v.filter.substr(0, space), v.filter.substr(space + 1)});
        }
        c.insert(c.end(), {in, dir / "out.exr"});
        return c;
    }
    if (peer == "ffmpeg-v360") {
        const Packing p = packingOf(peer, to, size);
        const std::string t = std::to_string(v.threads);
        std::ostringstream vf;
        vf << "v360=input=" << v360Name(from) << ":output=" << v360Name(to) << ":interp=" << v.filter
           << ":w=" << p.files[0][0] << ":h=" << p.files[0][1];
        return {exe, "-hide_banner", "-nostdin", "-loglevel", "error", "-y", "-threads", t, "-i", in,
                "-filter_threads", t, "-vf", vf.str(), "-pix_fmt", "gbrpf32le", "-frames:v", "1", "-update", "1",
                dir / "out.exr"};
    }
    // --format=exr: an HDR output (its default is PNG); --no-mirror: the faces as they are (the
    // learnt orientation would absorb a mirror too).
    return {exe, "-q", "--format=exr", "--size=" + std::to_string(d.width), "--no-mirror", "--extract=" + (dir / "cm"), in};
}

std::vector<std::string> outputsOf(const std::string& peer, Format to, const TempDir& dir) {
    if (peer != "cmgen") return {dir / "out.exr"};
    std::vector<std::string> v;
    if (to == Format::Cube)
        for (const char* f : kCmgenFaces) v.push_back(dir / ("cm/in/" + std::string(f) + ".exr"));
    return v;
}

struct Outcome {
    std::vector<Image> files;
    std::vector<double> wall, cpu;
};

// Runs the peer as budgetedRuns says (bench_peers.h) and reads what the last run wrote.
Outcome execute(const std::string& peer, Format from, Format to, int size, const Variant& v,
                const std::vector<Image>& input, int runs, double budget = 1e300) {
    const std::string exe = exeOf(peer);
    if (exe.empty()) throw Error(Error::Kind::Unsupported, peer + " is not installed");
    TempDir dir;
    const std::string in = writeInput(peer, input, from, dir);
    const std::vector<std::string> cmd = commandOf(peer, exe, from, to, size, v, in, dir);
    const std::vector<std::string> outs = outputsOf(peer, to, dir);
    Outcome o;
    ProcResult r;
    budgetedRuns(
        runs, budget,
        [&] {
            for (const auto& f : outs) {
                std::error_code ec;
                fs::remove(f, ec);
            }
            r = runProcess(cmd, dir / "log.txt", v.cores);
            if (r.code != 0)
                throw Error(Error::Kind::Output, peer + " failed (exit " + std::to_string(r.code) + "): " + tail(dir / "log.txt"));
            for (const auto& f : outs)
                if (!fs::exists(f)) throw Error(Error::Kind::Output, peer + " wrote no " + f + ": " + tail(dir / "log.txt"));
            return r.wall;
        },
        [&] {
            o.wall.push_back(r.wall);
            o.cpu.push_back(r.cpu);
        });
    const Packing p = packingOf(peer, to, size);
    for (std::size_t k = 0; k < outs.size(); ++k) {
        Image img = readImage(outs[k]);
        if (img.width() != p.files[k][0] || img.height() != p.files[k][1])
            throw Error(Error::Kind::Output, peer + " wrote a " + std::to_string(img.width()) + "x" +
                                                 std::to_string(img.height()) + " image, expected " +
                                                 std::to_string(p.files[k][0]) + "x" + std::to_string(p.files[k][1]));
        o.files.push_back(std::move(img));
    }
    return o;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

// ---- learning ----------------------------------------------------------------------------

struct Learnt {
    PeerConvention info;
    std::vector<Orient> orients;  // per output slot
    bool unit = false;            // directions (and data) go in as values in [0,1]
};

struct Probe {
    bool negatives = true, aboveOne = true, beyondHalf = true;
    std::string text;
};

// A constant lat-long of (-0.5, 2, 1e5) through the peer's lat-long -> cube: what survives.
Probe probeHdr(const std::string& peer) {
    static std::mutex mu;
    static std::map<std::string, Probe> cache;
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = cache.find(peer); it != cache.end()) return it->second;
    const float val[3] = {-0.5f, 2.0f, 1e5f};
    EnvMap m(Format::LatLong, 64, 3);
    for (std::size_t i = 0; i < m.storage().pixels().size(); ++i) m.storage().pixels()[i] = val[i % 3];
    const Packing pin = packingOf(peer, Format::LatLong, 64);
    const Outcome o = execute(peer, Format::LatLong, Format::Cube, 16, variantsOf(peer).front(),
                              packInput(m, pin, {}, {}), 0);
    std::vector<double> ch[3];
    for (const Image& img : o.files)
        for (std::size_t i = 0; i < img.pixels().size(); ++i)
            ch[i % std::size_t(img.channels())].push_back(img.pixels()[i]);
    Probe p;
    const double r[3] = {median(ch[0]), median(ch[1]), median(ch[2])};
    p.negatives = r[0] < -0.45;
    p.aboveOne = r[1] > 1.9;
    p.beyondHalf = std::isfinite(r[2]) && r[2] > 9e4;
    std::ostringstream os;
    os << "(-0.5, 2, 1e5) -> (" << r[0] << ", " << r[1] << ", " << r[2] << ")";
    p.text = os.str();
    cache[peer] = p;
    return p;
}

// Our texel directions of a map (format f, face size w x h) on grid g.
Vec3d ourDirection(Format f, int face, int x, int y, int w, int h, Grid g) {
    return faceToDirection(f, face, gridCentre<double>(g, x, w), gridCentre<double>(g, y, h));
}

double angleBetween(const Vec3d& a, const Vec3d& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Direction map: every texel holds its own centre direction.
EnvMap directionMap(Format f, int size) {
    EnvMap m(f, size, 3, Grid::Cell);
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d d = ourDirection(f, face, x, y, m.faceWidth(), m.faceHeight(), Grid::Cell);
                float* p = m.face(face).at(x, y);
                for (int c = 0; c < 3; ++c) p[c] = float(d[c]);
            }
    return m;
}

int learnSize(Format f, bool output) {
    // Inputs fine, outputs coarse: the peer's interpolation error stays far below an output texel.
    if (f == Format::Cube) return output ? 16 : 256;
    if (f == Format::LatLong) return output ? 64 : 1024;
    return output ? 32 : 512;
}

std::recursive_mutex gLearn;  // held while learning; learning a cube or sphere input recurses
std::map<std::string, Learnt> gLearnt;

const Learnt& learnCached(const std::string& peer, Format from, Format to);

Learnt learnImpl(const std::string& peer, Format from, Format to) {
    Learnt L;
    L.info.peer = peer;
    L.info.from = from;
    L.info.to = to;
    const int outSize = learnSize(to, true), inSize = learnSize(from, false);
    if (!peerSupports(peer, from, to, outSize)) {
        L.info.error = peer + " does not convert " + std::string(toString(from)) + " to " + std::string(toString(to));
        return L;
    }
    const Probe probe = probeHdr(peer);
    L.unit = !(probe.negatives && probe.aboveOne);
    L.info.hdr = probe.text;
    L.info.encoding = L.unit ? "0.5+0.5d" : "raw";
    Encoding e;
    if (L.unit) {
        e.unit = true;
        e.lo = -1;
        e.hi = 1;
    }
    // The input, packed the way this peer writes `from` (a lat-long goes as it is).
    std::vector<Orient> inOrients;
    if (from != Format::LatLong) {
        const Learnt& in = learnCached(peer, Format::LatLong, from);
        if (!in.info.ok) {
            L.info.error = "cannot pack its " + std::string(toString(from)) + " input: " + in.info.error;
            return L;
        }
        inOrients = in.orients;
    }
    const EnvMap dm = directionMap(from, inSize);
    const Packing pin = packingOf(peer, from, inSize), pout = packingOf(peer, to, outSize);
    Variant v = variantsOf(peer).front();
    for (const Variant& c : variantsOf(peer))
        if (c.filter == "line") v = c;
    const Outcome o = execute(peer, from, to, outSize, v, packInput(dm, pin, inOrients, e), 0);

    // Decoded, normalised peer directions per slot; invalid texels (outside a disk, zero) are NaN.
    const int w = pout.w, h = pout.h;
    std::vector<std::vector<Vec3d>> got(pout.slots.size(), std::vector<Vec3d>(std::size_t(w) * std::size_t(h)));
    for (std::size_t s = 0; s < pout.slots.size(); ++s)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Slot& sl = pout.slots[s];
                const float* p = o.files[std::size_t(sl.file)].at(sl.x0 + x, sl.y0 + y);
                Vec3d d(e.dec(p[0]), e.dec(p[1]), e.dec(p[2]));
                const double len = glm::length(d);
                got[s][std::size_t(y) * std::size_t(w) + std::size_t(x)] =
                    std::isfinite(len) && std::abs(len - 1) < 0.2 ? d / len : Vec3d(std::nan(""));
            }
    // Texels whose direction is well defined on our side (inside the disk, away from the
    // sphere map's singular rim).
    // A sphere-map input is singular at its rim (-Z): directions near -Z come back blurred
    // over a wide angle whatever the conventions, so they do not take part.
    auto usable = [&](int face, int x, int y, Grid g) {
        if (from == Format::Sphere && ourDirection(to, face, x, y, w, h, g).z < -0.8) return false;
        if (to != Format::Sphere) return true;
        const Vec2d q = sphere::toDisk(gridCentre<double>(g, x, w), gridCentre<double>(g, y, h));
        return q.x * q.x + q.y * q.y < 0.81;
    };
    const double pitch = texelPitch(to, w);
    const std::vector<Orient> cands = orientCandidates(to, w);
    double bestTotal = 1e300;
    for (Grid g : {Grid::Cell, Grid::Node}) {
        std::vector<Orient> chosen;
        std::vector<double> means;
        double total = 0;
        for (std::size_t s = 0; s < pout.slots.size(); ++s) {
            double best = 1e300;
            Orient bo;
            for (const Orient& c : cands) {
                double sum = 0;
                int n = 0;
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        const Vec3d& d = got[s][std::size_t(y) * std::size_t(w) + std::size_t(x)];
                        if (std::isnan(d.x)) continue;
                        int ox, oy;
                        applyOrient(c, x, y, w, h, ox, oy);
                        if (!usable(c.face, ox, oy, g)) continue;
                        sum += angleBetween(d, ourDirection(to, c.face, ox, oy, w, h, g));
                        ++n;
                    }
                const double mean = n ? sum / n : 1e300;
                if (mean < best) {
                    best = mean;
                    bo = c;
                }
            }
            chosen.push_back(bo);
            means.push_back(best);
            total += best;
        }
        if (total >= bestTotal) continue;
        bestTotal = total;
        L.orients = chosen;
        L.info.grid = g;
        L.info.meanResidual = total / double(pout.slots.size()) / pitch;
    }
    // Max residual of the chosen fit, and a check that it is a permutation of our faces.
    std::vector<int> used(std::size_t(faceCount(to)), 0);
    double maxRes = 0;
    L.info.faces.clear();
    for (std::size_t s = 0; s < pout.slots.size(); ++s) {
        const Orient& c = L.orients[s];
        ++used[std::size_t(c.face)];
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec3d& d = got[s][std::size_t(y) * std::size_t(w) + std::size_t(x)];
                if (std::isnan(d.x)) continue;
                int ox, oy;
                applyOrient(c, x, y, w, h, ox, oy);
                if (!usable(c.face, ox, oy, L.info.grid)) continue;
                maxRes = std::max(maxRes, angleBetween(d, ourDirection(to, c.face, ox, oy, w, h, L.info.grid)));
            }
        std::string slotName = peer == "cmgen" && to == Format::Cube ? std::string(kCmgenFaces[s]) + ".exr"
                               : pout.slots.size() > 1                 ? "slot " + std::to_string(s)
                                                                       : std::string("image");
        L.info.faces.push_back(slotName + " = " + describeOrient(to, c));
    }
    L.info.maxResidual = maxRes / pitch;
    for (int u : used)
        if (u != 1) {
            L.info.error = "the best fit is not a permutation of our faces";
            return L;
        }
    // Exact to a fraction of a texel: the other grid would be half a texel off at the edges.
    if (L.info.meanResidual > 0.1 || L.info.maxResidual > 0.5) {
        std::ostringstream os;
        os << "no index transform fits its output (mean residual " << L.info.meanResidual << ", max "
           << L.info.maxResidual << " texels)";
        L.info.error = os.str();
        return L;
    }
    L.info.ok = true;
    return L;
}

const Learnt& learnCached(const std::string& peer, Format from, Format to) {
    std::lock_guard<std::recursive_mutex> lock(gLearn);
    const std::string key = peer + ":" + std::string(toString(from)) + ":" + std::string(toString(to));
    auto it = gLearnt.find(key);
    if (it != gLearnt.end()) return it->second;
    Learnt L;
    try {
        L = learnImpl(peer, from, to);
    } catch (const Error& e) {
        L.info.peer = peer;
        L.info.from = from;
        L.info.to = to;
        L.info.error = e.what();
    }
    return gLearnt[key] = std::move(L);
}

}  // namespace

std::string PeerConvention::describe() const {
    std::ostringstream os;
    os << peer << " " << toString(from) << " -> " << toString(to) << ": ";
    if (!ok) {
        os << "not learnt: " << error;
        return os.str();
    }
    os << "output grid " << toString(grid) << "; ";
    for (std::size_t i = 0; i < faces.size(); ++i) os << (i ? "; " : "") << faces[i];
    os << "; residual mean " << meanResidual << " max " << maxResidual << " texels; directions fed " << encoding
       << "; HDR probe " << hdr;
    return os.str();
}

namespace {

std::string envmapExe() {
    if (const char* e = std::getenv("ENVMAP_CLI"); e && *e) return e;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path beside = self.parent_path() / "envmap";
        if (::access(beside.c_str(), X_OK) == 0) return beside.string();
    }
    return findOnPath("envmap");
}

}  // namespace

PeerRun runEnvmapCli(const EnvMap& src, Format to, int size, Filter filter, int threads, int runs, double budget,
                     const std::string& exe) {
    const std::string bin = exe.empty() ? envmapExe() : exe;
    if (bin.empty() || ::access(bin.c_str(), X_OK) != 0)
        throw Error(Error::Kind::Unsupported, "the envmap CLI was not found (set ENVMAP_CLI)");
    TempDir dir;
    const std::string in = dir / "in.exr", out = dir / "out.exr";
    writeEnvMap(src, in);  // float, tagged with its format, layout and grid: read back exactly
    const int n = threads > 0 ? threads : allCores();
    const std::vector<std::string> cmd{bin,          "convert", in,       out, "--to", std::string(toString(to)), "--size",
                                       std::to_string(size), "--filter", std::string(toString(filter)), "--threads",
                                       std::to_string(n), "--quiet"};
    std::vector<double> wall, cpu;
    ProcResult r;
    budgetedRuns(
        std::max(0, runs), budget,
        [&] {
            std::error_code ec;
            fs::remove(out, ec);
            r = runProcess(cmd, dir / "log.txt", 0);
            if (r.code != 0)
                throw Error(Error::Kind::Output, "envmap convert failed (exit " + std::to_string(r.code) + "): " + tail(dir / "log.txt"));
            return r.wall;
        },
        [&] {
            wall.push_back(r.wall);
            cpu.push_back(r.cpu);
        });
    PeerRun pr;
    pr.peer = "envmap";
    pr.filter = std::string(toString(filter)) + (filter == Filter::Bilinear ? " (default)" : "");
    pr.threads = n;
    pr.seconds = median(wall);
    pr.cpuSeconds = median(cpu);
    pr.runs = int(wall.size());
    pr.output = readEnvMap(out);
    std::ostringstream note;
    note << toString(pr.output.grid()) << " grid, " << toString(pr.output.layout())
         << " layout (the CLI's choice for .exr); float output, ZIP (its defaults); cpu/wall " << std::setprecision(2)
         << (pr.seconds > 0 ? pr.cpuSeconds / pr.seconds : 0.0) << "; time includes process start and EXR I/O";
    pr.note = note.str();
    return pr;
}

std::vector<std::string> installedPeers() {
    std::vector<std::string> v;
    for (const char* p : {"exrenvmap", "ffmpeg-v360", "cmgen"})
        if (!exeOf(p).empty()) v.push_back(p);
    return v;
}

std::size_t peerCaseCount(Format from, Format to, int size) {
    std::size_t n = 0;
    for (const std::string& peer : installedPeers())
        if (peerSupports(peer, from, to, size)) n += variantsOf(peer).size();
    return n;
}

PeerConvention learnPeer(const std::string& peer, Format from, Format to) {
    return learnCached(peer, from, to).info;
}

Grid peerInputGrid(const std::string& peer, Format from) {
    if (peer == "exrenvmap") return Grid::Node;
    if (peer == "ffmpeg-v360") return from == Format::LatLong ? Grid::Node : Grid::Cell;
    return Grid::Cell;
}

std::vector<PeerRun> runPeers(const EnvMap& given, Format to, int size, int runs, const std::vector<std::string>& only,
                              double budget, const std::function<EnvMap(Grid)>& sourceOn) {
    std::vector<PeerRun> out;
    const Format from = given.format();
    for (const std::string& peer : installedPeers()) {
        if (!only.empty() && std::find(only.begin(), only.end(), peer) == only.end()) continue;
        if (!peerSupports(peer, from, to, size)) continue;
        EnvMap onGrid;
        const bool regrid = sourceOn && peerInputGrid(peer, from) != given.grid();
        if (regrid) onGrid = sourceOn(peerInputGrid(peer, from));
        const EnvMap& src = regrid ? onGrid : given;
        try {
            const Learnt& L = learnCached(peer, from, to);
            if (!L.info.ok) throw Error(Error::Kind::Unsupported, L.info.error);
            std::vector<Orient> inOrients;
            if (from != Format::LatLong) {
                const Learnt& in = learnCached(peer, Format::LatLong, from);
                if (!in.info.ok) throw Error(Error::Kind::Unsupported, in.info.error);
                inOrients = in.orients;
            }
            // Data: as it is, or scaled into [0,1] for a peer that clips (ffmpeg's v360 has no
            // float path: it runs on 16-bit integers).
            Encoding e;
            const Probe probe = probeHdr(peer);
            if (!(probe.negatives && probe.aboveOne)) {
                const auto [mn, mx] = std::minmax_element(src.storage().pixels().begin(), src.storage().pixels().end());
                e.unit = true;
                e.lo = std::min(0.0, double(*mn));
                e.hi = std::max(e.lo + 1e-30, double(*mx));
            }
            const Packing pin = packingOf(peer, from, src.size()), pout = packingOf(peer, to, size);
            const std::vector<Image> input = packInput(src, pin, inOrients, e);
            for (const Variant& v : variantsOf(peer)) {
                Outcome o = execute(peer, from, to, size, v, input, std::max(0, runs), budget);
                PeerRun r;
                r.peer = peer;
                r.filter = v.label;
                r.threads = v.threads;
                r.seconds = median(o.wall);
                r.runs = int(o.wall.size());
                r.cpuSeconds = median(o.cpu);
                r.output = unpackOutput(o.files, pout, L.orients, to, size, L.info.grid, e);
                std::ostringstream note;
                note << toString(r.output.grid()) << " grid; ";
                note << "input on the " << toString(src.grid()) << " grid; ";
                if (e.unit) {
                    std::ostringstream hi;
                    hi << e.hi;
                    note << "clips to [0,1] (" << probe.text << "): data scaled by 1/" << hi.str() << " and back; ";
                } else if (!probe.beyondHalf) {
                    note << "HDR beyond 65504 lost (" << probe.text << "); ";
                }
                if (peer == "ffmpeg-v360") note << "16-bit integer pipeline, -pix_fmt gbrpf32le; ";
                if (peer == "exrenvmap" || peer == "cmgen") note << "half-float output; ";
                note << "cpu/wall " << std::setprecision(2) << (r.seconds > 0 ? r.cpuSeconds / r.seconds : 0.0)
                     << "; time includes process start and EXR I/O";
                r.note = note.str();
                out.push_back(std::move(r));
            }
        } catch (const Error& err) {
            std::cerr << "envmap-bench: peer " << peer << " skipped for " << toString(from) << " -> " << toString(to)
                      << " at size " << size << ": " << err.what() << "\n";
        }
    }
    return out;
}

// ---- cmgen's prefiltered IBL ----------------------------------------------------------------

double cmgenLevelRoughness(int m, int count) {
    return m == 0 || count < 2 ? 0.0 : 1.0 - std::sqrt(1.0 - double(m) / double(count - 1));
}

CmgenIbl runCmgenIbl(const Image& latlong, int size, int samples) {
    const std::string exe = exeOf("cmgen");
    if (exe.empty()) throw Error(Error::Kind::Unsupported, "cmgen is not installed");
    if (size < 16 || (size & (size - 1)) != 0)
        throw Error(Error::Kind::Usage, "cmgen's --size must be a power of two of at least 16, not " + std::to_string(size));
    const Learnt& L = learnCached("cmgen", Format::LatLong, Format::Cube);
    if (!L.info.ok) throw Error(Error::Kind::Unsupported, "cmgen's cube faces: " + L.info.error);
    TempDir dir;
    const std::string in = dir / "in.exr";
    writeImage(latlong, in);
    CmgenIbl r;
    r.options = "-q --format=exr --size=" + std::to_string(size) + " --no-mirror --ibl-samples=" + std::to_string(samples) +
                " --ibl-ld=DIR";
    const std::vector<std::string> cmd{exe, "-q", "--format=exr", "--size=" + std::to_string(size), "--no-mirror",
                                       "--ibl-samples=" + std::to_string(samples), "--ibl-ld=" + (dir / "ld"), in};
    fs::create_directories(dir / "ld");
    const ProcResult pr = runProcess(cmd, dir / "log.txt", 0);
    if (pr.code != 0) throw Error(Error::Kind::Output, "cmgen failed (exit " + std::to_string(pr.code) + "): " + tail(dir / "log.txt"));
    r.seconds = pr.wall;
    r.cpuSeconds = pr.cpu;
    // Its levels: m0 .. m(M-1), from `size` down to 16.
    int count = 0;
    while (fs::exists(dir / ("ld/in/m" + std::to_string(count) + "_px.exr"))) ++count;
    if (count == 0) throw Error(Error::Kind::Output, "cmgen wrote no level under --ibl-ld: " + tail(dir / "log.txt"));
    for (int m = 0; m < count; ++m) {
        const int n = size >> m;
        std::vector<Image> files;
        for (const char* f : kCmgenFaces) {
            Image img = readImage(dir / ("ld/in/m" + std::to_string(m) + "_" + f + ".exr"));
            if (img.width() != n || img.height() != n)
                throw Error(Error::Kind::Output, "cmgen's level " + std::to_string(m) + " is " + std::to_string(img.width()) +
                                                     "x" + std::to_string(img.height()) + ", expected " + std::to_string(n));
            files.push_back(std::move(img));
        }
        r.levels.push_back(unpackOutput(files, packingOf("cmgen", Format::Cube, n), L.orients, Format::Cube, n, L.info.grid, {}));
        r.roughness.push_back(cmgenLevelRoughness(m, count));
    }
    return r;
}

CmgenSh runCmgenSh(const Image& latlong) {
    const std::string exe = exeOf("cmgen");
    if (exe.empty()) throw Error(Error::Kind::Unsupported, "cmgen is not installed");
    TempDir dir;
    const std::string in = dir / "in.exr", txt = dir / "sh.txt";
    writeImage(latlong, in);
    CmgenSh r;
    r.options = "-q --sh=3 --sh-window=no --sh-output=FILE";
    const ProcResult pr = runProcess({exe, "-q", "--sh=3", "--sh-window=no", "--sh-output=" + txt, in}, dir / "log.txt", 0);
    if (pr.code != 0) throw Error(Error::Kind::Output, "cmgen failed (exit " + std::to_string(pr.code) + "): " + tail(dir / "log.txt"));
    r.seconds = pr.wall;
    // Lines "( r, g, b); // Llm", in the order of index l (l + 1) + m.
    std::ifstream f(txt);
    ShCoefficients theirs;
    std::size_t i = 0;
    for (std::string line; std::getline(f, line) && i < 9;) {
        if (line.empty() || line[0] != '(') continue;
        double v[3];
        if (std::sscanf(line.c_str(), "( %lf , %lf , %lf )", &v[0], &v[1], &v[2]) != 3)
            throw Error(Error::Kind::Output, "cmgen's --sh-output line '" + line + "' holds no three numbers");
        theirs.c[i++] = Vec3d(v[0], v[1], v[2]);
    }
    if (i != 9) throw Error(Error::Kind::Output, "cmgen's --sh-output holds " + std::to_string(i) + " coefficients, not 9");
    r.radiance = condonShortleyPhase(theirs);
    return r;
}

}  // namespace envmap::bench
