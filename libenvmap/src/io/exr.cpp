// OpenEXR files through OpenEXR's C++ API, without OpenImageIO: the header in the terms of
// oiio::Header (as OpenImageIO 2.4 presents an EXR file, so that both paths take the same
// channels and tags), pixels of any part type as float, and the writer of what OpenImageIO
// wrote before (same channels, pixel type, ZIP compression and attributes).
//
// Parts: one part of a multi-part file is read (choosePart: the part asked for, else the first
// with an envmap attribute, else the first with colour channels), with a note naming it and
// the parts left out; tiled parts give their level 0, the full-resolution level of a mip- or
// rip-map. The image is the display window (readExr). Decoding and encoding use
// OpenEXR's global thread pool, sized per call from the caller's thread count.
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/parallel.h"

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <ImfTiledInputPart.h>
#include <ImfTiledOutputFile.h>
#include <Imath/half.h>

#include <ImfIO.h>

#include <algorithm>
#include <iterator>
#include <memory>
#include <utility>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <unistd.h>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <new>
#include <span>
#include <thread>

namespace envmap::io {

namespace {

bool iequals(const std::string& a, const char* b) {
    std::size_t i = 0;
    for (; i < a.size() && b[i]; ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
    return i == a.size() && !b[i];
}

// OpenImageIO's channel order for EXR (exrinput.cpp, query_channels): by layer (the name up to
// its last '.'), then within a layer R, G, B, Y, A, ... first (X, Y, Z after B when the layer
// has X and Y or Z), then the rest by name.
struct Channel {
    std::string name, layer, suffix;
    Imf::PixelType type;
    int special = 10000;
};

void sortLikeOiio(std::vector<Channel>& ch) {
    static const char* const kUsual[] = {"R", "Red", "G", "Green", "B", "Blue", "Y", "real", "imag", "A",
                                         "Alpha", "AR", "RA", "AG", "GA", "AB", "BA", "Z", "Depth", "Zback"};
    static const char* const kXyz[] = {"R", "Red", "G", "Green", "B", "Blue", "X", "Y", "Z", "real", "imag",
                                       "A", "Alpha", "AR", "RA", "AG", "GA", "AB", "BA", "Depth", "Zback"};
    std::stable_sort(ch.begin(), ch.end(), [](const Channel& a, const Channel& b) { return a.layer < b.layer; });
    for (auto begin = ch.begin(); begin != ch.end();) {
        auto end = begin;
        while (end != ch.end() && end->layer == begin->layer) ++end;
        auto has = [&](const char* s) {
            return std::any_of(begin, end, [&](const Channel& c) { return iequals(c.suffix, s); });
        };
        const bool xyz = has("X") && (has("Y") || has("Z"));
        for (auto it = begin; it != end; ++it) {
            int i = 0;
            for (const char* s : xyz ? std::span<const char* const>(kXyz) : std::span<const char* const>(kUsual)) {
                if (iequals(it->suffix, s)) {
                    it->special = i;
                    break;
                }
                ++i;
            }
        }
        std::sort(begin, end, [](const Channel& a, const Channel& b) {
            return a.special != b.special ? a.special < b.special : a.suffix < b.suffix;
        });
        begin = end;
    }
}

// OpenEXR's output stream on a descriptor the library opened: every write(2) checked. The
// first error is also kept, because OutputFile's destructor writes the line-offset table and
// swallows what that throws (ImfOutputFile.cpp).
class FdOStream final : public Imf::OStream {
public:
    FdOStream(int fd, const std::string& name) : Imf::OStream(name.c_str()), fd_(fd) {}
    void write(const char c[], int n) override {
        if (errno_) fail();
        for (int done = 0; done < n;) {
            const ssize_t w = ::write(fd_, c + done, std::size_t(n - done));
            if (w > 0) done += int(w);
            else if (w < 0 && errno == EINTR) continue;
            else {
                errno_ = w < 0 ? errno : ENOSPC;
                fail();
            }
        }
    }
    uint64_t tellp() override { return uint64_t(::lseek(fd_, 0, SEEK_CUR)); }
    void seekp(uint64_t pos) override {
        if (::lseek(fd_, off_t(pos), SEEK_SET) < 0) {
            errno_ = errno;
            fail();
        }
    }
    int error() const { return errno_; }

private:
    [[noreturn]] void fail() const { throw std::runtime_error(std::strerror(errno_)); }
    int fd_;
    int errno_ = 0;
};

int poolSize(int threads) {
    const int n = resolveThreads(threads);
    return n > 1 ? n : 0;  // 0: OpenEXR works in the calling thread
}

// The part of a multi-part file to read: `wanted` (an index or a part's name) when given, else
// the first part with an envmap attribute (OpenEXR's "envmap" standard attribute), else the
// first flat part with colour or luminance channels (R, G, B or Y without a layer), else part
// 0. A note names the part read and the parts left out when the file has several.
int choosePart(const Imf::MultiPartInputFile& file, const std::string& path, const std::string& wanted,
               std::vector<std::string>& notes) {
    const int parts = file.parts();
    const auto label = [&](int i) {
        const Imf::Header& hd = file.header(i);
        return std::to_string(i) + (hd.hasName() ? " (\"" + hd.name() + "\")" : std::string());
    };
    const auto list = [&](int except) {
        std::string s;
        for (int i = 0; i < parts; ++i)
            if (i != except) s += (s.empty() ? "" : ", ") + label(i);
        return s;
    };
    int chosen = -1;
    std::string why;
    if (!wanted.empty()) {
        if (wanted.find_first_not_of("0123456789") == std::string::npos && wanted.size() < 10) {
            chosen = std::stoi(wanted);
            if (chosen >= parts) chosen = -1;
        } else {
            for (int i = 0; i < parts && chosen < 0; ++i)
                if (file.header(i).hasName() && file.header(i).name() == wanted) chosen = i;
        }
        if (chosen < 0)
            throw Error(Error::Kind::Usage, "'" + path + "': no part " + wanted + "; the file's parts are " + list(-1));
        why = "as asked";
    } else {
        const auto deep = [&](int i) { return file.header(i).hasType() && Imf::isDeepData(file.header(i).type()); };
        for (int i = 0; i < parts && chosen < 0; ++i)
            if (!deep(i) && file.header(i).findTypedAttribute<Imf::EnvmapAttribute>("envmap")) {
                chosen = i;
                why = "the first with an envmap attribute";
            }
        for (int i = 0; i < parts && chosen < 0; ++i) {
            if (deep(i)) continue;
            const Imf::ChannelList& cl = file.header(i).channels();
            if (cl.findChannel("R") || cl.findChannel("G") || cl.findChannel("B") || cl.findChannel("Y")) {
                chosen = i;
                why = "the first with R, G, B or Y channels";
            }
        }
        if (chosen < 0) {
            chosen = 0;
            why = "the first";
        }
    }
    if (parts > 1)
        notes.push_back("the file has " + std::to_string(parts) + " parts: read part " + label(chosen) + ", " + why +
                        "; left out " + list(chosen) + " (a part is chosen by index or name with --part)");
    return chosen;
}

}  // namespace

bool isOpenExr(const Magic& magic) {
    // "OpenEXR File Layout" (openexr.com): the file starts with the magic number 20000630 as
    // a little-endian int32.
    return magic.size >= 4 && le32(magic.bytes) == 20000630u;
}

namespace {

// Walks the headers of an OpenEXR file as OpenEXR 3.1 reads them (Header::readFrom, "OpenEXR
// File Layout": the magic number and version, then per part a list of attributes, each a name,
// a type name, an int32 size and a value, ended by an empty name; a multi-part file ends its
// headers with one more empty name) and returns "" when nothing a value declares passes the end
// of the file, else what does. OpenEXR allocates what a value declares before it reads it: a
// string or an unknown type's bytes of the attribute's size, a string vector's strings of their
// own sizes, a preview of width x height texels. So a few corrupt bytes would make it ask for
// gigabytes; this refuses such files first. The walk takes each value as OpenEXR does, which
// is not always the declared size: a channel list is read to its empty name, and the fixed
// types (box2i, v3f, ...) are read whole whatever size the file gives, so a corrupt size moves
// where OpenEXR finds the next attribute, and the walk follows it there.
std::string headerSizesProblem(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    f.seekg(0, std::ios::end);
    const std::streamoff fileSize = f.tellg();
    f.seekg(0);
    unsigned char start[8];
    if (!f.read(reinterpret_cast<char*>(start), 8)) return "";  // OpenEXR says what is wrong
    const std::uint32_t version = le32(start + 4);
    const bool multiPart = version & 0x1000;
    // Xdr::read(is, n, c): up to n + 1 characters, stopping after a NUL. Attribute names have
    // n = 31 (255 with the long-names flag), type and channel names 255 and 256.
    auto readName = [&](std::string& name, int n) {
        name.clear();
        for (char ch; n >= 0 && f.get(ch); --n) {
            if (ch == '\0') return true;
            name += ch;
        }
        return bool(f);
    };
    auto readInt = [&](std::int32_t& v) {
        unsigned char b[4];
        if (!f.read(reinterpret_cast<char*>(b), 4)) return false;
        v = std::int32_t(le32(b));
        return true;
    };
    auto left = [&] { return fileSize - std::streamoff(f.tellg()); };
    // The fixed-size values (ImfStandardAttributes.h and the types' readValueFrom).
    static const std::pair<const char*, int> kFixed[] = {
        {"box2i", 16},   {"box2f", 16},  {"chromaticities", 32}, {"compression", 1}, {"deepImageState", 1},
        {"double", 8},   {"envmap", 1},  {"float", 4},           {"int", 4},         {"keycode", 28},
        {"lineOrder", 1}, {"m33f", 36},  {"m33d", 72},           {"m44f", 64},       {"m44d", 128},
        {"rational", 8}, {"tiledesc", 9}, {"timecode", 8},       {"v2i", 8},         {"v2f", 8},
        {"v2d", 16},     {"v3i", 12},    {"v3f", 12},            {"v3d", 24}};
    const int nameLength = version & 0x400 ? 255 : 31;
    std::string name, type, channel;
    for (int part = 0; part < 1 << 16; ++part) {
        for (;;) {
            if (!readName(name, nameLength)) return "";  // truncated: OpenEXR reports it
            if (name.empty()) break;                      // the end of this header
            std::int32_t size = 0;
            if (!readName(type, 255) || !readInt(size)) return "";
            auto claims = [&](std::int64_t bytes, const char* what) {
                return "attribute '" + name + "' (" + type + ") claims " + std::to_string(bytes) + " bytes" + what +
                       " where the file has " + std::to_string(left()) + " left";
            };
            if (type == "chlist") {  // channels to an empty name, each a name and 16 bytes
                for (;;) {
                    if (!readName(channel, 256)) return "";
                    if (channel.empty()) break;
                    f.seekg(16, std::ios::cur);
                }
                continue;
            }
            if (type == "preview") {  // width, height, then 4 bytes a texel
                std::int32_t w = 0, h = 0;
                if (!readInt(w) || !readInt(h)) return "";
                const std::int64_t bytes = 4 * std::int64_t(w) * std::int64_t(h);
                if (w < 0 || h < 0 || bytes > left()) return claims(bytes, " of preview");
                f.seekg(std::streamoff(bytes), std::ios::cur);
                continue;
            }
            const auto fixed = std::find_if(std::begin(kFixed), std::end(kFixed), [&](const auto& t) { return type == t.first; });
            if (fixed != std::end(kFixed)) {
                f.seekg(fixed->second, std::ios::cur);
                continue;
            }
            // Sized by the attribute: strings, string and float vectors, unknown types.
            if (size < 0 || size > left()) return claims(size, "");
            if (type == "stringvector")  // its strings, each an int32 size and that many bytes
                for (std::int64_t read = 0; read < size;) {
                    std::int32_t n = 0;
                    if (!readInt(n)) return "";
                    if (n < 0 || n > left()) return claims(n, " for one of its strings");
                    f.seekg(n, std::ios::cur);
                    read += 4 + std::int64_t(n);
                }
            else
                f.seekg(size, std::ios::cur);
        }
        if (!multiPart) return "";
        if (f.peek() == 0) return "";  // the empty header that ends a multi-part file's headers
    }
    return "";
}

// OpenEXR's reader of `path` on a pool of `threads` workers, once the header's declared sizes
// have been checked against the file (headerSizesProblem: OpenEXR allocates them before it
// reads); nullptr with `error` set for a corrupt header.
std::unique_ptr<Imf::MultiPartInputFile> openChecked(const std::string& path, int threads, std::string& error) {
    Imf::setGlobalThreadCount(poolSize(threads));
    if (const std::string problem = headerSizesProblem(path); !problem.empty()) {
        error = "a corrupt header: " + problem;
        return nullptr;
    }
    return std::make_unique<Imf::MultiPartInputFile>(path.c_str());
}

// The header's string attributes, OpenEXR's `comments` named as OpenImageIO names it
// (ImageDescription).
oiio::Strings stringAttributes(const Imf::Header& header) {
    oiio::Strings strings;
    for (auto it = header.begin(); it != header.end(); ++it)
        if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
            strings.emplace_back(std::string(it.name()) == "comments" ? "ImageDescription" : it.name(), s->value());
    return strings;
}

}  // namespace

bool readExr(const std::string& path, oiio::Header& h, const oiio::Allocate& allocate, int threads, bool& opened,
             std::string& error, const std::string& wantedPart) {
    opened = false;
    try {
        const std::unique_ptr<Imf::MultiPartInputFile> checked = openChecked(path, threads, error);
        if (!checked) return false;
        Imf::MultiPartInputFile& file = *checked;
        opened = true;
        const int partIndex = choosePart(file, path, wantedPart, h.notes);
        const Imf::Header& header = file.header(partIndex);
        h.fileFormat = "openexr";
        // The image is the display window; only the pixels of the data window are stored, and
        // the two may differ (OpenEXR, "Technical Introduction", "Data Window and Display
        // Window": the display window is the boundary of the image, the data window the
        // region for which pixel data are available, which may be smaller, larger or offset).
        // The display window's pixels outside the data window are read as 0; stored pixels
        // outside the display window are not read. So the image's shape, and with it the
        // detection of its format from the aspect ratio, follows the display window.
        const Imath::Box2i dw = header.dataWindow(), disp = header.displayWindow();
        h.width = disp.max.x - disp.min.x + 1;
        h.height = disp.max.y - disp.min.y + 1;
        Imath::Box2i in(Imath::V2i(std::max(dw.min.x, disp.min.x), std::max(dw.min.y, disp.min.y)),
                        Imath::V2i(std::min(dw.max.x, disp.max.x), std::min(dw.max.y, disp.max.y)));
        const auto box = [](const Imath::Box2i& b) {
            return "(" + std::to_string(b.min.x) + "," + std::to_string(b.min.y) + ")-(" + std::to_string(b.max.x) + "," +
                   std::to_string(b.max.y) + ")";
        };
        if (dw != disp) {
            h.storedWidth = dw.max.x - dw.min.x + 1;
            h.storedHeight = dw.max.y - dw.min.y + 1;
            if (in.isEmpty())
                throw Error(Error::Kind::Input, "'" + path + "': the data window " + box(dw) +
                                                    " lies outside the display window " + box(disp) +
                                                    ": none of the stored pixels is part of the image");
            // The display window's pixels outside the data window cost memory but hold no data:
            // one whose stored part is less than 1/64 of it is refused, so that a small file with
            // a huge display window cannot claim gigabytes of zeros.
            const double shown = double(h.width) * double(h.height);
            const double held = double(in.max.x - in.min.x + 1) * double(in.max.y - in.min.y + 1);
            if (shown > 64.0 * held)
                throw Error(Error::Kind::Input, "'" + path + "': the display window " + box(disp) + " (" +
                                                    std::to_string(h.width) + "x" + std::to_string(h.height) +
                                                    ") is more than 64 times the stored pixels inside it (data window " +
                                                    box(dw) + "); refused as implausible");
            const bool inside = in == dw;
            h.notes.push_back("the data window " + box(dw) + " differs from the display window " + box(disp) +
                              ": read as the display window's " + std::to_string(h.width) + "x" +
                              std::to_string(h.height) +
                              (inside ? std::string(", 0 where no pixel is stored")
                                      : std::string(", the stored pixels outside it left out") +
                                            (in == disp ? "" : " and 0 where no pixel is stored")) +
                              " (OpenEXR: the display window is the image)");
        }
        h.deep = header.hasType() && Imf::isDeepData(header.type());
        static constexpr const char* kCompressionNames[] = {"none", "rle",  "zips", "zip",  "piz",
                                                            "pxr24", "b44", "b44a", "dwaa", "dwab"};
        const int method = int(header.compression());
        h.compression = method >= 0 && method < int(std::size(kCompressionNames)) ? kCompressionNames[method] : "other";
        std::vector<Channel> channels;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            Channel c{it.name(), "", it.name(), it.channel().type};
            if (const auto dot = c.name.find_last_of('.'); dot != std::string::npos) {
                c.layer = c.name.substr(0, dot + 1);
                c.suffix = c.name.substr(dot + 1);
            }
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1) {
                error = "subsampled channels are not supported (channel \"" + c.name + "\")";
                return false;
            }
            channels.push_back(std::move(c));
        }
        sortLikeOiio(channels);
        // OpenImageIO's merged type: one type as it is, else float (half and uint both fit).
        bool same = true;
        for (const Channel& c : channels) {
            h.channelNames.push_back(c.name);
            same &= c.type == channels.front().type;
        }
        const Imf::PixelType type = channels.empty() || !same ? Imf::FLOAT : channels.front().type;
        h.pixelType = type == Imf::HALF ? "half" : type == Imf::UINT ? "uint" : "float";
        h.integer = type == Imf::UINT;
        if (const auto* env = header.findTypedAttribute<Imf::EnvmapAttribute>("envmap"))
            h.exrEnvmap = env->value() == Imf::ENVMAP_LATLONG ? "latlong" : env->value() == Imf::ENVMAP_CUBE ? "cube" : "";
        h.strings = stringAttributes(header);

        int n = 0;
        float* data = allocate(h, n);
        if (!data) return true;
        Imf::InputPart part(file, partIndex);
        // Where the rows in.min.y..in.max.y go: straight into the image when the data window
        // lies inside the display window (texel (x, y) of the file at (x - disp.min.x, y -
        // disp.min.y)), else into a buffer as wide as the data window, copied from below.
        const bool direct = in == dw;
        const int stageWidth = direct ? h.width : dw.max.x - dw.min.x + 1, rows = in.max.y - in.min.y + 1;
        const int originX = direct ? disp.min.x : dw.min.x, originY = direct ? disp.min.y : in.min.y;
        std::vector<float> stage;
        if (direct && dw != disp) std::fill(data, data + std::size_t(h.width) * std::size_t(h.height) * std::size_t(n), 0.0f);
        if (!direct) stage.assign(std::size_t(stageWidth) * std::size_t(rows) * std::size_t(n), 0.0f);
        float* target = direct ? data : stage.data();
        const std::size_t targetPixels = direct ? std::size_t(h.width) * std::size_t(h.height)
                                                : std::size_t(stageWidth) * std::size_t(rows);
        Imf::FrameBuffer fb;
        const std::size_t px = sizeof(float) * std::size_t(n), row = px * std::size_t(stageWidth);
        // The slice's base is where texel (0, 0) of the file would be.
        char* base = reinterpret_cast<char*>(target) - std::ptrdiff_t(originX) * std::ptrdiff_t(px) -
                     std::ptrdiff_t(originY) * std::ptrdiff_t(row);
        std::vector<std::vector<std::uint32_t>> uints;  // uint channels: read as stored, normalised below
        for (int c = 0; c < n; ++c) {
            const Channel& ch = channels[std::size_t(c)];
            if (ch.type == Imf::UINT && h.integer) {
                uints.emplace_back(targetPixels);
                const std::size_t urow = sizeof(std::uint32_t) * std::size_t(stageWidth);
                char* ub = reinterpret_cast<char*>(uints.back().data()) -
                           std::ptrdiff_t(originX) * std::ptrdiff_t(sizeof(std::uint32_t)) -
                           std::ptrdiff_t(originY) * std::ptrdiff_t(urow);
                fb.insert(ch.name, Imf::Slice(Imf::UINT, ub, sizeof(std::uint32_t), urow));
            } else {
                fb.insert(ch.name, Imf::Slice(Imf::FLOAT, base + sizeof(float) * std::size_t(c), px, row));
            }
        }
        part.setFrameBuffer(fb);
        part.readPixels(in.min.y, in.max.y);
        // OpenImageIO reads uint channels as normalised values (x / (2^32 - 1)).
        for (int c = 0, u = 0; c < n && h.integer; ++c, ++u)
            for (std::size_t i = 0; i < uints[std::size_t(u)].size(); ++i)
                target[i * std::size_t(n) + std::size_t(c)] = float(double(uints[std::size_t(u)][i]) / 4294967295.0);
        if (!direct) {
            std::fill(data, data + std::size_t(h.width) * std::size_t(h.height) * std::size_t(n), 0.0f);
            const std::size_t span = std::size_t(in.max.x - in.min.x + 1) * std::size_t(n);
            for (int y = in.min.y; y <= in.max.y; ++y)
                std::copy_n(stage.data() + (std::size_t(y - originY) * std::size_t(stageWidth) + std::size_t(in.min.x - originX)) * std::size_t(n),
                            span,
                            data + (std::size_t(y - disp.min.y) * std::size_t(h.width) + std::size_t(in.min.x - disp.min.x)) * std::size_t(n));
        }
        return true;
    } catch (const Error&) {
        throw;  // from `allocate` (the header's own checks) or from the choice of part
    } catch (const std::bad_alloc&) {
        throw;  // the caller knows what the memory was for; the file is not to blame
    } catch (const std::exception& e) {
        error = e.what();
        return false;
    }
}

bool readExrMipLevels(const std::string& path, std::vector<Image>& levels, oiio::Strings& strings, int threads,
                      std::string& error) {
    try {
        const std::unique_ptr<Imf::MultiPartInputFile> checked = openChecked(path, threads, error);
        if (!checked) return false;
        Imf::MultiPartInputFile& file = *checked;
        const Imf::Header& header = file.header(0);
        if (!header.hasTileDescription() || header.tileDescription().mode != Imf::MIPMAP_LEVELS) {
            error = "not a tiled file with mip levels (OpenEXR's MIPMAP_LEVELS)";
            return false;
        }
        const Imf::ChannelList& cl = header.channels();
        std::vector<std::string> names;
        if (cl.findChannel("R") && cl.findChannel("G") && cl.findChannel("B")) names = {"R", "G", "B"};
        else if (cl.findChannel("Y")) names = {"Y"};
        else {
            error = "neither R, G, B nor Y channels";
            return false;
        }
        if (cl.findChannel("A")) names.push_back("A");
        strings = stringAttributes(header);
        Imf::TiledInputPart part(file, 0);
        const int n = int(names.size());
        levels.clear();
        for (int l = 0; l < part.numLevels(); ++l) {
            const Imath::Box2i b = part.dataWindowForLevel(l);
            const int w = b.max.x - b.min.x + 1, h = b.max.y - b.min.y + 1;
            Image img(w, h, n);
            Imf::FrameBuffer fb;
            const std::size_t px = sizeof(float) * std::size_t(n), row = px * std::size_t(w);
            char* base = reinterpret_cast<char*>(img.data()) - std::ptrdiff_t(b.min.x) * std::ptrdiff_t(px) -
                         std::ptrdiff_t(b.min.y) * std::ptrdiff_t(row);
            for (int c = 0; c < n; ++c)
                fb.insert(names[std::size_t(c)], Imf::Slice(Imf::FLOAT, base + sizeof(float) * std::size_t(c), px, row));
            part.setFrameBuffer(fb);
            part.readTiles(0, part.numXTiles(l) - 1, 0, part.numYTiles(l) - 1, l);
            levels.push_back(std::move(img));
        }
        return true;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        error = e.what();
        return false;
    }
}

namespace {

// One row of `width` texels of `channels` floats (`step` floats apart) in the file's pixel type
// at `d`: OpenEXR's writer converts no pixel types, so halves are made here (round to nearest
// even), finite values beyond the half range clamped to +-65504 rather than made infinite.
void encodeRow(const float* s, std::ptrdiff_t step, int width, int channels, bool toHalf, char* d) {
    for (int x = 0; x < width; ++x, s += step)
        for (int c = 0; c < channels; ++c) {
            const float v = s[c];
            if (toHalf) {
                const half hv(std::isfinite(v) && std::abs(v) > 65504.0f ? std::copysign(65504.0f, v) : v);
                std::memcpy(d, &hv, sizeof hv);
                d += sizeof hv;
            } else {
                std::memcpy(d, &v, sizeof v);
                d += sizeof v;
            }
        }
}

// The levels of a tiled MIPMAP_LEVELS file: level 0 from the request's pixels (or `rows`), then
// `levels`, each converted to the file's pixel type whole (encodeRow, as the scanline writer).
template <class Name>
void writeMipmapped(Imf::OStream& stream, const Imf::Header& header, const oiio::WriteRequest& r,
                    const std::vector<Image>& levels, const RowSource* rows, const Name& name, bool& created) {
    Imf::TiledOutputFile out(stream, header, Imf::globalThreadCount());
    created = true;
    if (out.numLevels() != int(levels.size()) + 1)
        throw std::logic_error("writeExr: " + std::to_string(levels.size() + 1) + " mip levels for a file of " +
                               std::to_string(out.numLevels()));
    const bool toHalf = r.type == oiio::PixelType::Half;
    const std::size_t size = toHalf ? sizeof(half) : sizeof(float);
    std::vector<char> buffer;
    for (int l = 0; l < out.numLevels(); ++l) {
        const int w = out.levelWidth(l), h = out.levelHeight(l);
        const Image* level = l > 0 ? &levels[std::size_t(l - 1)] : nullptr;
        if (level && (level->width() != w || level->height() != h || level->channels() != r.channels))
            throw std::logic_error("writeExr: mip level " + std::to_string(l) + " is not " + std::to_string(w) + "x" +
                                   std::to_string(h));
        const std::size_t px = size * std::size_t(r.channels), row = px * std::size_t(w);
        buffer.resize(row * std::size_t(h));
        for (int y = 0; y < h; ++y) {
            std::ptrdiff_t step = r.channels;
            const float* s = level ? level->at(0, y)
                             : r.pixels ? static_cast<const float*>(r.pixels) + std::ptrdiff_t(y) * w * r.channels
                                        : rows->row(y, step);
            encodeRow(s, step, w, r.channels, toHalf, buffer.data() + row * std::size_t(y));
        }
        Imf::FrameBuffer fb;
        for (int c = 0; c < r.channels; ++c)
            fb.insert(name(c), Imf::Slice(toHalf ? Imf::HALF : Imf::FLOAT, buffer.data() + size * std::size_t(c), px, row));
        out.setFrameBuffer(fb);
        out.writeTiles(0, out.numXTiles(l) - 1, 0, out.numYTiles(l) - 1, l);
    }
}

}  // namespace

oiio::WriteStage writeExr(const oiio::WriteRequest& r, const WriteOptions& options, std::string& error,
                          const RowSource* rows, const std::vector<Image>* mipLevels) {
    bool created = false;
    FdOStream stream(r.fd, r.name);
    try {
        const std::string levelProblem = exrCompressionLevelProblem(options.compression, options.compressionLevel);
        if (!levelProblem.empty()) {
            error = "compression level " + std::to_string(options.compressionLevel) + ": " + levelProblem;
            return oiio::WriteStage::Create;
        }
        Imf::setGlobalThreadCount(poolSize(options.threads));
        Imf::Header header(r.width, r.height);
        static constexpr Imf::Compression kCompression[] = {
            Imf::NO_COMPRESSION,    Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION,
            Imf::PIZ_COMPRESSION,   Imf::PXR24_COMPRESSION, Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION,
            Imf::DWAA_COMPRESSION,  Imf::DWAB_COMPRESSION};  // in ExrCompression's order
        header.compression() = kCompression[std::size_t(options.compression)];
        if (options.compressionLevel >= 0) {
            if (options.compression == ExrCompression::Zip || options.compression == ExrCompression::Zips)
                header.zipCompressionLevel() = int(options.compressionLevel);
            else
                header.dwaCompressionLevel() = float(options.compressionLevel);
        }
        header.setType(mipLevels ? Imf::TILEDIMAGE : Imf::SCANLINEIMAGE);
        // Mip-mapped files are tiled (OpenEXR's mip levels live in tiled files only), in the
        // 64 x 64 tiles maketx writes for texture caches.
        if (mipLevels) header.setTileDescription(Imf::TileDescription(64, 64, Imf::MIPMAP_LEVELS, Imf::ROUND_DOWN));
        // OpenEXR's channel names (Technical Introduction, "Channel Names"): Y for grey, Y and A
        // for grey and alpha, else R, G, B, A. (OpenImageIO names two channels R, G, which
        // OpenEXR's readers take for red and green.)
        static const char* const kNames[] = {"R", "G", "B", "A"};
        const auto name = [&](int c) {
            return r.channels <= 2 ? std::string(c == 0 ? "Y" : "A") : std::string(kNames[c]);
        };
        const Imf::PixelType type = r.type == oiio::PixelType::Half ? Imf::HALF : Imf::FLOAT;
        for (int c = 0; c < r.channels; ++c) header.channels().insert(name(c), Imf::Channel(type));
        for (const auto& [k, v] : r.attributes) {
            if (k.rfind("oiio:", 0) == 0 || k == "compression") continue;  // OpenImageIO's controls, not stored
            header.insert(k == "ImageDescription" ? "comments" : k, Imf::StringAttribute(v));
            // OpenImageIO sets OpenEXR's envmap attribute from textureformat.
            if (k == "textureformat" && v == "CubeFace Environment") Imf::addEnvmap(header, Imf::ENVMAP_CUBE);
            if (k == "textureformat" && v == "LatLong Environment") Imf::addEnvmap(header, Imf::ENVMAP_LATLONG);
        }
        // capDate as OpenImageIO writes its DateTime: "YYYY:MM:DD HH:MM:SS", local time; or,
        // when $SOURCE_DATE_EPOCH holds a time (seconds since 1970, reproducible-builds.org),
        // that time in UTC, so that the same conversion gives the same bytes on every run.
        std::time_t now = std::time(nullptr);
        std::tm local{};
        bool fixed = false;
        if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch && *epoch) {
            char* end = nullptr;
            const long long t = std::strtoll(epoch, &end, 10);
            if (*end == '\0' && t >= 0) {
                now = std::time_t(t);
                fixed = gmtime_r(&now, &local) != nullptr;
            }
        }
        if (!fixed) localtime_r(&now, &local);
        char date[32];
        std::strftime(date, sizeof date, "%Y:%m:%d %H:%M:%S", &local);
        Imf::addCapDate(header, date);

        if (mipLevels) {
            writeMipmapped(stream, header, r, *mipLevels, rows, name, created);
            if (stream.error()) {
                error = std::strerror(stream.error());
                return oiio::WriteStage::Finish;
            }
            return oiio::WriteStage::Done;
        }
        Imf::OutputFile out(stream, header, Imf::globalThreadCount());
        created = true;
        // Halves are made here (encodeRow).
        const std::size_t size = type == Imf::HALF ? sizeof(half) : sizeof(float);
        const std::size_t px = size * std::size_t(r.channels), row = px * std::size_t(r.width);
        auto insertSlices = [&](char* base) {
            Imf::FrameBuffer fb;
            for (int c = 0; c < r.channels; ++c)
                fb.insert(name(c), Imf::Slice(type, base + size * std::size_t(c), px, row));
            out.setFrameBuffer(fb);
        };
        if (r.pixels && type == Imf::FLOAT) {  // the caller's floats as they are
            insertSlices(const_cast<char*>(static_cast<const char*>(r.pixels)));
            out.writePixels(r.height);
        } else {
            // Blocks of rows converted into one buffer, each written before the next is made:
            // enough rows per block for every thread of OpenEXR's pool to compress its own
            // chunks (ZIP's are 16 rows, PIZ's and DWAB's 32, DWAA's 32; 64 per thread covers
            // them all).
            const int block = std::min(r.height, 64 * std::max(1, Imf::globalThreadCount()));
            std::vector<char> buffer(row * std::size_t(block));
            const float* whole = static_cast<const float*>(r.pixels);
            const std::ptrdiff_t rowFloats = std::ptrdiff_t(r.width) * r.channels;
            for (int y0 = 0; y0 < r.height; y0 += block) {
                const int n = std::min(block, r.height - y0);
                for (int j = 0; j < n; ++j) {
                    std::ptrdiff_t step = r.channels;
                    const float* s = whole ? whole + std::ptrdiff_t(y0 + j) * rowFloats : rows->row(y0 + j, step);
                    encodeRow(s, step, r.width, r.channels, type == Imf::HALF, buffer.data() + row * std::size_t(j));
                }
                // OpenEXR addresses row y at base + y * yStride: the block's rows start at y0.
                insertSlices(reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(buffer.data()) - row * std::size_t(y0)));
                out.writePixels(n);
            }
        }
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        error = e.what();
        return created ? oiio::WriteStage::Pixels : oiio::WriteStage::Create;
    }
    // The destructor has written the line-offset table by now.
    if (stream.error()) {
        error = std::strerror(stream.error());
        return oiio::WriteStage::Finish;
    }
    return oiio::WriteStage::Done;
}

}  // namespace envmap::io

namespace envmap {

std::string exrCompressionLevelProblem(ExrCompression compression, double level) {
    if (level < 0) return "";
    const std::string name(modeName(compression));
    switch (compression) {
        case ExrCompression::Zip:
        case ExrCompression::Zips:
            return level == std::floor(level) && level <= 9 ? "" : name + " takes zlib's levels 0-9";
        case ExrCompression::Dwaa:
        case ExrCompression::Dwab:
            return level > 0 && std::isfinite(level) ? "" : name + " takes a level above 0 (OpenEXR's default 45)";
        default:
            return name + " has no level (only zip, zips, dwaa and dwab do)";
    }
}

}  // namespace envmap
