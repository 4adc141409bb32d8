// The interface between the library and its OpenImageIO module, libenvmap_oiio.so (built from
// src/oiio/module.cpp, dlopen()ed by src/oiio/load.cpp on first use), so that a process that
// only touches OpenEXR files never loads OpenImageIO and the ~260 shared objects it links.
// Standard types only. Both sides are built together; kAbi refuses a module of another build.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace envmap::oiio {

inline constexpr int kAbi = 3;
inline constexpr const char* kEntryPoint = "envmap_oiio_api";  // extern "C" const Api* ()
inline constexpr const char* kModuleName = "libenvmap_oiio.so";

using Strings = std::vector<std::pair<std::string, std::string>>;

// What a file's header says, as src/io/file.cpp checks it (src/io/exr.cpp fills the same
// struct for OpenEXR files). Channels are in OpenImageIO's order.
struct Header {
    std::string fileFormat;  // OpenImageIO's format name: "openexr", "png", ...
    int width = 0, height = 0, depth = 1;
    // The stored pixels where they differ from width x height (an OpenEXR data window other
    // than the display window); 0: the same.
    int storedWidth = 0, storedHeight = 0;
    bool deep = false;
    std::vector<std::string> channelNames;
    std::string pixelType;  // "half", "float", "uint8", ...
    bool integer = false;   // pixelType is an integer type (decoded as normalised values)
    std::string exrEnvmap;  // OpenEXR's envmap attribute: "latlong", "cube" or ""
    std::string compression;  // OpenEXR's compression ("zip", "dwaa", ...); "" for other formats
    int bitsPerSample = 0;    // oiio:BitsPerSample where the format stores fewer bits than pixelType
    Strings strings;        // string attributes (envmap:*, ImageDescription, oiio:ColorSpace, ...)
    std::vector<std::string> notes;  // what the reader did that the caller should be told (warnings)

    std::string get(const std::string& key) const {
        for (const auto& [k, v] : strings)
            if (k == key) return v;
        return "";
    }
};

// Called once the header is known: returns the float buffer (width x height x `channels`) for
// the leading `channels` channels, or nullptr to stop after the header. May throw.
using Allocate = std::function<float*(const Header&, int& channels)>;

enum class PixelType { Uint8, Half, Float };

struct WriteRequest {
    int width = 0, height = 0, channels = 0;
    PixelType type = PixelType::Float;
    const void* pixels = nullptr;  // interleaved: uint8 for Uint8, float otherwise
    Strings attributes;            // string attributes, in order (OpenImageIO names)
    // The open temporary to write into (the library created it). A writer that takes an
    // OpenImageIO I/O proxy writes through this descriptor, every byte checked; one that does
    // not writes the file by its path and `wroteFd` stays false (the caller then verifies it).
    int fd = -1;
    bool* wroteFd = nullptr;
    std::string name;  // the final file's path: the only name a message may give
};

// Where a write failed.
enum class WriteStage { Done, Create, Pixels, Finish };

struct TextBox {
    int xbegin = 0, xend = 0, ybegin = 0, yend = 0;
    bool defined = false;
};

struct Api {
    int abi = kAbi;
    const char* (*version)();
    // Reads `path`: fills `header`, calls `allocate`, reads what it asked for. Returns false with
    // `error` set; `opened` tells whether the file opened as an image at all.
    bool (*read)(const std::string& path, Header& header, const Allocate& allocate, bool& opened, std::string& error);
    // The writer's format name for `path`'s extension, or "" with `error` set.
    std::string (*writerFormat)(const std::string& path, std::string& error);
    // Writes the temporary `path` (through request.fd where the writer can). Write errors of
    // the file system are never left to the codec (libjpeg exits on them): the descriptor's
    // writer records the first one and the write fails at WriteStage::Finish.
    WriteStage (*write)(const std::string& path, const WriteRequest& request, std::string& error);
    // Drawing on an interleaved RGB float image of w x h (OpenImageIO's ImageBufAlgo).
    TextBox (*textSize)(const std::string& text, int size, const std::string& font);
    void (*renderText)(float* rgb, int w, int h, int x, int y, const std::string& text, int size,
                       const std::string& font, const float* colour);
    void (*renderBox)(float* rgb, int w, int h, int x0, int y0, int x1, int y1, const float* colour, bool fill);
    void (*renderLine)(float* rgb, int w, int h, int x0, int y0, int x1, int y1, const float* colour);
};

// The module, loaded on first call (src/oiio/load.cpp). Search: $ENVMAP_OIIO_MODULE if set
// (that file only); else, from the folder of the object holding the library (the executable
// for the static library), ../lib/ and that folder itself; then the dynamic linker's path.
// Throws Error(Unsupported) saying that `what` needs the module and why it cannot be loaded.
const Api& module(const std::string& what);
// The module, or nullptr with `why` set.
const Api* tryModule(std::string* why = nullptr);

}  // namespace envmap::oiio
