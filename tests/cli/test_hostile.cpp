// The `envmap` tool against hostile inputs and environments: a full disk, far-away probes and
// scenes, existing outputs that are links or carry a mode, lying headers, unbounded options,
// special files, signals. Each failure is one error line with the documented exit code, and
// leaves neither a temporary nor a damaged earlier output behind.
#include "support/cli_run.h"

#include <envmap/io.h>

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStandardAttributes.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

using namespace envmap;
namespace fs = std::filesystem;

namespace {

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

using test::q;
using test::readText;
using test::Result;
using test::TempDir;
constexpr auto run = test::runEnvmap;

std::vector<std::string> tempsIn(const fs::path& dir) {
    std::vector<std::string> t;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp") != std::string::npos) t.push_back(e.path().filename().string());
    return t;
}

// One error line "envmap CMD: error: ..." with `code`, naming what it must, no internals.
void expectCleanError(const Result& r, int code, const std::vector<std::string>& mentions, const std::string& what) {
    EXPECT_EQ(r.code, code) << what << "\n" << r.err;
    for (const char* bad : {"internal error", "terminate called", "what():", "Assertion", "Aborted", "std::", ".tmp"})
        EXPECT_EQ(r.err.find(bad), std::string::npos) << what << ": '" << bad << "' in\n" << r.err;
    int ours = 0, lines = 0;
    std::istringstream in(r.err);
    for (std::string line; std::getline(in, line); ++lines)
        if (line.rfind("envmap ", 0) == 0 && line.find(": error: ") != std::string::npos) ++ours;
    EXPECT_EQ(ours, 1) << what << "\n" << r.err;
    EXPECT_EQ(lines, 1) << what << ": expected one line\n" << r.err;
    for (const std::string& m : mentions) EXPECT_NE(r.err.find(m), std::string::npos) << what << ": no '" << m << "' in\n" << r.err;
}

// A small tmpfs (needs root, or CAP_SYS_ADMIN); the test is skipped where mounting is refused.
class SmallFileSystem {
public:
    SmallFileSystem(const fs::path& at, const char* size, unsigned long flags = 0) : at_(at) {
        fs::create_directories(at);
        mounted_ = ::mount("tmpfs", at.c_str(), "tmpfs", flags, (std::string("size=") + size).c_str()) == 0;
    }
    ~SmallFileSystem() {
        if (mounted_) ::umount2(at_.c_str(), MNT_DETACH);
    }
    bool mounted() const { return mounted_; }
    // Fills the file system but for `leave` bytes.
    void fill(std::uintmax_t leave) {
        const fs::space_info s = fs::space(at_);
        std::ofstream f(at_ / "filler", std::ios::binary);
        const std::string block(4096, 'x');
        for (std::uintmax_t n = 0; n + leave + block.size() <= s.available; n += block.size()) f << block;
    }

private:
    fs::path at_;
    bool mounted_ = false;
};

}  // namespace

// A full disk fails the write with exit 4 for every encoder: OpenImageIO's PNG writer ignored
// the short write (exit 0, a truncated file), libjpeg exited the process from its error handler.
// The earlier output stays as it was and no temporary is left.
TEST(FullDisk, EveryWriterFailsWithExitFourAndLeavesTheOldOutput) {
    TempDir dir;
    SmallFileSystem small(dir.path() / "small", "2m");
    if (!small.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    const fs::path at = dir.path() / "small";
    for (const char* ext : {".png", ".jpg", ".exr", ".hdr", ".tif"}) {
        const std::string out = (at / (std::string("o") + ext)).string();
        ASSERT_EQ(run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 8 --quiet", dir).code, 0) << ext;
    }
    small.fill(16 * 1024);
    for (const char* ext : {".png", ".jpg", ".exr", ".hdr", ".tif"}) {
        const std::string out = (at / (std::string("o") + ext)).string();
        const std::string before = readText(out);
        const Result r = run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 256 --quiet", dir);
        expectCleanError(r, 4, {out}, ext);
        EXPECT_EQ(readText(out), before) << ext << ": the earlier output changed";
        EXPECT_TRUE(tempsIn(at).empty()) << ext;
    }
}

// A probe or scene beyond what single-precision rays can start from (kMaxSceneCoordinate,
// 1e18) is refused before Embree sees it: Embree asserted ray.valid() and aborted.
TEST(FarAway, ProbesAndScenesBeyondFloatRaysAreRefused) {
    TempDir dir;
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    const std::string out = dir / "o.exr";
    expectCleanError(run("bake " + q(room) + " " + q(out) + " --at 1e19,0,0 --size 8", dir), 2,
                     {"probe", "1e+19", "1e18"}, "probe at 1e19");
    std::ofstream(dir / "far.obj") << "v 1e20 0 0\nv 1e20 1 0\nv 1e20 0 1\nf 1 2 3\n";
    expectCleanError(run("bake " + q(dir / "far.obj") + " " + q(out) + " --at 0,0,0 --size 8", dir), 3,
                     {"far.obj", "1e+20", "1e18"}, "vertex at 1e20");
    EXPECT_FALSE(fs::exists(out));
    // Within the bound, a bake runs.
    const Result r = run("bake " + q(room) + " " + q(out) + " --at 1e17,0,0 --size 4 --quiet", dir);
    EXPECT_EQ(r.code, 0) << r.err;
}

// Replacing an output keeps what the old file was: a symbolic link stays a link (the target is
// replaced), the mode stays (600 here, not the umask's 644); a hard link cannot be kept by an
// atomic replace, and the tool says that the other name keeps the earlier contents.
TEST(Replace, SymlinksAndModesOfExistingOutputsAreKept) {
    TempDir dir;
    const std::string target = dir / "target.png", link = dir / "link.png";
    ASSERT_EQ(run("convert " + q(kSample) + " " + q(target) + " --to latlong --size 8 --quiet", dir).code, 0);
    ASSERT_EQ(::chmod(target.c_str(), 0600), 0);
    fs::create_directories(dir / "sub");
    fs::create_symlink("../target.png", dir.path() / "sub" / "link.png");  // relative, from another folder
    fs::create_symlink("sub/link.png", link);                        // a chain of two links
    Result r = run("convert " + q(kSample) + " " + q(link) + " --to latlong --size 16 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_TRUE(fs::is_symlink(dir.path() / "sub" / "link.png"));
    struct stat st {};
    ASSERT_EQ(::stat(target.c_str(), &st), 0);
    EXPECT_TRUE(S_ISREG(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    EXPECT_EQ(readImage(target).width(), 16) << "the link's target was not replaced";
    EXPECT_TRUE(tempsIn(dir.path()).empty());
    EXPECT_TRUE(tempsIn(dir.path() / "sub").empty());

    const std::string other = dir / "other.png";
    fs::create_hard_link(target, other);
    r = run("convert " + q(kSample) + " " + q(target) + " --to latlong --size 32", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("hard links"), std::string::npos) << r.err;
    EXPECT_EQ(readImage(target).width(), 32);
    EXPECT_EQ(readImage(other).width(), 16);
}

namespace {

std::uint32_t crc32(const std::string& s) {  // PNG's CRC (ISO 3309), bitwise
    std::uint32_t c = 0xffffffffu;
    for (unsigned char b : s) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
}

void putBigEndian(std::string& s, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) s[at + std::size_t(i)] = char(v >> (24 - 8 * i) & 0xff);
}

// AddressSanitizer reserves terabytes of shadow memory at start-up, so a process under an
// address-space limit (ulimit -v) cannot start: those checks run in the plain build only.
#ifdef ENVMAP_TEST_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#define SKIP_IF_ADDRESS_LIMIT_CANNOT_APPLY() \
    if (kSanitized) GTEST_SKIP() << "sanitized build: an address-space limit (ulimit -v) cannot apply"

// `envmap ARGS` with its address space limited to 4 GB, so that a lying header's allocation
// fails (bad_alloc) instead of succeeding on a large machine.
Result runLimited(const std::string& args, const TempDir& dir, const std::string& limit = "ulimit -v 4000000;") {
    const std::string o = dir / "stdout.txt", e = dir / "stderr.txt";
    const int status = std::system((limit + " '" ENVMAP_CLI "' " + args + " > '" + o + "' 2> '" + e + "'").c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(o);
    r.err = readText(e);
    return r;
}

}  // namespace

// Tiny files whose headers claim 40000 x 20000 pixels (9.6 GB as float) are refused from the
// file size and what the codec can compress (exit 3, naming the claim) before the pixels are
// allocated: a zero-filled allocation of the claim was made first, then the decoder failed.
TEST(LyingHeaders, TinyFilesClaimingHugeImagesAreRefusedBeforeAllocating) {
    SKIP_IF_ADDRESS_LIMIT_CANNOT_APPLY();
    TempDir dir;
    writeImage(Image(4, 2, 3, 0.5f), dir / "small.exr");
    std::string exr = readText(dir / "small.exr");
    // OpenEXR header attribute: name\0 type\0 int32 size, then box2i xMin yMin xMax yMax (LE).
    const std::string key = std::string("dataWindow\0box2i\0", 17);
    const std::size_t at = exr.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::int32_t box[4] = {0, 0, 39999, 19999};
    exr.replace(at + key.size() + 4, 16, reinterpret_cast<const char*>(box), 16);
    // The line-offset table follows the header: one entry here (ZIP: 16 lines a chunk), holding
    // its own end. A 20000-line image has 1250 entries; all of them point at the one chunk.
    std::size_t table = 0;
    for (std::size_t i = 0; i + 8 <= exr.size() && !table; ++i) {
        std::uint64_t v = 0;
        std::memcpy(&v, exr.data() + i, 8);
        if (v == i + 8) table = i;
    }
    ASSERT_GT(table, 0u);
    const std::uint64_t chunk = table + 1250 * 8;
    std::string offsets;
    for (int i = 0; i < 1250; ++i) offsets.append(reinterpret_cast<const char*>(&chunk), 8);
    exr = exr.substr(0, table) + offsets + exr.substr(table + 8);
    std::ofstream(dir / "liar.exr", std::ios::binary) << exr;

    writeImage(Image(4, 2, 3, 0.5f), dir / "small.png");
    std::string png = readText(dir / "small.png");
    // IHDR: length, "IHDR", width, height (big-endian), ..., CRC over type and data.
    const std::size_t ihdr = png.find("IHDR");
    ASSERT_NE(ihdr, std::string::npos);
    putBigEndian(png, ihdr + 4, 40000);
    putBigEndian(png, ihdr + 8, 20000);
    putBigEndian(png, ihdr + 17, crc32(png.substr(ihdr, 17)));
    std::ofstream(dir / "liar.png", std::ios::binary) << png;

    std::ofstream(dir / "liar.hdr", std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 20000 +X 40000\n"
                                                      << std::string(64, '\x01');
    for (const char* name : {"liar.exr", "liar.png", "liar.hdr"}) {
        const Result r = runLimited("convert " + q(dir / name) + " " + q(dir / "o.exr") + " --to cube --size 8", dir);
        expectCleanError(r, 3, {name, "40000x20000", "claims", "corrupt"}, name);
        EXPECT_EQ(r.err.find("cannot read the pixels"), std::string::npos) << r.err;
    }
    // A genuine constant image compresses far, and is still read.
    writeImage(Image(2048, 1024, 3, 0.0f), dir / "flat.exr");
    EXPECT_EQ(run("convert " + q(dir / "flat.exr") + " " + q(dir / "o.exr") + " --to cube --size 8 --quiet", dir).code, 0);
}

// Thread counts are clamped (kMaxThreadsPerCore x the hardware threads: per-worker state made
// --threads 10000 take 10 GB, a bake with --threads 2147483647 ran out of memory), and an
// analysis whose map cannot be held is refused before it starts (the row count overflowed).
TEST(Unbounded, ThreadCountsAreClampedAndHugeAnalysesRefused) {
    SKIP_IF_ADDRESS_LIMIT_CANNOT_APPLY();
    TempDir dir;
    Result r = runLimited("analyze --format cube --size 16 --threads 10000 --json", dir);
    EXPECT_EQ(r.code, 0) << r.err;
    r = runLimited("bake " + q(ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj") + " " + q(dir / "b.exr") +
                       " --at 0,1,0 --size 4 --threads 2147483647 --quiet",
                   dir);
    EXPECT_EQ(r.code, 0) << r.err;
    r = runLimited("convert " + q(kSample) + " " + q(dir / "c.exr") + " --to cube --size 8 --threads 100000 --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto at = r.out.find("\"threads\": ");
    ASSERT_NE(at, std::string::npos) << r.out;
    EXPECT_LE(std::stol(r.out.substr(at + 11)), 4L * long(std::max(1u, std::thread::hardware_concurrency())));
    for (const char* f : {"cube", "latlong", "sphere", "paraboloid", "octahedral-equal-area", "octahedral", "eac"})
        expectCleanError(run(std::string("analyze --format ") + f + " --size 2147483646", dir), 2,
                         {"2147483646", "texels", "at most"}, f);
}

// Special files are refused by their type (exit 3) instead of being read: a FIFO blocked the
// tool for ever, /dev/zero fed the decoder without end. A texture that is one is reported like
// an unreadable texture (the factor alone), without waiting.
TEST(SpecialFiles, FifosAndDevicesAreRefusedWithoutReading) {
    TempDir dir;
    const std::string fifo = dir / "fifo.exr";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string timed = "timeout 60";  // a hang fails the test instead of blocking it
    const std::string out = dir / "o.exr";
    for (const std::string& in : {fifo, std::string("/dev/zero")})
        expectCleanError(runLimited("convert " + q(in) + " " + q(out) + " --to cube --size 8", dir, timed), 3,
                         {in, "not a regular file"}, in);
    expectCleanError(runLimited("info " + q(fifo), dir, timed), 3, {fifo, "not a regular file"}, "info");
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    expectCleanError(runLimited("bake " + q(room) + " " + q(out) + " --at 0,1,0 --size 4 --background " + q(fifo), dir, timed),
                     3, {fifo, "not a regular file"}, "--background");
    const std::string fifoScene = dir / "scene.obj";
    ASSERT_EQ(::mkfifo(fifoScene.c_str(), 0600), 0);
    expectCleanError(runLimited("bake " + q(fifoScene) + " " + q(out) + " --at 0,1,0 --size 4", dir, timed), 3,
                     {fifoScene, "not a regular file"}, "scene");
    // A glTF whose buffer is a FIFO.
    ASSERT_EQ(::mkfifo((dir / "buffer.bin").c_str(), 0600), 0);
    std::ofstream(dir / "fifo.gltf") << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"buffer.bin"}]})";
    expectCleanError(runLimited("bake " + q(dir / "fifo.gltf") + " " + q(out) + " --at 0,1,0 --size 4", dir, timed), 3,
                     {"buffer.bin", "not a regular file"}, "glTF buffer");
    EXPECT_FALSE(fs::exists(out));
}

// A failed allocation is charged to what asked for it: the options (exit 2) or the input being
// read (exit 3), and the message names the request and the bytes it needed. It was "out of
// memory" with exit 1, the code of a bug.
TEST(OutOfMemory, FailedAllocationsNameTheRequestAndTheBytes) {
    SKIP_IF_ADDRESS_LIMIT_CANNOT_APPLY();
    TempDir dir;
    // 6 x 12000^2 RGB floats: 10.4 GB, beyond a 4 GB address space.
    Result r = runLimited("convert " + q(kSample) + " " + q(dir / "o.exr") + " --to cube --size 12000", dir);
    expectCleanError(r, 2, {"--size 12000", "10.4 GB"}, "convert --size 12000");
    // An input that holds what it claims but does not fit: 8192 x 4096 RGB floats (400 MB) in
    // a 400 MB address space. A constant map compresses to a few hundred KB.
    writeImage(Image(8192, 4096, 3, 0.25f), dir / "big.exr");
    for (const std::string& cmd : {"convert " + q(dir / "big.exr") + " " + q(dir / "o.exr") + " --to cube --size 8",
                                   "info " + q(dir / "big.exr")}) {
        r = runLimited(cmd, dir, "ulimit -v 400000;");
        expectCleanError(r, 3, {"big.exr", "MB"}, cmd);
    }
    EXPECT_FALSE(fs::exists(dir / "o.exr"));
    EXPECT_TRUE(tempsIn(dir.path()).empty());
}

// Requests whose memory cannot fit the budget (--max-memory, $ENVMAP_MAX_MEMORY, else 3/4 of
// the machine's memory, never beyond ulimit -v) are refused before anything is allocated,
// with exit 2 naming the estimate and the budget: convert --size 12000 ran out of memory,
// --size 6000 took 7.7 GB and 4 minutes, preview --compare --budget 1e9 ran out of memory.
TEST(MemoryBudget, RequestsBeyondTheBudgetAreRefusedBeforeAllocating) {
    TempDir dir;
    const std::string out = dir / "o.exr";
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    struct Case {
        std::string args, env;
        std::vector<std::string> mentions;
    };
    const std::vector<Case> cases = {
        {"convert " + q(kSample) + " " + q(out) + " --to cube --size 12000 --max-memory 8G", "",
         {"--size 12000", "the output 10.4 GB", "budget of 8.0 GB", "--max-memory 8G"}},
        {"convert " + q(kSample) + " " + q(out) + " --to cube --size 12000", "ENVMAP_MAX_MEMORY=8GiB ",
         {"--size 12000", "budget of 8.6 GB", "ENVMAP_MAX_MEMORY=8GiB"}},
        {"preview --compare " + q(kSample) + " " + q(dir / "c.png") + " --from latlong --budget 1e9 --device cpu --max-memory 8G", "",
         {"--budget 1000000000", "budget of 8.0 GB"}},
        {"bake " + q(room) + " " + q(out) + " --at 0,1,0 --size 16384 --max-memory 8G", "", {"--size 16384", "the cube 19.3 GB"}},
        {"preview " + q(kSample) + " " + q(dir / "p.png") + " --from latlong --size 60000x60000 --device cpu --max-memory 8G", "",
         {"--size 60000x60000", "a frame 57.6 GB"}},
    };
    for (const Case& c : cases) {
        const Result r = runLimited(c.args, dir, c.env + "timeout 60");
        expectCleanError(r, 2, c.mentions, c.args);
    }
    // Under ulimit -v the budget is the address space left: --size 6000 (2.6 GB of output and
    // as much for the encoder) is refused at once instead of running for minutes.
    if (!kSanitized)  // a sanitized process cannot start under ulimit -v
        expectCleanError(runLimited("convert " + q(kSample) + " " + q(out) + " --to cube --size 6000", dir), 2,
                         {"--size 6000", "ulimit -v"}, "under ulimit -v");
    expectCleanError(run("convert " + q(kSample) + " " + q(out) + " --to cube --size 8 --max-memory 8X", dir), 2,
                     {"--max-memory", "'8X'"}, "a bad size");
    EXPECT_FALSE(fs::exists(out));
    // Within the budget, a request runs.
    for (const char* budget : {"1G", "50%", "200MB"}) {
        const Result r = run("convert " + q(kSample) + " " + q(out) + " --to cube --size 64 --quiet --max-memory " + budget, dir);
        EXPECT_EQ(r.code, 0) << budget << "\n" << r.err;
    }
}

// Outputs are checked before the input is read: an extension without a writer, a missing
// folder, a folder that cannot be written into and an unknown --colorspace were found only
// after the resampling (6-9 s at --size 1024 --filter area). A missing input shows the order:
// the output's error comes first.
TEST(OutputsFirst, BadOutputsAreRefusedBeforeTheInputIsRead) {
    TempDir dir;
    const std::string missing = dir / "missing.exr";
    const std::string missingScene = dir / "missing.obj";
    struct Case {
        std::string out, extra;
        int code;
        std::string mention;
    };
    const std::vector<Case> cases = {
        {dir / "o.xyz", "", 4, "no image writer"},
        {dir / "nofolder/o.exr", "", 4, "does not exist"},
        {dir / "o.png", "--colorspace bogus", 2, "unknown colour space 'bogus'"},
        {dir / "sky_%.nope", "--layout separate", 4, "no image writer"},
    };
    for (const Case& c : cases) {
        expectCleanError(run("convert " + q(missing) + " " + q(c.out) + " --to cube --size 1024 --filter area " + c.extra, dir),
                         c.code, {c.mention}, "convert " + c.out);
        expectCleanError(run("bake " + q(missingScene) + " " + q(c.out) + " --at 0,0,0 --size 8 " + c.extra, dir), c.code,
                         {c.mention}, "bake " + c.out);
    }
    for (const Case& c : {cases[0], cases[1]})
        expectCleanError(run("preview " + q(missing) + " " + q(c.out) + " --device cpu --size 8", dir), c.code, {c.mention},
                         "preview " + c.out);
    if (::geteuid() != 0) {  // root writes into any folder of a writable file system
        fs::create_directories(dir / "ro");
        fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        expectCleanError(run("convert " + q(missing) + " " + q(dir / "ro/o.exr") + " --to cube --size 8", dir), 4,
                         {"cannot write into the folder"}, "read-only folder");
        fs::permissions(dir / "ro", fs::perms::owner_all);
    }
    const SmallFileSystem readOnly(dir.path() / "rofs", "1m", MS_RDONLY);
    if (readOnly.mounted())
        expectCleanError(run("convert " + q(missing) + " " + q(dir / "rofs/o.exr") + " --to cube --size 8", dir), 4,
                         {"cannot write into the folder", "Read-only file system"}, "read-only file system");
    // A good output with the missing input: the input's error.
    expectCleanError(run("convert " + q(missing) + " " + q(dir / "o.exr") + " --to cube --size 8", dir), 3,
                     {"missing.exr", "no such file"}, "missing input");
}

// Names up to NAME_MAX (255 bytes) are written: the hidden temporary beside the output is
// cut short to fit (".NAME.tmpPID-N.ext" added 16 bytes and failed with "File name too long",
// naming the temporary). A name beyond NAME_MAX fails naming the output.
TEST(LongNames, NamesUpToNameMaxAreWrittenAndErrorsNameTheOutput) {
    TempDir dir;
    for (std::size_t length : {236u, 250u, 255u})
        for (const char* ext : {".exr", ".png"}) {
            const std::string name = std::string(length - std::strlen(ext), 'n') + ext;
            const std::string out = dir / name;
            const Result r = run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 8 --quiet", dir);
            EXPECT_EQ(r.code, 0) << length << ext << "\n" << r.err;
            EXPECT_TRUE(fs::exists(out)) << length << ext;
            // Replacing it works too (the replaced file's mode is read through the same name).
            EXPECT_EQ(run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 16 --quiet", dir).code, 0);
            EXPECT_TRUE(tempsIn(dir.path()).empty()) << length << ext;
        }
    // Faces of a set: "sky_" + "+X" + ext.
    const std::string faces = dir / (std::string(240, 'f') + "_%.exr");
    EXPECT_EQ(run("convert " + q(kSample) + " " + q(faces) + " --to cube --size 8 --quiet", dir).code, 0);
    EXPECT_TRUE(tempsIn(dir.path()).empty());
    const std::string tooLong = dir / (std::string(252, 'x') + ".exr");
    expectCleanError(run("convert " + q(kSample) + " " + q(tooLong) + " --to latlong --size 8", dir), 4,
                     {tooLong, "too long (256 bytes; at most 255"}, "256 bytes");
}

// Radiance RGBE (.hdr) holds no negative values, none from 2^127 up and no NaN/Inf: they
// became 0 without a word (half and 8-bit outputs warned), and with --nan keep the tool said
// the NaNs were kept while the file held 0. Now negatives and non-finite values are written
// as 0 and the too large as the largest code, each counted and warned.
TEST(RadianceOutput, ValuesRgbeCannotHoldAreWarnedAndClamped) {
    TempDir dir;
    Image img(16, 8, 3, 0.5f);
    img.at(2, 2)[0] = -1.0f;
    img.at(5, 3)[1] = 3e38f;
    img.at(9, 4)[2] = std::numeric_limits<float>::quiet_NaN();
    const std::string in = dir / "in.exr", out = dir / "o.hdr";
    writeImage(img, in);
    Result r = run("convert " + q(in) + " " + q(out) + " --to latlong --size 16 --filter nearest --nan keep --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* m : {"negative values were written as 0", "clamped to the Radiance RGBE range",
                          "were kept by the conversion, but", "cannot hold them", "written as 0"})
        EXPECT_NE(r.err.find(m), std::string::npos) << m << "\n" << r.err;
    EXPECT_EQ(r.err.find("NaN/Inf values in " + in + " were kept\n"), std::string::npos) << r.err;
    for (const char* key : {"\"negative_zeroed\": 1", "\"clamped_rgbe\": 1", "\"nonfinite_zeroed\": 1"})
        EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
    const Image back = readImage(out);
    float largest = 0;
    for (float v : back.pixels()) {
        EXPECT_TRUE(std::isfinite(v) && v >= 0.0f) << v;
        largest = std::max(largest, v);
    }
    EXPECT_GT(largest, 1e38f) << "the value beyond the range became " << largest;
    // Within the range, nothing is said (--from: the untagged sample's format is not a guess).
    r = run("convert " + q(kSample) + " " + q(out) + " --to latlong --size 16 --from latlong", dir);
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

// Smaller things: what cannot be written to the standard output fails the command (exit 4;
// `info --json > /dev/full` exited 0), a channel without finite values has no min/max/mean
// (info said 0), --half on a PNG is refused, and a single-dash word is an unknown option (it
// was taken for a file: "needs IN and OUT").
TEST(Smaller, StdoutErrorsEmptyStatisticsAndUnknownShortOptions) {
    TempDir dir;
    if (fs::exists("/dev/full")) {
        for (const std::string& args : {"info " + q(kSample) + " --json", "info " + q(kSample), std::string("--help")}) {
            const int status = std::system((q(ENVMAP_CLI) + " " + args + " > /dev/full 2> " + q(dir / "err.txt")).c_str());
            const std::string err = readText(dir / "err.txt");
            EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4) << args << "\n" << err;
            EXPECT_NE(err.find("cannot write to the standard output"), std::string::npos) << err;
        }
    }
    Image img(8, 4, 3, 0.5f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) img.at(x, y)[1] = std::numeric_limits<float>::quiet_NaN();
    writeImage(img, dir / "nan.exr");
    Result r = run("info " + q(dir / "nan.exr") + " --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"G\": {\n      \"finite\": 0,\n      \"max\": null,\n      \"mean\": null,\n      \"min\": null"),
              std::string::npos) << r.out;
    r = run("info " + q(dir / "nan.exr"), dir);
    EXPECT_NE(r.out.find("G:        no finite values"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("R:        min 0.5"), std::string::npos) << r.out;

    expectCleanError(run("convert " + q(kSample) + " " + q(dir / "o.png") + " --to latlong --size 8 --half", dir), 2,
                     {"--half", "OpenEXR"}, "--half on a PNG");
    for (const std::string& cmd : {std::string("convert -x "), std::string("info -x "), std::string("bake -x ")})
        expectCleanError(run(cmd + q(kSample) + " " + q(dir / "o.exr") + " --to latlong", dir), 2, {"unknown option -x"}, cmd);
    // Negative numbers are values, not options.
    EXPECT_EQ(run("convert " + q(kSample) + " " + q(dir / "o.exr") + " --to latlong --size 8 --rotate -90,0,0 --quiet", dir).code, 0);
}

// Scenes that are not what they claim fail with exit 3 naming the file and the line: OBJ
// numbers "nan"/"inf" and indices beyond int were read as 0 (or wrapped) without a word; a
// zero-byte or random binary .obj and a glTF 1.0 file baked an empty scene with exit 0; a
// triangle with 1e38 coordinates was called zero-area (its float cross product overflowed).
// --to-size must be positive.
TEST(BakeInputs, MalformedScenesAndSizesAreRefused) {
    TempDir dir;
    const std::string out = dir / "o.exr";
    struct Case {
        std::string name, text;
        std::vector<std::string> mentions;
    };
    std::string binary(4096, '\0');
    for (std::size_t i = 0; i < binary.size(); ++i) binary[i] = char((i * 2654435761u) >> 13);
    const std::vector<Case> cases = {
        {"nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", {"line 1", "'nan' is not a finite"}},
        {"inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", {"line 3", "'inf'"}},
        {"big.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n", {"line 3", "'1e39'"}},
        {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 99999999999999999999 1 2\n", {"line 4", "out of range"}},
        {"empty.obj", "", {"the file is empty"}},
        {"text.obj", "hello\nworld\n", {"not an OBJ file"}},
        {"random.obj", binary, {"not an OBJ file"}},
        {"huge.obj", "v -1e38 0 0\nv 1e38 0 0\nv 0 1e38 0\nf 1 2 3\n", {"1e+38", "1e18"}},
        {"v1.gltf", R"({"asset":{"version":"1.0"},"scenes":[{"nodes":[]}]})", {"asset.version is '1.0'", "2.x"}},
    };
    for (const Case& c : cases) {
        std::ofstream(dir / c.name, std::ios::binary) << c.text;
        std::vector<std::string> mentions = c.mentions;
        mentions.push_back(c.name);
        const Result r = run("bake " + q(dir / c.name) + " " + q(out) + " --at 0,0,5 --size 4", dir);
        expectCleanError(r, 3, mentions, c.name);
        EXPECT_EQ(r.err.find("zero-area"), std::string::npos) << c.name << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(out));
    const std::string room = ENVMAP_SOURCE_DIR "/data/scenes/room/room.obj";
    for (const char* size : {"-5", "0"})
        expectCleanError(run("bake " + q(room) + " " + q(out) + " --at 0,1,0 --size 4 --to latlong --to-size " + size, dir),
                         2, {"--to-size must be positive"}, size);
    // Negative relative indices, comments and w/colour components are OBJ.
    std::ofstream(dir / "ok.obj") << "# a comment\nv 0 0 0 1\nv 1 0 0 1 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nf -3/1 -2/1 -1/1\n";
    const Result r = run("bake " + q(dir / "ok.obj") + " " + q(out) + " --at 0,0,5 --size 4 --quiet", dir);
    EXPECT_EQ(r.code, 0) << r.err;
}

// preview: a frame pattern's width is bounded (b%0999999999d.png wrote every frame to one
// name, cut by a buffer, after 3 s of snprintf per frame), --exposure and the other real
// options must be finite (nan rendered black with exit 0), and an --object that is neither
// built in nor a mesh file names the built-in objects (it said "no such scene file").
TEST(PreviewOptions, FramePatternsExposureAndObjectsAreChecked) {
    TempDir dir;
    const std::string base = "preview " + q(kSample) + " ";
    expectCleanError(run(base + q(dir / "b%0999999999d.png") + " --frames 2 --device cpu --size 8", dir), 2,
                     {"width", "0999999999", "at most 16"}, "a wide pattern");
    for (const char* opt : {"--exposure nan", "--fov inf", "--exposure -inf"})
        expectCleanError(run(base + q(dir / "p.png") + " --device cpu --size 8 " + opt, dir), 2, {"finite"}, opt);
    expectCleanError(run(base + q(dir / "p.png") + " --device cpu --size 8 --object cube", dir), 2,
                     {"--object cube", "sphere, torus, teapot", ".obj"}, "--object cube");
    EXPECT_FALSE(fs::exists(dir / "p.png"));
    // A bounded pattern numbers the frames.
    const Result r = run(base + q(dir / "f%03d.png") + " --frames 2 --device cpu --size 8 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "f000.png"));
    EXPECT_TRUE(fs::exists(dir / "f001.png"));
}

// '%' is legal in file names: an input named "100%.exr" is read as itself ("no face files
// found": every '%' path was taken for a set of faces); a set of faces still reads, and
// --in-layout separate asks for the faces even when a file of the pattern's name exists.
TEST(Percent, InputsWithALiteralPercentAreReadAsThemselves) {
    TempDir dir;
    fs::copy_file(kSample, dir.path() / "100%.exr");
    Result r = run("info " + q(dir / "100%.exr"), dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("latlong"), std::string::npos) << r.out;
    r = run("convert " + q(dir / "100%.exr") + " " + q(dir / "sky_%.exr") + " --to cube --size 8 --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "sky_+X.exr"));
    r = run("info " + q(dir / "sky_%.exr"), dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("layout separate"), std::string::npos) << r.out;
    fs::copy_file(kSample, dir.path() / "sky_%.exr");  // a file named like the pattern
    r = run("info " + q(dir / "sky_%.exr") + " --in-layout separate", dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("layout separate"), std::string::npos) << r.out;
    r = run("info " + q(dir / "sky_%.exr"), dir);
    EXPECT_NE(r.out.find("latlong"), std::string::npos) << r.out;
}

// SIGINT, SIGTERM and SIGHUP while an output is written remove its temporary (16-64 MB that
// later writes kept for 10 minutes), and still end the process by that signal; the earlier
// output is untouched. (SIGKILL cannot be caught: Atomic.* holds what it leaves.)
TEST(Signals, InterruptedWritesLeaveNoTemporaries) {
    TempDir dir;
    const std::string out = dir / "out.exr";
    ASSERT_EQ(run("convert " + q(kSample) + " " + q(out) + " --to cube --size 16 --quiet", dir).code, 0);
    const std::string before = readText(out);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        const std::vector<std::string> args{ENVMAP_CLI, "convert", kSample, out, "--to", "latlong",
                                            "--size", "4096", "--quiet", "--threads", "2"};
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        pid_t pid = 0;
        ASSERT_EQ(posix_spawn(&pid, ENVMAP_CLI, nullptr, nullptr, argv.data(), environ), 0);
        bool caught = false;
        int status = 0;
        const auto start = std::chrono::steady_clock::now();
        while (std::chrono::steady_clock::now() - start < std::chrono::seconds(300)) {
            if (waitpid(pid, &status, WNOHANG) == pid) break;
            const auto t = tempsIn(dir.path());
            if (!t.empty() && fs::file_size(dir.path() / t.front()) > 0) {
                kill(pid, sig);
                caught = true;
                ASSERT_EQ(waitpid(pid, &status, 0), pid);
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        ASSERT_TRUE(caught) << strsignal(sig) << ": the conversion ended before its temporary was seen";
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << strsignal(sig) << ": status " << status;
        EXPECT_TRUE(tempsIn(dir.path()).empty()) << strsignal(sig) << ": " << tempsIn(dir.path()).front();
        EXPECT_EQ(readText(out), before) << strsignal(sig);
    }
}

// glTF nodes that instance a mesh many times are held to a triangle budget (--max-triangles,
// SceneOptions::maxTriangles, default 20 M) before the copies are made: a 514 KB file of 10000
// nodes using one 1000-triangle mesh took 2.7 GB, 100000 nodes ran out of memory.
TEST(TriangleBudget, InstancingBeyondTheBudgetIsRefusedBeforeCopying) {
    TempDir dir;
    const float tri[9] = {0, 0, -1, 1, 0, -1, 0, 1, -1};
    std::ofstream(dir / "tri.bin", std::ios::binary).write(reinterpret_cast<const char*>(tri), sizeof tri);
    std::string nodes, roots;
    for (int i = 0; i < 1000; ++i) {
        nodes += std::string(i ? "," : "") + "{\"mesh\":0,\"translation\":[" + std::to_string(i * 0.001) + ",0,0]}";
        roots += std::string(i ? "," : "") + std::to_string(i);
    }
    std::ofstream(dir / "many.gltf")
        << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"tri.bin"}],)"
        << R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
        << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,-1],"max":[1,1,-1]}],)"
        << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[)" << nodes << R"(],"scenes":[{"nodes":[)"
        << roots << R"(]}],"scene":0})";
    const std::string scene = dir / "many.gltf", out = dir / "o.exr";
    expectCleanError(run("bake " + q(scene) + " " + q(out) + " --at 0,0,1 --size 4 --max-triangles 500", dir), 3,
                     {"many.gltf", "more than 500 triangles", "--max-triangles"}, "a budget of 500");
    EXPECT_FALSE(fs::exists(out));
    expectCleanError(run("bake " + q(scene) + " " + q(out) + " --at 0,0,1 --size 4 --max-triangles -1", dir), 2,
                     {"--max-triangles"}, "a negative budget");
    for (const char* budget : {"", " --max-triangles 1000", " --max-triangles 0"}) {
        const Result r = run("bake " + q(scene) + " " + q(out) + " --at 0,0,1 --size 4 --quiet --json" + budget, dir);
        EXPECT_EQ(r.code, 0) << budget << "\n" << r.err;
        EXPECT_NE(r.out.find("\"triangles\": 1000"), std::string::npos) << budget << "\n" << r.out;
    }
}

// bake --confine-scene (SceneOptions::confine) keeps a scene to its own folder: a glTF buffer,
// an OBJ material library or texture, or a link, that leads outside it is refused (exit 3)
// before it is opened; without the option such references are read, as a local tool should.
TEST(ConfinedScenes, ReferencesOutsideTheSceneFolderAreRefused) {
    TempDir dir;
    fs::create_directories(dir.path() / "scene");
    const float tri[9] = {0, 0, -1, 1, 0, -1, 0, 1, -1};
    std::ofstream(dir / "outside.bin", std::ios::binary).write(reinterpret_cast<const char*>(tri), sizeof tri);
    const auto gltf = [&](const std::string& name, const std::string& uri) {
        std::ofstream(dir / ("scene/" + name))
            << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":")" << uri << R"("}],)"
            << R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
            << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,-1],"max":[1,1,-1]}],)"
            << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
    };
    gltf("up.gltf", "../outside.bin");
    fs::create_symlink(dir / "outside.bin", dir.path() / "scene" / "link.bin");
    gltf("link.gltf", "link.bin");
    fs::copy_file(dir / "outside.bin", dir.path() / "scene" / "inside.bin");
    gltf("inside.gltf", "inside.bin");
    std::ofstream(dir / "outside.mtl") << "newmtl m\nKd 1 1 1\n";
    std::ofstream(dir / "scene/mtl.obj") << "mtllib ../outside.mtl\nv 0 0 -1\nv 1 0 -1\nv 0 1 -1\nusemtl m\nf 1 2 3\n";
    std::ofstream(dir / "scene/tex.mtl") << "newmtl t\nKd 1 1 1\nmap_Kd ../tex.png\n";
    std::ofstream(dir / "scene/tex.obj") << "mtllib tex.mtl\nv 0 0 -1\nv 1 0 -1\nv 0 1 -1\nusemtl t\nf 1 2 3\n";
    const std::string out = dir / "o.exr";
    for (const char* name : {"up.gltf", "link.gltf", "mtl.obj", "tex.obj"}) {
        const std::string scene = dir / (std::string("scene/") + name);
        expectCleanError(run("bake " + q(scene) + " " + q(out) + " --at 0,0,1 --size 4 --confine-scene", dir), 3,
                         {name, "outside the scene's folder"}, name);
        const Result r = run("bake " + q(scene) + " " + q(out) + " --at 0,0,1 --size 4 --quiet", dir);
        EXPECT_EQ(r.code, 0) << name << " without --confine-scene\n" << r.err;
    }
    const Result r = run("bake " + q(dir / "scene/inside.gltf") + " " + q(out) + " --at 0,0,1 --size 4 --quiet --confine-scene", dir);
    EXPECT_EQ(r.code, 0) << r.err;
}

namespace {

// An OpenEXR file of float channels `names` over `data` inside `display`, every value 0.25.
void writeExrWindows(const std::string& path, const std::vector<std::string>& names, Imath::Box2i display,
                     Imath::Box2i data) {
    Imf::Header header(display, data);
    for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    const int w = data.max.x - data.min.x + 1, h = data.max.y - data.min.y + 1;
    std::vector<float> px(std::size_t(w) * std::size_t(h), 0.25f);
    Imf::FrameBuffer fb;
    const std::ptrdiff_t shift = -(std::ptrdiff_t(data.min.x) + std::ptrdiff_t(data.min.y) * w);
    for (const std::string& n : names)
        fb.insert(n, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + shift), sizeof(float), sizeof(float) * std::size_t(w)));
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
}

}  // namespace

// OpenEXR inputs are read as OpenEXR defines them: a crop (a data window inside a larger display
// window) of a 128 x 64 lat-long is that lat-long, not a 64 x 64 sphere map; R,G is red and green
// (not grey and alpha), R,G,B,Z is RGB (Z is not alpha), X,Y,Z,W is refused (not RGBA); of a
// multi-part file the part with an envmap attribute is read, --part picks another. What was
// filled in, left out or chosen is a warning on stderr and in --json's "warnings".
TEST(MisreadInputs, WindowsChannelsAndPartsAreReadAsOpenExrDefinesThem) {
    TempDir dir;
    const std::string crop = dir / "crop.exr";
    writeExrWindows(crop, {"R", "G", "B"}, Imath::Box2i({0, 0}, {127, 63}), Imath::Box2i({0, 0}, {63, 63}));
    Result r = run("info " + q(crop) + " --json --from latlong", dir);  // --from: no aspect-ratio guess to warn of
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json info = nlohmann::json::parse(r.out);
    EXPECT_EQ(info["format"], "latlong") << r.out;
    EXPECT_EQ(info["face_width"], 128) << r.out;
    ASSERT_EQ(info["warnings"].size(), 1u) << r.out;
    EXPECT_NE(info["warnings"][0].get<std::string>().find("data window (0,0)-(63,63) differs from the display window"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.err.find("envmap: warning: '" + crop + "': the data window"), std::string::npos) << r.err;

    const std::string rg = dir / "rg.exr", rgbz = dir / "rgbz.exr", xyzw = dir / "xyzw.exr";
    const Imath::Box2i whole({0, 0}, {31, 15});
    writeExrWindows(rg, {"R", "G"}, whole, whole);
    writeExrWindows(rgbz, {"R", "G", "B", "Z"}, whole, whole);
    writeExrWindows(xyzw, {"X", "Y", "Z", "W"}, whole, whole);
    r = run("convert " + q(rg) + " " + q(dir / "o.exr") + " --to cube --size 4 --json --quiet", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");  // --quiet: the warning is in the JSON only
    EXPECT_NE(r.out.find("no B channel, read as 0"), std::string::npos) << r.out;
    FileInfo fi;
    EXPECT_EQ(readImage(dir / "o.exr", "", &fi).channels(), 3);  // was grey and alpha
    r = run("convert " + q(rgbz) + " " + q(dir / "o.exr") + " --to cube --size 4 --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("left out Z (alpha is only a channel named A)"), std::string::npos) << r.out;
    EXPECT_EQ(readImage(dir / "o.exr").channels(), 3);  // Z was alpha
    r = run("info " + q(xyzw), dir);
    expectCleanError(r, 3, {"X,Y,Z,W", "CIE XYZ"}, "X,Y,Z,W");

    // Two parts: the lat-long of the second, with an envmap attribute; --part takes the first.
    const std::string parts = dir / "parts.exr";
    {
        std::vector<Imf::Header> headers(2, Imf::Header(32, 16));
        headers[0].setName("depth");
        headers[0].channels().insert("Z", Imf::Channel(Imf::FLOAT));
        headers[1].setName("beauty");
        for (const char* n : {"R", "G", "B"}) headers[1].channels().insert(n, Imf::Channel(Imf::FLOAT));
        Imf::addEnvmap(headers[1], Imf::ENVMAP_LATLONG);
        for (auto& h : headers) h.setType(Imf::SCANLINEIMAGE);
        Imf::MultiPartOutputFile out(parts.c_str(), headers.data(), 2);
        std::vector<float> px(32 * 16, 1.0f);
        for (int p = 0; p < 2; ++p) {
            Imf::OutputPart part(out, p);
            Imf::FrameBuffer fb;
            for (auto it = headers[std::size_t(p)].channels().begin(); it != headers[std::size_t(p)].channels().end(); ++it)
                fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()), sizeof(float), 32 * sizeof(float)));
            part.setFrameBuffer(fb);
            part.writePixels(16);
        }
    }
    r = run("info " + q(parts) + " --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("read part 1 (\\\"beauty\\\"), the first with an envmap attribute; left out 0 (\\\"depth\\\")"),
              std::string::npos)
        << r.out;
    r = run("info " + q(parts) + " --part depth --json", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["channels"].size(), 1u) << r.out;
    r = run("info " + q(parts) + " --part 7", dir);
    expectCleanError(r, 2, {"no part 7", "0 (\"depth\"), 1 (\"beauty\")"}, "--part 7");
    r = run("info " + q(kSample) + " --part 1", dir);
    expectCleanError(r, 2, {"no part 1", "parts are 0"}, "--part 1 of a one-part file");
    writeImage(Image(16, 8, 3, 0.5f), dir / "a.png");
    r = run("info " + q(dir / "a.png") + " --part 0", dir);
    expectCleanError(r, 2, {"multi-part OpenEXR files only"}, "--part of a PNG");
}
