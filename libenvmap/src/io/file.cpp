// Image files through OpenImageIO: header checks, decoding to linear float, encoding, and
// atomic writes (temporary sibling + rename(2)).
//
// Channels: 1 to 4 are kept as they are (grey, grey+alpha, RGB, RGBA). A file with more
// channels is read as its first four when they are R, G, B, A (or its first three when they
// are R, G, B) — OpenImageIO lists those first for EXR — and is refused otherwise.
// Alpha is carried as a plain channel: never premultiplied or divided (OIIO is asked to keep
// PNG/TIFF alpha unassociated), never colour-transformed. Formats that cannot store alpha
// (JPEG, Radiance HDR) get the colour channels only (WriteReport::alphaDropped); HDR, which
// is RGB only, gets grey replicated into R, G, B.
//
// Tags: string attributes envmap:format/layout/grid/colorspace. PNG and EXR keep arbitrary
// string attributes; JPEG and TIFF do not, so there the same "key=value" list also goes into
// ImageDescription, which is parsed on read. Radiance HDR keeps neither: its layout comes
// from the aspect ratio.
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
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
    return m.empty() ? "no details from OpenImageIO" : m;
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
    std::string format, layout, grid, colorspace;
};

Tags readTags(const OIIO::ImageSpec& spec) {
    Tags t;
    auto get = [&](const char* key) { return std::string(spec.get_string_attribute(key)); };
    t.format = get("envmap:format");
    t.layout = get("envmap:layout");
    t.grid = get("envmap:grid");
    t.colorspace = get("envmap:colorspace");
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
        }
    }
    return t;
}

bool isIntegerType(OIIO::TypeDesc t) {
    return t.basetype != OIIO::TypeDesc::FLOAT && t.basetype != OIIO::TypeDesc::HALF &&
           t.basetype != OIIO::TypeDesc::DOUBLE;
}

// Opens a file for reading; every failure is Error(Input) naming the file and the reason.
std::unique_ptr<OIIO::ImageInput> openInput(const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw Error(Error::Kind::Input, quoted(path) + ": no such file");
    if (fs::is_directory(st)) throw Error(Error::Kind::Input, quoted(path) + ": is a directory, not an image file");
    if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0)
        throw Error(Error::Kind::Input, quoted(path) + ": the file is empty");
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // keep PNG/TIFF alpha as stored
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in)
        throw Error(Error::Kind::Input, quoted(path) + ": not a readable image (" + trimMessage(OIIO::geterror()) +
                                            "); expected EXR, HDR, PNG, JPEG, TIFF or another format OpenImageIO reads");
    return in;
}

// Which of the file's channels to read: [0, count).
int channelsToRead(const std::string& path, const OIIO::ImageSpec& spec) {
    const int n = spec.nchannels;
    if (n >= 1 && n <= 4) return n;
    auto name = [&](int i) { return i < int(spec.channelnames.size()) ? spec.channelnames[std::size_t(i)] : ""; };
    if (n > 4 && name(0) == "R" && name(1) == "G" && name(2) == "B") return name(3) == "A" ? 4 : 3;
    std::string names;
    for (int i = 0; i < n && i < 8; ++i) {
        if (i) names += ',';
        names += name(i);
    }
    if (n > 8) names += ",...";
    throw Error(Error::Kind::Input, quoted(path) + ": " + std::to_string(n) + " channels (" + names +
                                        "); expected 1 to 4 channels, or R,G,B[,A] first");
}

// Refuses shapes that cannot be held before anything is allocated.
void checkHeader(const std::string& path, const OIIO::ImageSpec& spec, int channels) {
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
    // The float copy must fit in memory next to the decoder's own buffer.
    const double bytes = double(spec.width) * double(spec.height) * double(channels) * sizeof(float);
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && pageSize > 0 && bytes > double(pages) * double(pageSize) / 2)
        throw Error(Error::Kind::Input, quoted(path) + ": " + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + " needs " +
                                            std::to_string(std::llround(bytes / (1 << 20))) +
                                            " MiB as float, more than half of this machine's memory");
}

// OpenEXR's `envmap` attribute, read from the file's header itself: OpenImageIO maps it to
// "textureformat", but a string attribute of that name (which OIIO writes next to it, and
// exrenvmap copies from its input) overrides it, so OIIO's value cannot be trusted.
// Header layout ("OpenEXR File Layout", openexr.com): magic 20000630, a 4-byte version
// field, then attributes (name\0 type\0 int32 size, value) up to an empty name. An
// attribute of type "envmap" holds one byte: 0 latlong, 1 cube. Returns "" if absent.
std::string exrEnvmapOf(const std::string& path, const OIIO::ImageInput& in) {
    if (std::string(in.format_name()) != "openexr") return "";
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return "";
    std::string header(1 << 16, '\0');
    header.resize(std::fread(header.data(), 1, header.size(), f));
    std::fclose(f);
    auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(header[at + std::size_t(i)]);
        return v;
    };
    if (header.size() < 8 || u32(0) != 20000630u) return "";
    std::size_t pos = 8;
    auto cstr = [&](std::string& out) {
        const std::size_t end = header.find('\0', pos);
        if (end == std::string::npos) return false;
        out = header.substr(pos, end - pos);
        pos = end + 1;
        return true;
    };
    std::string name, type;
    while (cstr(name) && !name.empty() && cstr(type)) {
        if (pos + 4 > header.size()) return "";
        const std::uint32_t size = u32(pos);
        pos += 4;
        if (size > header.size() - pos) return "";
        if (name == "envmap" && type == "envmap" && size == 1) {
            const int v = static_cast<unsigned char>(header[pos]);
            return v == 0 ? "latlong" : v == 1 ? "cube" : "";
        }
        pos += size;
    }
    return "";
}

// The colour space integer (or explicitly tagged) pixels are decoded from.
std::string decodeSpace(const OIIO::ImageSpec& spec, const Tags& tags, const std::string& requested,
                        const std::string& path) {
    if (!requested.empty()) return io::canonicalColorspace(requested, "colour space for " + quoted(path));
    if (std::string c = io::tryCanonicalColorspace(tags.colorspace); !c.empty()) return c;
    const bool integer = isIntegerType(spec.format);
    if (integer) {
        if (std::string c = io::tryCanonicalColorspace(std::string(spec.get_string_attribute("oiio:ColorSpace")));
            !c.empty())
            return c;
        return io::kSrgb;
    }
    return io::kLinear;
}

FileInfo infoFrom(const std::string& path, const OIIO::ImageInput& in, const OIIO::ImageSpec& spec) {
    FileInfo fi;
    fi.path = path;
    fi.fileFormat = in.format_name();
    fi.width = spec.width;
    fi.height = spec.height;
    fi.channels = spec.nchannels;
    fi.pixelType = spec.format.c_str();
    fi.exrEnvmap = exrEnvmapOf(path, in);
    const Tags t = readTags(spec);
    fi.taggedFormat = parseFormat(t.format);
    fi.taggedLayout = parseLayout(t.layout);
    if (fi.taggedLayout == Layout::Auto) fi.taggedLayout.reset();
    fi.taggedGrid = parseGrid(t.grid);
    // OpenEXR tools (exrenvmap) copy every input attribute, ours included, into their output
    // and set their own envmap attribute: tags that contradict it describe the input of such
    // a conversion, not this file.
    const std::optional<Format> exrFormat = formatOfExrEnvmap(fi.exrEnvmap);
    const bool stale = exrFormat && fi.taggedFormat && *fi.taggedFormat != *exrFormat;
    if (stale) {
        fi.taggedFormat.reset();
        fi.taggedLayout.reset();
        fi.taggedGrid.reset();
    }
    if (!fi.taggedFormat && !fi.taggedLayout && exrFormat) {
        // OpenEXR's own attribute: ImfEnvmap's conventions (its layout is the format's
        // default for .exr), node grid.
        fi.taggedFormat = exrFormat;
        fi.taggedLayout = defaultLayout(*exrFormat, ".exr");
        if (!fi.taggedGrid) fi.taggedGrid = Grid::Node;
    }
    return fi;
}

std::string errnoText(int e) { return std::strerror(e); }

std::string tempPathFor(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    std::string name(".");
    name += p.filename().string();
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
    const std::string prefix = "." + p.filename().string() + ".tmp", ext = extensionOf(path);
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

void removeQuietly(const std::string& path) noexcept {
    std::error_code ec;
    fs::remove(path, ec);
}

// Flushes the temporary to disk so that the rename publishes complete data.
void syncFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    (void)::fsync(fd);
    ::close(fd);
}

enum class Encoding { Float, Half, Uint8 };

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading

FileInfo readFileInfo(const std::string& path) {
    auto in = openInput(path);
    const OIIO::ImageSpec spec = in->spec();
    FileInfo fi = infoFrom(path, *in, spec);
    fi.colorspace = decodeSpace(spec, readTags(spec), "", path);
    in->close();
    return fi;
}

Image readImage(const std::string& path, const std::string& colorspace, FileInfo* info) {
    auto in = openInput(path);
    const OIIO::ImageSpec spec = in->spec();
    const int channels = channelsToRead(path, spec);
    checkHeader(path, spec, channels);
    FileInfo fi = infoFrom(path, *in, spec);
    const std::string space = decodeSpace(spec, readTags(spec), colorspace, path);
    fi.colorspace = space;

    Image img(spec.width, spec.height, channels);
    const bool ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, img.data());
    if (!ok || in->has_error()) {
        const std::string msg = trimMessage(in->geterror());
        throw Error(Error::Kind::Input, quoted(path) + ": cannot read the pixels (" + msg +
                                            "); the file is truncated or corrupt");
    }
    in->close();
    io::transformColor(img.data(), img.pixelCount(), channels, space, io::kLinear);
    if (info) *info = fi;
    return img;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace io {

PendingFile writeTemp(const Image& image, const std::string& path, const WriteOptions& options,
                      const Attributes& attributes, WriteReport& report) {
    if (image.empty()) throw Error(Error::Kind::Usage, quoted(path) + ": nothing to write (empty image)");
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw Error(Error::Kind::Output, quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist");
    if (fs::is_directory(path, ec))
        throw Error(Error::Kind::Output, quoted(path) + ": is a directory");

    auto out = OIIO::ImageOutput::create(path);
    if (!out)
        throw Error(Error::Kind::Output, quoted(path) + ": no image writer for the extension '" + extensionOf(path) +
                                             "' (" + trimMessage(OIIO::geterror()) +
                                             "); expected .exr, .hdr, .png, .jpg, .tif or another OpenImageIO format");
    const std::string fmt = out->format_name();

    // Channels the format can hold.
    const int c = image.channels();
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

    // Pixels in the output's channel layout, still float.
    std::vector<float> px(image.pixelCount() * std::size_t(outChannels));
    const float* src = image.data();
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
        float* d = &px[i * std::size_t(outChannels)];
        const float* s = src + i * std::size_t(c);
        if (replicateGrey) std::fill_n(d, 3, s[0]);
        else
            for (int k = 0; k < outChannels; ++k) d[k] = s[k];
    }
    transformColor(px.data(), image.pixelCount(), outChannels, kLinear, space);

    OIIO::ImageSpec spec(image.width(), image.height(), outChannels,
                         enc == Encoding::Half    ? OIIO::TypeDesc::HALF
                         : enc == Encoding::Float ? OIIO::TypeDesc::FLOAT
                                                  : OIIO::TypeDesc::UINT8);
    std::vector<unsigned char> bytes;
    if (enc == Encoding::Half) {
        for (float& v : px)
            if (std::isfinite(v) && std::abs(v) > 65504.0f) {
                v = std::copysign(65504.0f, v);
                ++report.clampedHalf;
            }
    } else if (enc == Encoding::Uint8) {
        bytes.resize(px.size());
        for (std::size_t i = 0; i < px.size(); ++i) {
            float v = px[i];
            if (!(v >= 0.0f && v <= 1.0f)) {  // also NaN
                ++report.clampedLdr;
                v = v > 1.0f ? 1.0f : 0.0f;
            }
            bytes[i] = static_cast<unsigned char>(std::lround(v * 255.0f));
        }
    }

    std::string description;
    for (const auto& [k, v] : attributes) {
        spec.attribute(k, v);
        if (k.rfind("envmap:", 0) == 0) description += (description.empty() ? "" : " ") + k + "=" + v;
    }
    spec.attribute("envmap:colorspace", space);
    description += " envmap:colorspace=" + space;
    if (fmt == "jpeg" || fmt == "tiff") spec.attribute("ImageDescription", description);
    spec.attribute("Software", "libenvmap " ENVMAP_VERSION);
    spec.attribute("oiio:ColorSpace", space == kSrgb ? "sRGB" : space);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (fmt == "openexr") spec.attribute("compression", "zip");
    if (fmt == "tiff") spec.attribute("compression", "zip");
    if (fmt == "jpeg") spec.attribute("compression", "jpeg:95");

    const std::string temp = tempPathFor(path);
    auto fail = [&](const std::string& what) {
        const std::string msg = trimMessage(out->geterror());
        out.reset();
        removeQuietly(temp);
        throw Error(Error::Kind::Output, quoted(path) + ": " + what + " (" + msg + ")");
    };
    if (!out->open(temp, spec)) fail("cannot create the file");
    const bool ok = enc == Encoding::Uint8 ? out->write_image(OIIO::TypeDesc::UINT8, bytes.data())
                                           : out->write_image(OIIO::TypeDesc::FLOAT, px.data());
    if (!ok) fail("cannot write the pixels");
    if (!out->close()) fail("cannot finish the file");
    out.reset();  // some writers (EXR with an envmap attribute) finish only on destruction
    syncFile(temp);
    return {temp, path};
}

void commit(const std::vector<PendingFile>& files, WriteReport* report) {
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (std::rename(files[i].temp.c_str(), files[i].final.c_str()) != 0) {
            const int e = errno;
            std::vector<PendingFile> rest(files.begin() + std::ptrdiff_t(i), files.end());
            discard(rest);
            throw Error(Error::Kind::Output, quoted(files[i].final) + ": cannot move the written file into place (" +
                                                 errnoText(e) + ")");
        }
    }
    for (const auto& f : files)
        for (auto& stale : removeStaleTemps(f.final))
            if (report) report->staleTempsRemoved.push_back(std::move(stale));
}

void discard(const std::vector<PendingFile>& files) noexcept {
    for (const auto& f : files) removeQuietly(f.temp);
}

}  // namespace io

WriteReport writeImage(const Image& image, const std::string& path, const WriteOptions& options,
                       const std::vector<std::pair<std::string, std::string>>& attributes) {
    WriteReport report;
    const io::PendingFile p = io::writeTemp(image, path, options, attributes, report);
    io::commit({p}, &report);
    report.files.push_back(path);
    return report;
}

}  // namespace envmap
