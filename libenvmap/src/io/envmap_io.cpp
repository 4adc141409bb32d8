// Environment maps in files: layout resolution on read, tags and the OpenEXR envmap
// attribute on write, one file or one file per face.
//
// Read order (io.h): options > envmap:* tags > OpenEXR's envmap attribute > aspect ratio.
// Separate faces: '%' in a path becomes a face name, +X..-Z (cube) or another FaceNaming's
// (px..nz, posx..negz, right..back), or front/back (paraboloid). The faces
// are GL-oriented (what glTexImage2D takes per face) unless the layout is exr: then the
// path names exrenvmap's split output, i.e. OpenEXR-oriented faces on the node grid.
//
// The OpenEXR `envmap` attribute is written exactly when the file follows ImfEnvmap's
// conventions: a lat-long on the node grid (LatLongMap) or the exr cube layout (CubeMap). A
// cell-grid lat-long EXR carries only our tags, so that OpenEXR tools do not read it half a
// texel off.
#include "io/io_internal.h"
#include "layout_internal.h"

#include "envmap/convention.h"
#include "envmap/error.h"
#include "envmap/io.h"
#include "envmap/layout.h"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <filesystem>

namespace envmap {

namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& path) { return "'" + path + "'"; }

std::string extension(const std::string& path) {
    const std::string name = fs::path(path).filename().string();
    const auto dot = name.find_last_of('.');
    std::string e = dot == std::string::npos ? "" : name.substr(dot);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

std::string substitute(const std::string& pattern, const std::string& face) {
    std::string r;
    for (char c : pattern) {
        if (c == '%') r += face;
        else r += c;
    }
    return r;
}

// The format a layout forces: the only one that can be stored in it (none for single or
// separate, which several formats use).
std::optional<Format> formatOfLayout(Layout l) {
    std::optional<Format> only;
    int n = 0;
    for (Format f : kAllFormats)
        if (layoutValidFor(f, l)) only = f, ++n;
    return n == 1 ? only : std::nullopt;
}

// Whether the format can be stored as one file per face.
bool hasSeparateFaces(Format f) { return layoutValidFor(f, Layout::Separate); }

// The convention of a map read from a file: the option, else the file's envmap:convention
// tag, else opengl; Error(Usage) when it defines no map of the map's format.
void decideConvention(EnvMap& map, const ReadOptions& options, const FileInfo& fi, Decided& decided) {
    Convention c = Convention::OpenGl;
    if (options.convention) c = *options.convention, decided.convention = Decision::Option;
    else if (fi.taggedConvention) c = *fi.taggedConvention, decided.convention = Decision::Tag;
    requireConventionFormat(c, map.format());
    map.setConvention(c);
}

EnvMap readSeparate(const std::string& pattern, const ReadOptions& options, FileInfo* info) {
    std::optional<Format> format = options.format;
    if (format && !hasSeparateFaces(*format))
        throw Error(Error::Kind::Usage, quoted(pattern) + ": a '%' names one file per face, which a " +
                                            std::string(toString(*format)) + " map does not have");
    const bool exrFaces = options.layout == Layout::ExrCube;
    if (exrFaces) format = formatOfLayout(Layout::ExrCube);
    if (options.layout != Layout::Auto && options.layout != Layout::Separate && !exrFaces)
        throw Error(Error::Kind::Usage, quoted(pattern) + ": a '%' path is read as separate faces (layout separate, "
                                                          "or exr for exrenvmap's split faces), not " +
                                            std::string(toString(options.layout)));
    const bool formatGiven = format.has_value();
    // The face files: under every naming, for the given format or each format with separate
    // faces (registry order: the file's own tag, read below, decides between formats with the
    // same face names, cube and eac). A set whose files all exist is found; one whose files
    // are all among another's (a paraboloid's front and back among a cube's words) is not a
    // set of its own.
    struct Candidate {
        Format format;
        FaceNaming naming;
        std::vector<std::string> names;
        std::size_t found = 0;  // of its files, those that exist
    };
    std::vector<Candidate> complete, started;
    std::error_code ec;
    std::string tried;
    for (const auto& n : modeNames(FaceNaming{})) {
        for (Format f : kAllFormats) {
            if (!hasSeparateFaces(f) || (format && f != *format)) continue;
            std::vector<std::string> names = separateFaceNames(f, n.value);
            bool known = false;
            for (const auto& c : started) known = known || c.names == names;
            if (known) continue;
            std::size_t found = 0;
            for (const auto& name : names) found += fs::exists(substitute(pattern, name), ec) ? 1 : 0;
            const std::string first = quoted(substitute(pattern, names[0]));
            if (tried.find(first) == std::string::npos) {
                if (!tried.empty()) tried += ", ";
                tried += first;
            }
            if (found == 0) continue;
            started.push_back({f, n.value, names, found});
            if (found == names.size()) complete.push_back(started.back());
        }
    }
    auto within = [](const Candidate& a, const Candidate& b) {  // every name of a is one of b's
        for (const auto& n : a.names)
            if (std::find(b.names.begin(), b.names.end(), n) == b.names.end()) return false;
        return true;
    };
    std::vector<Candidate> sets;
    for (const auto& c : complete) {
        bool inner = false;
        for (const auto& d : complete) inner = inner || (&c != &d && d.names.size() > c.names.size() && within(c, d));
        if (!inner) sets.push_back(c);
    }
    if (sets.size() > 1) {
        std::string which;
        for (const auto& c : sets) {
            if (!which.empty()) which += " and ";
            which += quoted(substitute(pattern, c.names[0])) + " (" + std::string(modeName(c.naming)) + ")";
        }
        throw Error(Error::Kind::Input, quoted(pattern) + ": face files of two namings exist, " + which +
                                            "; name one set in the path or remove the other");
    }
    std::optional<Candidate> chosen = !sets.empty()      ? std::optional<Candidate>(sets[0])
                                      : !started.empty() ? std::optional<Candidate>(started[0])
                                                         : std::nullopt;
    // A larger set with more of its files than the complete one holds (five of a cube's words
    // beside its front and back) is that set with a face missing: read as such, the missing
    // file is named, rather than the pair taken for a paraboloid.
    for (const auto& d : started)
        if (chosen && d.names.size() > chosen->names.size() && d.found > chosen->names.size() && within(*chosen, d)) {
            chosen = d;
            break;
        }
    if (!chosen) throw Error(Error::Kind::Input, quoted(pattern) + ": no face files found (tried " + tried + ")");
    format = chosen->format;
    const std::vector<std::string> names = chosen->names;
    std::vector<Image> faces;
    FileInfo first;
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string path = substitute(pattern, names[i]);
        FileInfo fi;
        faces.push_back(io::readImageFile(path, options.colorspace, options.threads, &fi, options.part));
        const Image& f = faces.back();
        if (f.width() != f.height())
            throw Error(Error::Kind::Input, quoted(path) + ": a face is " + std::to_string(f.width()) + "x" +
                                                std::to_string(f.height()) + "; expected a square N x N face");
        if (i > 0) first.warnings.insert(first.warnings.end(), fi.warnings.begin(), fi.warnings.end());
        if (i == 0) first = fi;
        else if (f.width() != faces[0].width() || f.channels() != faces[0].channels())
            throw Error(Error::Kind::Input, quoted(path) + ": " + std::to_string(f.width()) + "x" +
                                                std::to_string(f.height()) + " with " + std::to_string(f.channels()) +
                                                " channels; expected " + std::to_string(faces[0].width()) + "x" +
                                                std::to_string(faces[0].height()) + " with " +
                                                std::to_string(faces[0].channels()) + " channels like " +
                                                quoted(substitute(pattern, names[0])));
    }
    Decided decided;
    decided.format = formatGiven ? Decision::Option : Decision::FileName;
    if (!formatGiven && first.taggedFormat && *first.taggedFormat != *format && hasSeparateFaces(*first.taggedFormat) &&
        separateFaceNames(*first.taggedFormat, chosen->naming) == names)
        format = first.taggedFormat;
    if (!formatGiven && first.taggedFormat == format) decided.format = first.decided.format;
    const int n = faces[0].width(), c = faces[0].channels();
    const bool exrTagged = options.layout == Layout::Auto && first.taggedLayout == Layout::ExrCube;
    bool exr = exrFaces || exrTagged;
    decided.layout = options.layout != Layout::Auto ? Decision::Option : exrTagged ? first.decided.layout : Decision::FileName;
    Grid grid = options.grid ? *options.grid : first.taggedGrid ? *first.taggedGrid : Grid::Cell;
    decided.grid = options.grid ? Decision::Option : first.taggedGrid ? first.decided.grid : Decision::Default;
    if (exr) grid = Grid::Node, decided.grid = decided.layout;

    EnvMap map;
    if (exr) {
        Image strip(n, 6 * n, c);
        for (int i = 0; i < 6; ++i) copyPixels(faces[std::size_t(i)].view(), strip.view().sub(0, i * n, n, n));
        map = unpackLayout(strip.view(), Format::Cube, Layout::ExrCube, Grid::Node);
    } else {
        map = EnvMap(*format, n, c, grid);
        for (int i = 0; i < map.faceCount(); ++i) copyPixels(faces[std::size_t(i)].view(), map.face(i));
    }
    map.setLayout(exr ? Layout::ExrCube : Layout::Separate);
    decideConvention(map, options, first, decided);
    if (info) {
        *info = first;
        info->path = pattern;
        info->decided = decided;
        // A format with one set of names (the paraboloid's) has no naming to report.
        info->faceNaming = separateFaceNames(*format, FaceNaming::Signed) == separateFaceNames(*format, FaceNaming::Short)
                               ? std::nullopt
                               : std::optional<FaceNaming>(chosen->naming);
    }
    return map;
}

}  // namespace

EnvMap readEnvMap(const std::string& path, const ReadOptions& options, FileInfo* info) {
    // '%' is legal in a file name: a file of that very name is read as itself, and the faces
    // only when there is none (or --in-layout separate asks for them).
    std::error_code ec;
    if (path.find('%') != std::string::npos &&
        (options.layout == Layout::Separate || !std::filesystem::is_regular_file(path, ec)))
        return readSeparate(path, options, info);
    if (options.layout == Layout::Separate)
        throw Error(Error::Kind::Usage, quoted(path) + ": layout separate needs a '%' in the path (one file per face)");
    if (options.format && options.layout != Layout::Auto && !layoutValidFor(*options.format, options.layout))
        throw Error(Error::Kind::Usage, "layout " + std::string(toString(options.layout)) + " cannot hold a " +
                                            std::string(toString(*options.format)) + " map");

    FileInfo fi;
    const Image img = io::readImageFile(path, options.colorspace, options.threads, &fi, options.part);
    const int w = img.width(), h = img.height();

    const Decided tags = fi.decided;  // where the tagged values come from
    Decided decided;
    std::optional<Format> format = options.format;
    std::optional<Layout> layout;
    if (options.layout != Layout::Auto) layout = options.layout, decided.layout = Decision::Option;
    if (layout && !format) format = formatOfLayout(*layout);
    if (format) decided.format = Decision::Option;

    // Tags (ours, or OpenEXR's envmap attribute, merged by readImage) where options leave a gap.
    const bool tagsAgree = !format || !fi.taggedFormat || *fi.taggedFormat == *format;
    if (tagsAgree) {
        if (!format && fi.taggedFormat) format = fi.taggedFormat, decided.format = tags.format;
        if (!layout && fi.taggedLayout && format && layoutValidFor(*format, *fi.taggedLayout) &&
            *fi.taggedLayout != Layout::Separate)
            layout = fi.taggedLayout, decided.layout = tags.layout;
    }
    if (!layout) {
        if (auto d = detectLayout(w, h, format)) {
            if (!format) decided.format = Decision::AspectRatio;
            format = d->format;
            layout = d->layout;
            decided.layout = Decision::AspectRatio;
        } else {
            throw Error(Error::Kind::Input, quoted(path) + ": a " + std::to_string(w) + "x" + std::to_string(h) +
                                                " image is not " +
                                                (format ? "a " + std::string(toString(*format)) + " map"
                                                        : std::string("an environment map of any known shape")) +
                                                "; " + expectedShapes(format));
        }
    }
    if (!format) {  // a Single layout forced without a format: take it from the aspect ratio
        if (auto d = detectLayout(w, h); d && d->layout == Layout::Single) format = d->format, decided.format = Decision::AspectRatio;
        else
            throw Error(Error::Kind::Input, quoted(path) + ": layout single needs a 2:1 (lat-long) or square "
                                                           "(sphere) image, got " + std::to_string(w) + "x" +
                                                std::to_string(h));
    }

    Grid grid = Grid::Cell;
    if (options.grid) grid = *options.grid, decided.grid = Decision::Option;
    else if (tagsAgree && fi.taggedGrid) grid = *fi.taggedGrid, decided.grid = tags.grid;
    if (*layout == Layout::ExrCube) {
        if (options.grid && *options.grid != Grid::Node)
            throw Error(Error::Kind::Usage, quoted(path) + ": layout exr is OpenEXR's cube, whose grid is node");
        if (!options.grid) decided.grid = decided.layout;  // the layout's grid
        grid = Grid::Node;
    }

    EnvMap map;
    try {
        map = unpackLayout(img.view(), *format, *layout, grid);
    } catch (const Error& e) {
        if (e.kind() != Error::Kind::Input) throw;
        throw Error(Error::Kind::Input, quoted(path) + ": " + e.what() + " (" + expectedShapes(*format) + ")");
    }
    decideConvention(map, options, fi, decided);
    if (info) {
        *info = fi;
        info->decided = decided;
    }
    return map;
}

OutputTarget outputTarget(Format format, const std::string& path, Layout layout, std::optional<Grid> grid,
                          Convention convention) {
    const bool pattern = path.find('%') != std::string::npos;
    const std::string ext = extension(path);
    const ConventionFormat& row = requireConventionFormat(convention, format);
    const ConventionFacts& facts = conventionFacts(convention);
    if (!grid && facts.grid) grid = facts.grid;
    OutputTarget t;
    t.faceNaming = facts.faceNaming;
    t.layout = layout;
    // The convention's layout, unless the grid asked for is one it cannot hold (OpenEXR's cube
    // is node-grid).
    if (t.layout == Layout::Auto && !pattern && row.layout != Layout::Auto &&
        (row.layout != Layout::ExrCube || !grid || *grid == Grid::Node))
        t.layout = row.layout;
    if (t.layout == Layout::Auto) {
        t.layout = pattern ? Layout::Separate : defaultLayout(format, ext);
        if (t.layout == Layout::ExrCube && grid && *grid != Grid::Node) t.layout = defaultLayout(format, "");
    }
    if (!layoutValidFor(format, t.layout))
        throw Error(Error::Kind::Usage, "layout " + std::string(toString(t.layout)) + " does not suit a " +
                                            std::string(toString(format)) + " map");
    if (grid) {
        t.grid = *grid;
        if (t.layout == Layout::ExrCube && t.grid != Grid::Node)
            throw Error(Error::Kind::Usage, "layout exr is OpenEXR's cube, whose texel grid is node");
    } else {
        // OpenEXR's envmaps sample on the node grid (ImfEnvmap divides by size - 1).
        const bool exrEnvmap = ext == ".exr" && !exrEnvmapOf(format).empty() && t.layout == defaultLayout(format, ".exr");
        t.grid = t.layout == Layout::ExrCube || exrEnvmap ? Grid::Node : Grid::Cell;
    }
    return t;
}

namespace {

// A KTX2 or DDS file of a cube's levels (chain[0] has n0 x n0 faces), written atomically.
WriteReport writeTextureContainer(const std::vector<io::CubeLevel>& chain, int n0, const std::string& path,
                                  const WriteOptions& options, int channels) {
    WriteReport report;
    const bool alpha = channels == 2 || channels == 4;
    std::vector<io::PendingFile> pending{io::writeBytesTemp(extension(path) == ".ktx2"
                                                                ? io::encodeKtx2(chain, n0, options, report, alpha)
                                                                : io::encodeDds(chain, n0, options, report, alpha),
                                                            path, report)};
    io::commit(pending, &report);
    report.files.push_back(pending[0].name);
    return report;
}

}  // namespace

WriteReport writeCubeMipChain(std::span<const EnvMap> levels, const std::string& path, const WriteOptions& options) {
    const std::string ext = extension(path);
    if (ext != ".ktx2" && ext != ".dds" && ext != ".exr")
        throw Error(Error::Kind::Usage, quoted(path) + ": a cube map with its own mip levels is written to .exr, .ktx2 "
                                                       "or .dds");
    const std::vector<io::CubeLevel> chain = io::cubeLevelsOf(levels, path);  // the checks of every container
    if (ext != ".exr") return writeTextureContainer(chain, levels[0].faceWidth(), path, options, levels[0].channels());
    // libenvmap's tags say what the levels are: OpenEXR's own cube (its envmap attribute) is on
    // the node grid, these faces on the cell grid, so the attribute is not written.
    io::Attributes attrs{{"envmap:format", "cube"},
                         {"envmap:layout", std::string(toString(Layout::VStrip))},
                         {"envmap:grid", std::string(toString(Grid::Cell))},
                         {"envmap:levels", std::to_string(levels.size())}};
    if (levels[0].convention() != Convention::OpenGl)
        attrs.push_back({"envmap:convention", std::string(modeName(levels[0].convention()))});
    // The faces as a vertical strip, level by level, then OpenEXR's further levels by the rule
    // of every mip-mapped OpenEXR output (io/map_mips.cpp).
    std::vector<Image> mipLevels = io::exrMipLevels(levels, Layout::VStrip, path);
    WriteReport report;
    report.mipLevels = int(mipLevels.size()) + 1;
    const Image level0 = packLayout(levels[0], Layout::VStrip);
    io::RowSource rows = io::rowsOf(level0);
    rows.mipLevels = &mipLevels;
    std::vector<io::PendingFile> pending{io::writeTemp(rows, path, options, attrs, report)};
    io::commit(pending, &report);
    report.files.push_back(pending[0].name);
    return report;
}

namespace {

// The levels of a KTX2 or DDS cube map, RGB, as stored (io/ktx2.cpp, io/dds.cpp).
std::vector<EnvMap> readContainerChain(const std::string& path, bool ktx2) {
    std::vector<EnvMap> levels;
    std::uint32_t count = 1;
    for (std::uint32_t l = 0; l < count; ++l) {
        oiio::Header h;
        bool opened = false, handled = true;
        std::string error;
        Image img;
        const oiio::Allocate allocate = [&](const oiio::Header& header, int& channels) -> float* {
            if (header.get("envmap:format") != "cube")
                throw Error(Error::Kind::Input, quoted(path) + ": a 2D texture, not a cube map with mip levels");
            channels = 3;
            img = Image(header.width, header.height, 3);
            return img.data();
        };
        const bool ok = ktx2 ? io::readKtx2(path, h, allocate, opened, error, l, &count)
                             : io::readDds(path, h, allocate, opened, error, handled, l, &count);
        if (!ok)
            throw Error(Error::Kind::Input, quoted(path) + ": mip level " + std::to_string(l) + " of this " +
                                                (ktx2 ? "KTX2" : "DDS") + " file cannot be read (" +
                                                (handled ? error : "a texel format libenvmap does not read") + ")");
        levels.push_back(unpackLayout(img.view(), Format::Cube, Layout::VStrip, Grid::Cell));
    }
    return levels;
}

}  // namespace

std::vector<EnvMap> readCubeMipChain(const std::string& path, int threads) {
    const io::Magic magic = io::readMagic(path);
    if (io::isKtx2(magic) || io::isDds(magic)) return readContainerChain(path, io::isKtx2(magic));
    std::vector<Image> images;
    oiio::Header header;  // its strings: the file's string attributes
    std::string error;
    if (!io::readExrMipLevels(path, images, header.strings, threads, error))
        throw Error(Error::Kind::Input, quoted(path) + ": not a mip-mapped OpenEXR cube: " + error);
    auto tag = [&](const char* name) { return header.get(name); };
    if (tag("envmap:format") != "cube")
        throw Error(Error::Kind::Input, quoted(path) + ": no envmap:format cube tag (a chain of writeCubeMipChain, "
                                                       "envmap ibl --specular, is expected)");
    const auto layout = parseMode<Layout>(tag("envmap:layout"));
    const auto grid = parseMode<Grid>(tag("envmap:grid"));
    if (!layout || !grid)
        throw Error(Error::Kind::Input, quoted(path) + ": the envmap:layout '" + tag("envmap:layout") + "' or envmap:grid '" +
                                            tag("envmap:grid") + "' tag is missing or unknown");
    std::optional<Convention> convention = Convention::OpenGl;
    if (const std::string c = tag("envmap:convention"); !c.empty()) convention = parseMode<Convention>(c);
    if (!convention) throw Error(Error::Kind::Input, quoted(path) + ": unknown envmap:convention '" + tag("envmap:convention") + "'");
    std::size_t count = images.size();
    if (const std::string l = tag("envmap:levels"); !l.empty()) {
        char* end = nullptr;
        const long v = std::strtol(l.c_str(), &end, 10);
        if (*end != '\0' || v < 1 || std::size_t(v) > images.size())
            throw Error(Error::Kind::Input, quoted(path) + ": envmap:levels '" + l + "' for a file of " +
                                                std::to_string(images.size()) + " levels");
        count = std::size_t(v);
    }
    std::vector<EnvMap> levels;
    for (std::size_t l = 0; l < count; ++l) {
        try {
            levels.push_back(unpackLayout(images[l].view(), Format::Cube, *layout, *grid));
        } catch (const Error& e) {
            if (l == 0) throw Error(Error::Kind::Input, quoted(path) + ": level 0: " + e.what());
            break;  // OpenEXR's levels below the cube's own (envmap:levels absent)
        }
        levels.back().setConvention(*convention);
        if (l > 0 && levels[l].size() != levels[0].size() >> l)
            throw Error(Error::Kind::Input, quoted(path) + ": level " + std::to_string(l) + " has faces of " +
                                                std::to_string(levels[l].size()) + ", not half the level above");
    }
    return levels;
}

WriteReport writeEnvMap(const EnvMap& map, const std::string& path, const WriteOptions& options) {
    if (map.empty()) throw Error(Error::Kind::Usage, quoted(path) + ": the map to write is empty");
    const bool pattern = path.find('%') != std::string::npos;
    const std::string ext = extension(path);
    if ((ext == ".ktx2" || ext == ".dds") && !pattern) {  // containers of their own: six faces and their mips
        const std::vector<io::CubeLevel> chain = io::cubeMipChain(map, io::cubeMipLevels(map, path, options.mips));
        return writeTextureContainer(chain, map.faceWidth(), path, options, map.channels());
    }
    if (options.mips && (ext != ".exr" || pattern))
        throw Error(Error::Kind::Usage, quoted(path) + ": mip levels are written to KTX2, DDS and OpenEXR outputs (one file) only");
    if (options.packed != PackedFloat::None)
        throw Error(Error::Kind::Usage, quoted(path) + ": packed floats (" + std::string(modeName(options.packed)) +
                                            ") are written to KTX2 and DDS outputs only");
    Layout layout = options.layout;
    if (layout == Layout::Auto) layout = outputTarget(map.format(), path, Layout::Auto, map.grid(), map.convention()).layout;
    if (!layoutValidFor(map.format(), layout))
        throw Error(Error::Kind::Usage, "layout " + std::string(toString(layout)) + " cannot hold a " +
                                            std::string(toString(map.format())) + " map");
    if (layout == Layout::Separate && !pattern)
        throw Error(Error::Kind::Usage, quoted(path) + ": layout separate writes one file per face and needs a '%' "
                                                       "in the name (replaced by +X..-Z or front/back)");
    if (pattern && layout != Layout::Separate && layout != Layout::ExrCube)
        throw Error(Error::Kind::Usage, quoted(path) + ": a '%' in the name writes one file per face (layout "
                                                       "separate, or exr for exrenvmap-style faces), not layout " +
                                            std::string(toString(layout)));
    if (layout == Layout::ExrCube && map.grid() != Grid::Node)
        throw Error(Error::Kind::Usage, quoted(path) + ": layout exr is OpenEXR's cube, whose texel centres lie on "
                                                       "the face edges (grid node); this map has grid cell");

    io::Attributes attrs{{"envmap:format", std::string(toString(map.format()))},
                         {"envmap:layout", std::string(toString(layout))},
                         {"envmap:grid", std::string(toString(map.grid()))}};
    if (map.convention() != Convention::OpenGl) attrs.push_back({"envmap:convention", std::string(modeName(map.convention()))});
    WriteReport report;
    std::vector<io::PendingFile> pending;
    // A tiled, mip-mapped OpenEXR file: its levels 1, 2, ... (io/map_mips.cpp).
    std::vector<Image> mipLevels;
    if (options.mips) {
        mipLevels = io::exrMipLevels(std::span<const EnvMap>(&map, 1), layout, path);
        report.mipLevels = int(mipLevels.size()) + 1;
    }
    try {
        if (!pattern) {
            if (ext == ".exr") {
                if (layout == Layout::ExrCube) attrs.emplace_back("textureformat", "CubeFace Environment");
                else if (map.format() == Format::LatLong && map.grid() == Grid::Node)
                    attrs.emplace_back("textureformat", "LatLong Environment");
            }
            if (ext == ".exr" && detail::rowsInOneFace(map.format(), layout)) {
                // OpenEXR takes the faces' rows where they are: no packed copy of the map.
                io::RowSource rows;
                rows.width = map.faceWidth();
                rows.height = map.faceHeight() * (layout == Layout::Single ? 1 : 6);
                rows.channels = map.channels();
                rows.row = [&map, layout](int y, std::ptrdiff_t& step) { return detail::packedRow(map, layout, y, step); };
                if (layout == Layout::Single || layout == Layout::VStrip) rows.contiguous = map.storage().data();
                if (options.mips) rows.mipLevels = &mipLevels;
                pending.push_back(io::writeTemp(rows, path, options, attrs, report));
            } else {
                const Image packed = packLayout(map, layout);
                io::RowSource rows = io::rowsOf(packed);
                if (options.mips) rows.mipLevels = &mipLevels;
                pending.push_back(io::writeTemp(rows, path, options, attrs, report));
            }
        } else {
            const std::vector<std::string> names = separateFaceNames(map.format(), options.faceNaming);
            const int n = map.faceWidth(), c = map.channels();
            Image exrStrip;
            if (layout == Layout::ExrCube) exrStrip = packLayout(map, Layout::ExrCube);
            for (int i = 0; i < map.faceCount(); ++i) {
                Image face(n, map.faceHeight(), c);
                if (layout == Layout::ExrCube) copyPixels(exrStrip.view().sub(0, i * n, n, n), face.view());
                else copyPixels(map.face(i), face.view());
                io::Attributes fa = attrs;
                fa.emplace_back("envmap:face", names[std::size_t(i)]);
                pending.push_back(io::writeTemp(face, substitute(path, names[std::size_t(i)]), options, fa, report));
            }
        }
    } catch (...) {
        io::discard(pending);
        throw;
    }
    io::commit(pending, &report);
    for (const auto& p : pending) report.files.push_back(p.name);
    return report;
}

}  // namespace envmap
