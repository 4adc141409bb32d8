// Image files: header checks, decoding to linear float, encoding, and atomic writes
// (temporary sibling + rename(2)). OpenEXR files go through OpenEXR (exr.cpp); every other
// format through the OpenImageIO module (src/oiio/api.h), loaded when such a file is first met:
// an OpenEXR file is recognised by its magic number on read and by the extension .exr on
// write. Both back-ends fill the same oiio::Header, so the checks below see one shape.
//
// Channels: OpenEXR's are taken by name (planChannels: R, G, B, A, Y; a missing colour channel
// is 0, other channels are left out, each with a warning); other formats' 1 to 4 channels are
// grey, grey+alpha, RGB, RGBA, and more are read as their first four when they are R, G, B, A
// (or three when R, G, B) and refused otherwise.
// Alpha is carried as a plain channel: never premultiplied or divided (OIIO is asked to keep
// PNG/TIFF alpha unassociated), never colour-transformed. Formats that cannot store alpha
// (JPEG, Radiance HDR) get the colour channels only (WriteReport::alphaDropped); HDR, which
// is RGB only, gets grey replicated into R, G, B.
//
// Replacing a file: the temporary takes the mode of the file it replaces (and its owner and
// group where this process may set them), and a symbolic link is followed: the temporary is
// written beside the link's final target and renamed onto it, so the link stays a link. Other
// hard links of a replaced file keep the earlier contents (WriteReport::hardLinksDetached).
//
// Tags: string attributes envmap:format/layout/grid/colorspace. PNG and EXR keep arbitrary
// string attributes; JPEG and TIFF do not, so there the same "key=value" list also goes into
// ImageDescription, which is parsed on read. Radiance HDR keeps neither: its layout comes
// from the aspect ratio.
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/io.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <fcntl.h>
#include <sys/stat.h>
#include <filesystem>
#include <sstream>
#include <unistd.h>

namespace envmap {

namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& path) { return "'" + path + "'"; }

std::string trimMessage(std::string m) {
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    std::replace(m.begin(), m.end(), '\n', ';');
    return m.empty() ? "no details given" : m;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string extensionOf(const std::string& path) {
    const std::string name = fs::path(path).filename().string();
    const auto dot = name.find_last_of('.');
    return dot == std::string::npos ? "" : lower(name.substr(dot));
}

// Tag values from the attributes themselves or, failing that, from ImageDescription.
struct Tags {
    std::string format, layout, grid, colorspace, convention;
};

Tags readTags(const oiio::Header& spec) {
    Tags t;
    auto get = [&](const char* key) { return spec.get(key); };
    t.format = get("envmap:format");
    t.layout = get("envmap:layout");
    t.grid = get("envmap:grid");
    t.colorspace = get("envmap:colorspace");
    t.convention = get("envmap:convention");
    const std::string desc = get("ImageDescription");
    if (desc.find("envmap:") != std::string::npos) {
        std::istringstream in(desc);
        std::string token;
        while (in >> token) {
            const auto eq = token.find('=');
            if (token.rfind("envmap:", 0) != 0 || eq == std::string::npos) continue;
            const std::string key = token.substr(7, eq - 7), value = token.substr(eq + 1);
            if (key == "format" && t.format.empty()) t.format = value;
            else if (key == "layout" && t.layout.empty()) t.layout = value;
            else if (key == "grid" && t.grid.empty()) t.grid = value;
            else if (key == "colorspace" && t.colorspace.empty()) t.colorspace = value;
            else if (key == "convention" && t.convention.empty()) t.convention = value;
        }
    }
    return t;
}

// The upper-case extension, for messages about a format ("PNG").
std::string formatWord(const std::string& path) {
    std::string e = extensionOf(path);
    if (e.empty()) return "this";
    e.erase(0, 1);
    for (char& c : e) c = char(std::toupper(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace

io::Magic io::readMagic(const std::string& path) {
    Magic m;
    std::ifstream f(path, std::ios::binary);
    f.read(reinterpret_cast<char*>(m.bytes), sizeof m.bytes);
    m.size = std::size_t(std::max<std::streamsize>(f.gcount(), 0));
    return m;
}

namespace {

// PNG's chunks ("PNG Specification", 5.3: a 4-byte big-endian length, a type, the data and a
// CRC) walked to IEND: "" when every chunk's length fits within the file, else what does not.
// libpng allocates a text chunk of its declared length before reading it (png_read_info), so a
// few corrupt bytes would make it ask for gigabytes; such files are refused first.
std::string pngChunksProblem(const std::string& path, const io::Magic& magic) {
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (magic.size < 8 || std::memcmp(magic.bytes, kSignature, 8) != 0) return "";
    std::ifstream f(path, std::ios::binary);
    f.seekg(0, std::ios::end);
    const std::streamoff size = f.tellg();
    f.seekg(8);
    for (unsigned char c[8]; f.read(reinterpret_cast<char*>(c), 8);) {
        const std::uint32_t length = std::uint32_t(c[0]) << 24 | std::uint32_t(c[1]) << 16 | std::uint32_t(c[2]) << 8 | c[3];
        const std::string type(reinterpret_cast<const char*>(c + 4), 4);
        const std::streamoff left = size - f.tellg();
        if (std::streamoff(length) + 4 > left)
            return "the PNG chunk '" + type + "' claims " + std::to_string(length) + " bytes where the file has " +
                   std::to_string(std::max<std::streamoff>(left - 4, 0)) + " left";
        if (type == "IEND") return "";
        f.seekg(std::streamoff(length) + 4, std::ios::cur);
    }
    return "";
}

// Reads a file's header and, if `allocate` asks for them, its pixels, through OpenEXR or the
// OpenImageIO module. Every failure is Error(Input) naming the file and the reason (or
// Error(Unsupported) when a file that is not OpenEXR meets a missing module).
oiio::Header readFile(const std::string& path, const oiio::Allocate& allocate, int threads, const std::string& part = "") {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw Error(Error::Kind::Input, quoted(path) + ": no such file");
    if (fs::is_directory(st)) throw Error(Error::Kind::Input, quoted(path) + ": is a directory, not an image file");
    // A FIFO, device or socket is never opened: reading one may block for ever or never end.
    if (!fs::is_regular_file(st))
        throw Error(Error::Kind::Input, quoted(path) + ": is not a regular file (a FIFO, device or socket), not an image file");
    if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0)
        throw Error(Error::Kind::Input, quoted(path) + ": the file is empty");
    oiio::Header h;
    bool opened = false;
    std::string error;
    const io::Magic magic = io::readMagic(path);
    const bool exr = io::isOpenExr(magic);
    if (!exr && !part.empty())
        throw Error(Error::Kind::Usage, quoted(path) + ": a part (" + part + ") is chosen in multi-part OpenEXR files only");
    // The texture containers by their magic numbers (io/ktx2.cpp, io/dds.cpp); a DDS of a texel
    // format that reader leaves out goes to OpenImageIO.
    const char* container = nullptr;
    bool ok = false, handled = false;
    if (exr) {
        ok = io::readExr(path, h, allocate, threads, opened, error, part);
    } else if (io::isKtx2(magic)) {
        container = "KTX2 file";
        ok = io::readKtx2(path, h, allocate, opened, error);
    } else if (io::isDds(magic)) {
        ok = io::readDds(path, h, allocate, opened, error, handled);
        if (handled) container = "DDS file";
        else h = {};
    }
    if (!exr && !container) {
        if (const std::string problem = pngChunksProblem(path, magic); !problem.empty())
            throw Error(Error::Kind::Input, quoted(path) + ": a corrupt PNG file: " + problem);
        ok = oiio::module("reading " + quoted(path) + " (" + formatWord(path) + " file)").read(path, h, allocate, opened, error);
    }
    if (ok) return h;
    if (container)
        throw Error(Error::Kind::Input, quoted(path) + ": " + (opened ? "cannot read this " : "not a readable ") +
                                            container + " (" + trimMessage(error) + ")");
    if (!opened)
        throw Error(Error::Kind::Input, quoted(path) + ": not a readable " + (exr ? "OpenEXR file" : "image") + " (" +
                                            trimMessage(error) +
                                            "); expected EXR, HDR, PNG, JPEG, TIFF, KTX2, DDS or another format OpenImageIO reads");
    throw Error(Error::Kind::Input, quoted(path) + ": cannot read the pixels (" + trimMessage(error) +
                                        "); the file is truncated or corrupt");
}

// Which of the file's channels become the image's: the leading `read` channels (in
// OpenImageIO's order) are decoded, and channel k of the image is decoded channel source[k],
// or 0 where source[k] < 0.
struct ChannelPlan {
    int read = 0, channels = 0;
    int source[4] = {0, 1, 2, 3};
    std::vector<std::string> notes;
    bool identity() const {
        if (read != channels) return false;
        for (int k = 0; k < channels; ++k)
            if (source[k] != k) return false;
        return true;
    }
};

std::string joined(const std::vector<std::string>& names, std::size_t most = 8) {
    std::string s;
    for (std::size_t i = 0; i < names.size() && i < most; ++i) s += (i ? "," : "") + names[i];
    return s + (names.size() > most ? ",..." : "");
}

// OpenEXR names its channels (Technical Introduction, "Channel Names"; "Interpreting OpenEXR
// Images", "Channel Names"): R, G, B are red, green and blue, A is alpha, Y is luminance, and a
// layer's channels are "layer.R", ...; other names (Z, X, U, ...) are not colour. The image is
// read from the channels without a layer, or from the one layer when every channel has it:
//   R, G and/or B (and A): RGB(A); a colour channel the file lacks is 0, with a note (as
//     OpenEXR's RGBA interface, ImfRgbaFile, fills it);
//   Y (and A) without R, G, B: grey (and alpha); X, Y, Z together are CIE XYZ and refused;
//   a file of one channel, whatever its name: grey;
//   R, G in a file carrying this library's envmap:format tag: grey and alpha, as its writer
//     named them before it wrote Y, A;
//   anything else is refused, naming the channels.
// Channels left out are named in a note. Alpha is only a channel named A: R,G,B,Z reads as RGB.
// Other formats' channels are positional: 1 to 4 are grey, grey+alpha, RGB, RGBA; more are
// read as their first four when they are R, G, B, A (or three when R, G, B), else refused.
ChannelPlan planChannels(const std::string& path, const oiio::Header& spec) {
    const int n = int(spec.channelNames.size());
    auto name = [&](int i) { return spec.channelNames[std::size_t(i)]; };
    const std::vector<std::string>& all = spec.channelNames;
    ChannelPlan plan;
    if (spec.fileFormat != "openexr") {
        if (n >= 1 && n <= 4) {
            plan.read = plan.channels = n;
            return plan;
        }
        if (n > 4 && name(0) == "R" && name(1) == "G" && name(2) == "B") {
            plan.read = plan.channels = name(3) == "A" ? 4 : 3;
            return plan;
        }
        throw Error(Error::Kind::Input, quoted(path) + ": " + std::to_string(n) + " channels (" + joined(all) +
                                            "); expected 1 to 4 channels, or R,G,B[,A] first");
    }
    if (n == 0) throw Error(Error::Kind::Input, quoted(path) + ": the file has no channels");
    const auto layerOf = [&](int i) {
        const std::string s = name(i);
        const auto dot = s.find_last_of('.');
        return dot == std::string::npos ? std::string() : s.substr(0, dot + 1);
    };
    const auto suffixOf = [&](int i) { return name(i).substr(layerOf(i).size()); };
    std::string layer = layerOf(0);  // OpenImageIO's order puts channels without a layer first
    for (int i = 1; i < n && !layer.empty(); ++i)
        if (layerOf(i) != layer) {
            std::vector<std::string> layers;
            for (int j = 0; j < n; ++j)
                if (std::find(layers.begin(), layers.end(), layerOf(j)) == layers.end()) layers.push_back(layerOf(j));
            throw Error(Error::Kind::Input, quoted(path) + ": channels " + joined(all) + ": every channel is in a layer (" +
                                                joined(layers) + ") and none is the image's; expected R,G,B[,A] or "
                                                                 "Y[,A] without a layer, or a file of one layer");
        }
    const auto find = [&](const char* suffix) {
        for (int i = 0; i < n; ++i)
            if (layerOf(i) == layer && suffixOf(i) == suffix) return i;
        return -1;
    };
    const int r = find("R"), g = find("G"), b = find("B"), a = find("A"), y = find("Y");
    const int x = find("X"), z = find("Z");
    const std::string what = quoted(path) + ": channels " + joined(all);
    if (n == 2 && r == 0 && g == 1 && !spec.get("envmap:format").empty()) {
        plan.read = plan.channels = 2;  // grey and alpha as this library wrote them before
        return plan;
    }
    std::vector<int> used;
    if (n == 1) {
        plan.channels = 1;
        plan.source[0] = 0;
        used.push_back(0);
    } else if (r >= 0 || g >= 0 || b >= 0) {
        plan.channels = a >= 0 ? 4 : 3;
        const int src[4] = {r, g, b, a};
        std::vector<std::string> missing;
        for (int k = 0; k < plan.channels; ++k) {
            plan.source[k] = src[k];
            if (src[k] >= 0) used.push_back(src[k]);
            else missing.push_back(std::string(1, "RGB"[k]));
        }
        if (!missing.empty())
            plan.notes.push_back(what + ": no " + joined(missing) + " channel" + (missing.size() > 1 ? "s" : "") +
                                 ", read as 0 (R,G,B" + (a >= 0 ? ",A" : "") + " with " + joined(missing) + " = 0)");
    } else if (y >= 0 && x >= 0 && z >= 0) {
        throw Error(Error::Kind::Input, what + ": X,Y,Z are CIE XYZ, not RGB; convert to R,G,B first (expected "
                                               "R,G,B[,A] or Y[,A])");
    } else if (y >= 0) {
        plan.channels = a >= 0 ? 2 : 1;
        plan.source[0] = y;
        plan.source[1] = a;
        used.push_back(y);
        if (a >= 0) used.push_back(a);
    } else {
        throw Error(Error::Kind::Input, what + ": neither R,G,B (colour) nor Y (luminance)" +
                                            (a < 0 && n == 4 ? std::string(", and ") + name(3) + " is not alpha (A)" : "") +
                                            "; expected R,G,B[,A], Y[,A] or one channel");
    }
    for (int k = 0; k < plan.channels; ++k) plan.read = std::max(plan.read, plan.source[k] + 1);
    std::vector<std::string> left;
    for (int i = 0; i < n; ++i)
        if (std::find(used.begin(), used.end(), i) == used.end()) left.push_back(name(i));
    if (!left.empty()) {
        std::vector<std::string> taken;
        for (int k = 0; k < plan.channels; ++k)
            if (plan.source[k] >= 0) taken.push_back(name(plan.source[k]));
        plan.notes.push_back(what + ": read " + joined(taken) + "; left out " + joined(left) +
                             (a < 0 && (r >= 0 || g >= 0 || b >= 0 || y >= 0) ? " (alpha is only a channel named A)" : ""));
    }
    return plan;
}

// How many times its size a file's pixels can be, stored at the header's pixel type, at most:
// what each codec can reach on a constant image, with a margin. OpenEXR: none 1; RLE 64 (a run
// of up to 128 bytes in 2); ZIP, ZIPS, PXR24 and PIZ end in deflate or Huffman coding, and
// deflate cannot exceed 1032:1 (RFC 1951: 258 bytes per match of at least 2 bits); B44A 32
// bytes in 3; DWAA/DWAB run-length code their DCT coefficients before deflate: a constant float
// image of 4096 x 2048 measured 21873:1. Other formats: PNG and TIFF deflate (1032:1, times 8
// for 1-bit samples), JPEG, Radiance RLE and others stay below the generic bound.
double compressionBound(const oiio::Header& spec) {
    const std::string& c = spec.compression;
    if (c == "none") return 2;
    if (c == "rle") return 128;
    if (c == "zip" || c == "zips" || c == "pxr24" || c == "piz") return 2048;
    if (c == "b44" || c == "b44a") return 32;
    if (c == "dwaa" || c == "dwab") return 1 << 17;
    if (!c.empty()) return 1 << 17;  // a codec added to OpenEXR later
    return 16384;
}

double storedBytesPerChannel(const oiio::Header& spec) {
    if (spec.bitsPerSample > 0 && spec.bitsPerSample < 8) return spec.bitsPerSample / 8.0;
    const std::string& t = spec.pixelType;
    if (t == "uint8" || t == "int8") return 1;
    if (t == "half" || t == "uint16" || t == "int16") return 2;
    if (t == "b10g11r11" || t == "e5b9g9r9") return 4.0 / 3.0;  // three channels in 32 bits
    if (t == "double") return 8;
    return 4;
}

std::string byteCount(double bytes) {
    char b[32];
    if (bytes >= 1e9) std::snprintf(b, sizeof b, "%.1f GB", bytes / 1e9);
    else if (bytes >= 1e6) std::snprintf(b, sizeof b, "%.1f MB", bytes / 1e6);
    else if (bytes >= 1e3) std::snprintf(b, sizeof b, "%.1f KB", bytes / 1e3);
    else std::snprintf(b, sizeof b, "%.0f bytes", bytes);
    return b;
}

// Refuses shapes that cannot be held, and headers that claim more pixels than the file can
// hold (compressionBound), before anything is allocated.
void checkHeader(const std::string& path, const oiio::Header& spec, int channels, std::uintmax_t fileSize) {
    if (spec.deep) throw Error(Error::Kind::Input, quoted(path) + ": deep images are not supported");
    if (spec.depth > 1) throw Error(Error::Kind::Input, quoted(path) + ": volume images are not supported");
    if (spec.width <= 0 || spec.height <= 0)
        throw Error(Error::Kind::Input, quoted(path) + ": the header gives size " + std::to_string(spec.width) +
                                            "x" + std::to_string(spec.height) + "; expected a positive size");
    try {
        checkImageSize(spec.width, spec.height, channels, "image");
    } catch (const Error& e) {
        throw Error(Error::Kind::Input, quoted(path) + ": " + e.what());
    }
    const double stored = double(spec.storedWidth > 0 ? spec.storedWidth : spec.width) *
                          double(spec.storedHeight > 0 ? spec.storedHeight : spec.height) *
                          double(spec.channelNames.size()) * storedBytesPerChannel(spec);
    const double bound = compressionBound(spec);
    if (fileSize > 0 && stored > double(fileSize) * bound)
        throw Error(Error::Kind::Input, quoted(path) + ": the header claims " +
                                            std::to_string(spec.storedWidth > 0 ? spec.storedWidth : spec.width) + "x" +
                                            std::to_string(spec.storedHeight > 0 ? spec.storedHeight : spec.height) +
                                            " pixels (" + byteCount(stored) +
                                            " of data) but the file has " + byteCount(double(fileSize)) +
                                            ", more than " + (spec.compression.empty() ? std::string("its format")
                                                                                       : spec.compression + " compression") +
                                            " can hold (at most " + std::to_string(std::llround(bound)) +
                                            ":1); the file is corrupt");
    // The float copy must fit in memory next to the decoder's own buffer.
    const double bytes = double(spec.width) * double(spec.height) * double(channels) * sizeof(float);
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && pageSize > 0 && bytes > double(pages) * double(pageSize) / 2)
        throw Error(Error::Kind::Input, quoted(path) + ": " + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + " needs " +
                                            std::to_string(std::llround(bytes / (1 << 20))) +
                                            " MiB as float, more than half of this machine's memory");
}

// The colour space integer (or explicitly tagged) pixels are decoded from.
std::string decodeSpace(const oiio::Header& spec, const Tags& tags, const std::string& requested,
                        const std::string& path) {
    if (!requested.empty()) return io::canonicalColorspace(requested, "colour space for " + quoted(path));
    // Float files tagged linear (what this library writes) are linear without asking OpenColorIO,
    // whose config would otherwise be parsed for every such file.
    if (!spec.integer && tags.colorspace == io::kLinear) return io::kLinear;
    if (std::string c = io::tryCanonicalColorspace(tags.colorspace); !c.empty()) return c;
    if (spec.integer) {
        if (std::string c = io::tryCanonicalColorspace(spec.get("oiio:ColorSpace"));
            !c.empty())
            return c;
        return io::kSrgb;
    }
    return io::kLinear;
}

FileInfo infoFrom(const std::string& path, const oiio::Header& spec) {
    FileInfo fi;
    fi.path = path;
    fi.fileFormat = spec.fileFormat;
    fi.width = spec.width;
    fi.height = spec.height;
    fi.channels = int(spec.channelNames.size());
    fi.pixelType = spec.pixelType;
    // OpenEXR's `envmap` attribute as OpenEXR reads it (exr.cpp). OpenImageIO maps it to
    // "textureformat", but a string attribute of that name (which OpenImageIO writes next to
    // it, and exrenvmap copies from its input) overrides it, so that name is not read.
    fi.exrEnvmap = spec.exrEnvmap;
    const Tags t = readTags(spec);
    fi.taggedFormat = parseFormat(t.format);
    fi.taggedLayout = parseLayout(t.layout);
    if (fi.taggedLayout == Layout::Auto) fi.taggedLayout.reset();
    fi.taggedGrid = parseGrid(t.grid);
    fi.taggedConvention = parseMode<Convention>(t.convention);
    // OpenEXR tools (exrenvmap) copy every input attribute, ours included, into their output
    // and set their own envmap attribute: tags that contradict it describe the input of such
    // a conversion, not this file.
    const std::optional<Format> exrFormat = formatOfExrEnvmap(fi.exrEnvmap);
    const bool stale = exrFormat && fi.taggedFormat && *fi.taggedFormat != *exrFormat;
    if (stale) {
        fi.taggedFormat.reset();
        fi.taggedLayout.reset();
        fi.taggedGrid.reset();
        fi.taggedConvention.reset();
    }
    if (fi.taggedFormat) fi.decided.format = Decision::Tag;
    if (fi.taggedConvention) fi.decided.convention = Decision::Tag;
    if (fi.taggedLayout) fi.decided.layout = Decision::Tag;
    if (fi.taggedGrid) fi.decided.grid = Decision::Tag;
    if (spec.fileFormat == "ktx2" || spec.fileFormat == "dds") {  // the reader's tags say what the container holds
        if (fi.taggedFormat) fi.decided.format = Decision::Container;
        if (fi.taggedLayout) fi.decided.layout = Decision::Container;
        if (fi.taggedGrid) fi.decided.grid = Decision::Container;
    }
    if (!fi.taggedFormat && !fi.taggedLayout && exrFormat) {
        // OpenEXR's own attribute: ImfEnvmap's conventions (its layout is the format's
        // default for .exr), node grid.
        fi.taggedFormat = exrFormat;
        fi.taggedLayout = defaultLayout(*exrFormat, ".exr");
        fi.decided.format = fi.decided.layout = Decision::EnvmapAttribute;
        if (!fi.taggedGrid) fi.taggedGrid = Grid::Node, fi.decided.grid = Decision::EnvmapAttribute;
    }
    return fi;
}

std::string errnoText(int e) { return std::strerror(e); }

// The file a write of `path` replaces: `path`, or the final target of its chain of symbolic
// links (a dangling link's target included: it will be created there).
std::string resolveLinks(const std::string& path) {
    fs::path p = path;
    for (int hops = 0; hops < 40; ++hops) {  // Linux's MAXSYMLINKS
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(p, ec)) || ec) return p.string();
        const fs::path target = fs::read_symlink(p, ec);
        if (ec) return p.string();
        p = target.is_absolute() ? target : p.parent_path() / target;
    }
    throw Error(Error::Kind::Output, quoted(path) + ": too many levels of symbolic links");
}

// ".NAME" of the temporaries of `path`, NAME cut short (at a UTF-8 character boundary) so that
// ".NAME.tmpPID-N.ext" fits in NAME_MAX bytes (POSIX <limits.h>; 255 on Linux's file systems)
// with the longest PID (pid_max is at most 2^22: 7 digits) and counter (10 digits).
std::string tempStem(const std::string& path) {
    const fs::path p(path);
    const std::string name = p.filename().string(), ext = extensionOf(path);
    const std::size_t reserved = 1 + 4 + 7 + 1 + 10 + ext.size();  // '.', ".tmp", PID, '-', N, ext
    std::size_t keep = name.size();
    if (keep + reserved > NAME_MAX) {
        keep = reserved < NAME_MAX ? NAME_MAX - reserved : 1;
        while (keep > 1 && (static_cast<unsigned char>(name[keep]) & 0xc0) == 0x80) --keep;
    }
    std::string stem(".");  // appended, not "." + name: GCC 12 warns (-Wrestrict) on the inlined operator+
    stem.append(name, 0, keep);
    return stem;
}

std::string tempPathFor(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    std::string name = tempStem(path);
    name += ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1)) + extensionOf(path);
    return (p.parent_path() / name).string();
}

// Leftovers of killed writes of `path`: ".NAME.tmpPID-N.ext" (tempPathFor) whose process
// no longer exists (kill(PID, 0) fails with ESRCH) and whose last write is 10 minutes old, so
// that a live writer elsewhere on a shared file system (whose PID means nothing here) is left
// alone. Removed quietly; returns what went.
std::vector<std::string> removeStaleTemps(const std::string& path) {
    std::vector<std::string> removed;
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::string prefix = tempStem(path);
    prefix += ".tmp";
    const std::string ext = extensionOf(path);
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0 ||
            name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
            continue;
        // PID-N between prefix and extension, digits only.
        const std::string mid = name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
        const auto dash = mid.find('-');
        if (dash == 0 || dash == std::string::npos || dash + 1 == mid.size() ||
            mid.find_first_not_of("0123456789-") != std::string::npos || mid.find('-', dash + 1) != std::string::npos)
            continue;
        const long pid = std::strtol(mid.substr(0, dash).c_str(), nullptr, 10);
        if (pid <= 0 || pid == long(::getpid()) || !(::kill(pid_t(pid), 0) != 0 && errno == ESRCH)) continue;
        std::error_code e2;
        const auto age = fs::file_time_type::clock::now() - fs::last_write_time(it->path(), e2);
        if (e2 || age < std::chrono::minutes(10)) continue;
        if (fs::remove(it->path(), e2) && !e2) removed.push_back(it->path().string());
    }
    return removed;
}

// The temporaries being written, for removeTemporaries() from a signal handler: fixed slots
// of atomics and char arrays, so that the handler reads them with no lock and no allocation
// (POSIX async-signal safety: unlink(2) is safe, malloc and mutexes are not).
struct TempSlot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a live temporary
    char path[PATH_MAX];
};
TempSlot g_temps[64];

void rememberTemp(const std::string& path) noexcept {
    if (path.size() >= PATH_MAX) return;
    for (TempSlot& s : g_temps) {
        int expected = 0;
        if (!s.state.compare_exchange_strong(expected, 1)) continue;
        std::memcpy(s.path, path.c_str(), path.size() + 1);
        s.state.store(2, std::memory_order_release);
        return;
    }
}

void forgetTemp(const std::string& path) noexcept {
    for (TempSlot& s : g_temps)
        if (s.state.load(std::memory_order_acquire) == 2 && path == s.path) s.state.store(0, std::memory_order_release);
}

void removeQuietly(const std::string& path) noexcept {
    forgetTemp(path);
    std::error_code ec;
    fs::remove(path, ec);
}

// Finishes a written temporary: its data on disk (fsync), a non-empty size, and a clean
// close(2), each checked (on NFS a write error may surface only at fsync or close). Returns ""
// or the reason.
std::string finishFile(int fd) {
    std::string why;
    struct stat st {};
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) why = errnoText(errno);  // EINVAL: cannot sync (a pipe)
    else if (::fstat(fd, &st) != 0) why = errnoText(errno);
    else if (st.st_size == 0) why = "nothing was written";
    if (::close(fd) != 0 && why.empty() && errno != EINTR) why = errnoText(errno);
    return why;
}

enum class Encoding { Float, Half, Uint8 };

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading

FileInfo readFileInfo(const std::string& path) {
    const oiio::Header spec = readFile(path, [](const oiio::Header&, int&) -> float* { return nullptr; }, 0);
    // A header that opens but describes no image (a Radiance file of width 0) is refused here as
    // readImage refuses it (checkHeader).
    if (spec.width <= 0 || spec.height <= 0)
        throw Error(Error::Kind::Input, quoted(path) + ": the header gives size " + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + "; expected a positive size");
    FileInfo fi = infoFrom(path, spec);
    fi.colorspace = decodeSpace(spec, readTags(spec), "", path);
    for (const std::string& note : spec.notes) fi.warnings.push_back(quoted(path) + ": " + note);
    try {
        for (std::string& note : planChannels(path, spec).notes) fi.warnings.push_back(std::move(note));
    } catch (const Error&) {
        // a description, not a read: the channels that cannot be read are refused by readImage
    }
    return fi;
}

Image readImage(const std::string& path, const std::string& colorspace, FileInfo* info) {
    return io::readImageFile(path, colorspace, 0, info);
}

Image io::readImageFile(const std::string& path, const std::string& colorspace, int threads, FileInfo* info,
                        const std::string& part) {
    Image img;
    FileInfo fi;
    std::string space;
    ChannelPlan plan;
    const auto allocate = [&](const oiio::Header& spec, int& channels) -> float* {
        plan = planChannels(path, spec);
        channels = plan.read;
        std::error_code ec;
        const std::uintmax_t size = fs::file_size(path, ec);
        checkHeader(path, spec, std::max(plan.read, plan.channels), ec ? 0 : size);
        fi = infoFrom(path, spec);
        space = decodeSpace(spec, readTags(spec), colorspace, path);
        fi.colorspace = space;
        img = Image(spec.width, spec.height, channels);
        return img.data();
    };
    const oiio::Header spec = readFile(path, allocate, threads, part);
    for (const std::string& note : spec.notes) fi.warnings.push_back(quoted(path) + ": " + note);
    for (std::string& note : plan.notes) fi.warnings.push_back(std::move(note));
    if (!plan.identity()) {
        Image mapped(img.width(), img.height(), plan.channels);
        const std::size_t count = img.pixelCount();
        const int from = img.channels(), to = plan.channels;
        const float* s = img.data();
        float* d = mapped.data();
        for (std::size_t i = 0; i < count; ++i, s += from, d += to)
            for (int k = 0; k < to; ++k) d[k] = plan.source[k] >= 0 ? s[plan.source[k]] : 0.0f;
        img = std::move(mapped);
    }
    io::transformColor(img.data(), img.pixelCount(), img.channels(), space, io::kLinear);
    if (info) *info = fi;
    return img;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace io {

RowSource rowsOf(const Image& image) {
    RowSource r;
    r.width = image.width();
    r.height = image.height();
    r.channels = image.channels();
    const float* base = image.data();
    const std::ptrdiff_t rowFloats = std::ptrdiff_t(image.width()) * image.channels(), c = image.channels();
    r.row = [base, rowFloats, c](int y, std::ptrdiff_t& step) {
        step = c;
        return base + std::ptrdiff_t(y) * rowFloats;
    };
    r.contiguous = base;
    return r;
}

namespace {

// Where and how a write of `path` goes, or the Error it fails with before any pixel: the
// file it replaces (links resolved), the OpenImageIO module (null for OpenEXR) and the
// writer's format name.
struct OutputPlan {
    std::string target;
    const oiio::Api* module = nullptr;
    std::string fmt;
};

OutputPlan planOutput(const std::string& path, const WriteOptions& options) {
    OutputPlan plan;
    if (const std::size_t n = fs::path(path).filename().string().size(); n > NAME_MAX)
        throw Error(Error::Kind::Output, quoted(path) + ": the file name is too long (" + std::to_string(n) +
                                             " bytes; at most " + std::to_string(NAME_MAX) + ", NAME_MAX)");
    plan.target = resolveLinks(path);
    const fs::path parent = fs::path(plan.target).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw Error(Error::Kind::Output, quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist");
    if (fs::is_directory(plan.target, ec))
        throw Error(Error::Kind::Output, quoted(path) + ": is a directory");
    // The temporary is created in the folder (POSIX access(2): write and search permission).
    const std::string folder = parent.empty() ? std::string(".") : parent.string();
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw Error(Error::Kind::Output, quoted(path) + ": cannot write into the folder " + quoted(folder) + " (" +
                                             errnoText(errno) + ")");

    // The texture containers are written here (io/ktx2.cpp, io/dds.cpp), from a cube map.
    if (extensionOf(path) == ".ktx2" || extensionOf(path) == ".dds") {
        plan.fmt = extensionOf(path).substr(1);
        return plan;
    }
    const bool exr = extensionOf(path) == ".exr";
    if (exr) {
        const std::string problem = exrCompressionLevelProblem(options.compression, options.compressionLevel);
        if (!problem.empty()) throw Error(Error::Kind::Usage, quoted(path) + ": compression level: " + problem);
    }
    plan.module = exr ? nullptr : &oiio::module("writing " + quoted(path) + " (" + formatWord(path) + " file)");
    std::string error;
    plan.fmt = exr ? "openexr" : plan.module->writerFormat(path, error);
    if (plan.fmt.empty())
        throw Error(Error::Kind::Output, quoted(path) + ": no image writer for the extension '" + extensionOf(path) +
                                             "' (" + trimMessage(error) +
                                             "); expected .exr, .hdr, .png, .jpg, .tif or another OpenImageIO format");
    if (!options.colorspace.empty()) (void)canonicalColorspace(options.colorspace, "colour space for " + quoted(path));
    return plan;
}

// Creates the temporary `temp` (O_EXCL) for replacing `target` (`path` as the caller gave it),
// listed for removal on a signal, with the replaced file's mode, owner and group (the last two
// only where permitted); Error(Output) when it cannot be made so.
int createTemp(const std::string& temp, const std::string& target, const std::string& path, WriteReport& report) {
    // Listed for removal before it exists: a signal between open(2) and the listing would
    // otherwise leave it behind (a SIGTERM to a batch's process group did). Removing a name
    // not yet created is harmless; the name holds this process's id, so nothing else has it.
    rememberTemp(temp);
    const int fd = ::open(temp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
        const int e = errno;
        forgetTemp(temp);
        throw Error(Error::Kind::Output, quoted(path) + ": cannot create a file in its folder (" + errnoText(e) + ")");
    }
    struct stat old {};
    if (::stat(target.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
        if (old.st_uid != ::geteuid() || old.st_gid != ::getegid()) (void)::fchown(fd, old.st_uid, old.st_gid);
        if (::fchmod(fd, old.st_mode & 07777) != 0) {
            const int e = errno;
            ::close(fd);
            removeQuietly(temp);
            throw Error(Error::Kind::Output, quoted(path) + ": cannot give the new file the mode of the old (" +
                                                 errnoText(e) + ")");
        }
        if (old.st_nlink > 1) report.hardLinksDetached.push_back(path);
    }
    return fd;
}

}  // namespace

PendingFile writeTemp(const RowSource& image, const std::string& path, const WriteOptions& options,
                      const Attributes& attributes, WriteReport& report) {
    if (image.width <= 0 || image.height <= 0 || image.channels <= 0)
        throw Error(Error::Kind::Usage, quoted(path) + ": nothing to write (empty image)");
    const OutputPlan plan = planOutput(path, options);
    if (plan.fmt == "ktx2" || plan.fmt == "dds")
        throw Error(Error::Kind::Usage, quoted(path) + ": a " + plan.fmt + " file holds a cube map and its mip levels: "
                                                       "write the map (writeEnvMap), not an image");
    const std::string& target = plan.target;
    const oiio::Api* module = plan.module;
    const std::string& fmt = plan.fmt;
    const bool exr = module == nullptr;
    std::string error;

    // Channels the format can hold.
    const int c = image.channels;
    const std::size_t pixelCount = std::size_t(image.width) * std::size_t(image.height);
    int outChannels = c;
    bool replicateGrey = false;
    if (fmt == "hdr") {
        outChannels = 3;
        replicateGrey = c < 3;
        report.alphaDropped |= (c == 2 || c == 4);
    } else if (fmt == "jpeg") {
        outChannels = c >= 3 ? 3 : 1;
        report.alphaDropped |= (c == 2 || c == 4);
    }

    Encoding enc = Encoding::Uint8;
    if (fmt == "openexr") enc = options.half ? Encoding::Half : Encoding::Float;
    else if (fmt == "tiff" || fmt == "hdr" || fmt == "fits") enc = Encoding::Float;

    // Target colour space: as asked, else sRGB for integer files and linear for float ones.
    const std::string space = options.colorspace.empty()
                                  ? std::string(enc == Encoding::Uint8 ? kSrgb : kLinear)
                                  : canonicalColorspace(options.colorspace, "colour space for " + quoted(path));

    // Pixels in the output's channel layout, still float: the image's own rows when that is
    // what the file stores (linear float or half with the same channels: no copy; OpenEXR
    // takes them row by row, other writers one block), else a copy.
    // Radiance RGBE (Ward, "Real Pixels", Graphics Gems II): a shared exponent byte (bias 128)
    // and 8-bit mantissas, so no negative values and none from 2^127 up (the exponent byte
    // overflows) or non-finite ones: they are written as 0, or as the largest code, and counted.
    const bool rgbe = fmt == "hdr";
    constexpr float kRgbeMax = 0x1.fep126f;  // 255/256 x 2^127: mantissa 255, exponent 127
    bool rgbeFixes = false;
    if (rgbe)
        for (int y = 0; y < image.height && !rgbeFixes; ++y) {
            std::ptrdiff_t step = 0;
            const float* r = image.row(y, step);
            for (int x = 0; x < image.width && !rgbeFixes; ++x, r += step)
                for (int k = 0; k < c; ++k) rgbeFixes |= !(r[k] >= 0.0f && r[k] <= kRgbeMax);
        }
    const bool asIs = enc != Encoding::Uint8 && outChannels == c && !replicateGrey && space == kLinear && !rgbeFixes;
    const bool byRows = asIs && exr && (enc == Encoding::Half || !image.contiguous);
    std::vector<float> px;
    const float* pixels = asIs ? image.contiguous : nullptr;
    if (!byRows && !pixels) {
        const std::size_t copyValues = pixelCount * std::size_t(outChannels);
        try {
            px.resize(copyValues);
        } catch (const std::bad_alloc&) {
            throw OutOfMemory(copyValues * sizeof(float), "the float copy " + quoted(path) + " is encoded from");
        }
        for (int y = 0; y < image.height; ++y) {
            std::ptrdiff_t step = 0;
            const float* s = image.row(y, step);
            float* d = px.data() + std::size_t(y) * std::size_t(image.width) * std::size_t(outChannels);
            for (int x = 0; x < image.width; ++x, s += step, d += outChannels) {
                if (replicateGrey) std::fill_n(d, 3, s[0]);
                else
                    for (int k = 0; k < outChannels; ++k) d[k] = s[k];
            }
        }
        if (!asIs) transformColor(px.data(), pixelCount, outChannels, kLinear, space);
        if (rgbe)
            for (float& v : px) {
                if (v >= 0.0f && v <= kRgbeMax) continue;
                if (!std::isfinite(v)) ++report.nonFiniteZeroed, v = 0.0f;
                else if (v < 0.0f) ++report.negativeZeroed, v = 0.0f;
                else ++report.clampedRgbe, v = kRgbeMax;
            }
        pixels = px.data();
    }
    const std::size_t values = pixelCount * std::size_t(outChannels);

    oiio::WriteRequest request;
    request.width = image.width;
    request.height = image.height;
    request.channels = outChannels;
    request.type = enc == Encoding::Half    ? oiio::PixelType::Half
                   : enc == Encoding::Float ? oiio::PixelType::Float
                                            : oiio::PixelType::Uint8;
    std::vector<unsigned char> bytes;
    if (enc == Encoding::Half) {  // the writer clamps them (exr.cpp); counted here
        auto count = [&](const float* v, std::ptrdiff_t step, int n) {
            for (int x = 0; x < n; ++x, v += step)
                for (int k = 0; k < outChannels; ++k) report.clampedHalf += std::isfinite(v[k]) && std::abs(v[k]) > 65504.0f;
        };
        if (pixels) count(pixels, outChannels, int(pixelCount));
        else
            for (int y = 0; y < image.height; ++y) {
                std::ptrdiff_t step = 0;
                const float* r = image.row(y, step);
                count(r, step, image.width);
            }
    } else if (enc == Encoding::Uint8) {
        try {
            bytes.resize(values);
        } catch (const std::bad_alloc&) {
            throw OutOfMemory(values, "the 8-bit copy " + quoted(path) + " is encoded from");
        }
        for (std::size_t i = 0; i < values; ++i) {
            float v = pixels[i];
            if (!(v >= 0.0f && v <= 1.0f)) {  // also NaN
                ++report.clampedLdr;
                report.nonFiniteZeroed += !std::isfinite(v) && !(v > 1.0f);
                v = v > 1.0f ? 1.0f : 0.0f;
            }
            bytes[i] = static_cast<unsigned char>(std::lround(v * 255.0f));
        }
    }

    // Attributes by OpenImageIO's names (a later value of a name replaces the earlier one).
    Attributes& spec = request.attributes;
    auto attribute = [&](const std::string& k, const std::string& v) {
        for (auto& [name, value] : spec)
            if (name == k) {
                value = v;
                return;
            }
        spec.emplace_back(k, v);
    };
    std::string description;
    for (const auto& [k, v] : attributes) {
        attribute(k, v);
        if (k.rfind("envmap:", 0) == 0) description += (description.empty() ? "" : " ") + k + "=" + v;
    }
    attribute("envmap:colorspace", space);
    description += " envmap:colorspace=" + space;
    if (fmt == "jpeg" || fmt == "tiff") attribute("ImageDescription", description);
    attribute("Software", "libenvmap " ENVMAP_VERSION);
    attribute("oiio:ColorSpace", space == kSrgb ? "sRGB" : space);
    if (fmt == "openexr") attribute("compression", "zip");  // exr.cpp writes ZIP as well
    if (fmt == "tiff") attribute("compression", "zip");
    if (fmt == "jpeg") attribute("compression", "jpeg:95");
    request.pixels = enc == Encoding::Uint8 ? static_cast<const void*>(bytes.data()) : byRows ? nullptr : pixels;

    const std::string temp = tempPathFor(target);
    const int fd = createTemp(temp, target, path, report);
    request.fd = fd;
    request.name = path;
    bool wroteFd = exr;
    request.wroteFd = &wroteFd;
    oiio::WriteStage stage = oiio::WriteStage::Done;
    try {
        stage = exr ? writeExr(request, options, error, byRows ? &image : nullptr, image.mipLevels)
                    : module->write(temp, request, error);
        // A writer without an I/O proxy wrote the file by its name, unchecked: it must read back.
        if (stage == oiio::WriteStage::Done && !wroteFd) {
            std::vector<float> scratch;
            oiio::Header back;
            bool opened = false;
            const oiio::Allocate all = [&](const oiio::Header& h, int& channels) -> float* {
                channels = int(h.channelNames.size());
                scratch.resize(std::size_t(h.width) * std::size_t(h.height) * std::size_t(std::max(channels, 1)));
                return scratch.data();
            };
            if (!module->read(temp, back, all, opened, error))
                stage = oiio::WriteStage::Finish;
        }
    } catch (...) {
        ::close(fd);
        removeQuietly(temp);
        throw;
    }
    std::string why = finishFile(fd);
    if (stage == oiio::WriteStage::Done && !why.empty()) {
        stage = oiio::WriteStage::Finish;
        error = why;
    }
    if (stage != oiio::WriteStage::Done) {
        removeQuietly(temp);
        // A writer's message names the file it was given: the temporary, which the user never sees.
        for (std::size_t at = error.find(temp); at != std::string::npos; at = error.find(temp, at + path.size()))
            error.replace(at, temp.size(), path);
        const char* what = stage == oiio::WriteStage::Create   ? "cannot create the file"
                           : stage == oiio::WriteStage::Pixels ? "cannot write the pixels"
                                                               : "cannot finish the file";
        throw Error(Error::Kind::Output, quoted(path) + ": " + what + " (" + trimMessage(error) + ")");
    }
    return {temp, target, path};
}

PendingFile writeBytesTemp(const std::vector<unsigned char>& bytes, const std::string& path, WriteReport& report) {
    const std::string target = planOutput(path, WriteOptions{}).target;
    const std::string temp = tempPathFor(target);
    const int fd = createTemp(temp, target, path, report);
    std::string why;
    for (std::size_t done = 0; done < bytes.size() && why.empty();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) why = n < 0 ? errnoText(errno) : "nothing was written";
        else done += std::size_t(n);
    }
    const std::string finished = finishFile(fd);
    if (why.empty()) why = finished;
    if (!why.empty()) {
        removeQuietly(temp);
        throw Error(Error::Kind::Output, quoted(path) + ": cannot write the file (" + why + ")");
    }
    return {temp, target, path};
}

void commit(const std::vector<PendingFile>& files, WriteReport* report) {
    // A set (one file per face) is replaced as a whole: every file it replaces is first linked
    // to a backup name; if a rename fails, the files renamed before it get their backups back
    // (or are removed where there was no file), and the set is the earlier one again.
    std::vector<std::string> backups(files.size());
    const auto dropBackups = [&] {
        for (const auto& b : backups)
            if (!b.empty()) removeQuietly(b);
    };
    struct stat st {};
    for (std::size_t i = 0; files.size() > 1 && i < files.size(); ++i) {
        if (::lstat(files[i].final.c_str(), &st) != 0) continue;
        backups[i] = tempPathFor(files[i].final);
        if (::link(files[i].final.c_str(), backups[i].c_str()) != 0) {
            const int e = errno;
            backups[i].clear();
            dropBackups();
            discard(files);
            throw Error(Error::Kind::Output, quoted(files[i].name) + ": cannot keep the earlier file while the set is "
                                                 "replaced (" + errnoText(e) + "); nothing was changed");
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (std::rename(files[i].temp.c_str(), files[i].final.c_str()) != 0) {
            const int e = errno;
            for (std::size_t j = 0; j < i; ++j) {
                if (backups[j].empty()) removeQuietly(files[j].final);
                else (void)std::rename(backups[j].c_str(), files[j].final.c_str());
            }
            std::vector<PendingFile> rest(files.begin() + std::ptrdiff_t(i), files.end());
            discard(rest);
            dropBackups();
            throw Error(Error::Kind::Output, quoted(files[i].name) + ": cannot move the written file into place (" +
                                                 errnoText(e) + ")" +
                                                 (i > 0 ? "; the files of the set written before it were restored" : ""));
        }
        forgetTemp(files[i].temp);
    }
    dropBackups();
    for (const auto& f : files)
        for (auto& stale : removeStaleTemps(f.final))
            if (report) report->staleTempsRemoved.push_back(std::move(stale));
}

void discard(const std::vector<PendingFile>& files) noexcept {
    for (const auto& f : files) removeQuietly(f.temp);
}

}  // namespace io

void checkOutput(const std::string& path, const WriteOptions& options) {
    std::string one = path;  // one file of a set: the folder and the extension are the set's
    for (std::size_t at = one.find('%'); at != std::string::npos; at = one.find('%', at + 2)) one.replace(at, 1, "+X");
    (void)io::planOutput(one, options);
}

void removeTemporaries() noexcept {
    for (TempSlot& s : g_temps)
        if (s.state.load(std::memory_order_acquire) == 2) {
            (void)::unlink(s.path);
            s.state.store(0, std::memory_order_release);
        }
}

WriteReport writeImage(const Image& image, const std::string& path, const WriteOptions& options,
                       const std::vector<std::pair<std::string, std::string>>& attributes) {
    WriteReport report;
    const io::PendingFile p = io::writeTemp(image, path, options, attributes, report);
    io::commit({p}, &report);
    report.files.push_back(path);
    return report;
}

}  // namespace envmap
