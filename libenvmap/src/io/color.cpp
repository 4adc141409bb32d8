// Colour transforms at the file boundary: OpenColorIO with the config of data/ocio/ when
// built with it, else a built-in exact sRGB curve (IEC 61966-2-1) and the identity.
//
// Config: the file $ENVMAP_OCIO_CONFIG names, else data/ocio/config.ocio as compiled into the
// library (kEmbeddedOcioConfig, cmake/EmbedText.cmake): nothing is read from the source tree.
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>

#ifdef ENVMAP_HAS_OCIO
#include <OpenColorIO/OpenColorIO.h>
#include <sstream>
namespace OCIO = OCIO_NAMESPACE;
#endif

namespace envmap {

#ifdef ENVMAP_HAS_OCIO
extern const char kEmbeddedOcioConfig[];  // data/ocio/config.ocio (embedded_ocio_config.cpp)
#endif

namespace {

std::string joinNames(const std::vector<std::string>& names) {
    std::string r;
    for (std::size_t i = 0; i < names.size(); ++i) r += (i ? ", " : "") + names[i];
    return r;
}

#ifdef ENVMAP_HAS_OCIO

// What ocioConfigPath() names when no ENVMAP_OCIO_CONFIG is set.
constexpr const char* kEmbeddedConfigName = "built-in data/ocio/config.ocio";

// $ENVMAP_OCIO_CONFIG, or kEmbeddedConfigName.
std::string configPath() {
    if (const char* env = std::getenv("ENVMAP_OCIO_CONFIG"); env && *env) return env;
    return kEmbeddedConfigName;
}

// One config per path, loaded on first use; processors cached per (from, to).
struct OcioState {
    std::mutex mutex;
    std::map<std::string, OCIO::ConstConfigRcPtr> configs;
    std::map<std::string, OCIO::ConstCPUProcessorRcPtr> processors;
};

OcioState& ocio() {
    static OcioState s;
    return s;
}

OCIO::ConstConfigRcPtr config() {
    const std::string path = configPath();
    OcioState& s = ocio();
    std::lock_guard<std::mutex> lock(s.mutex);
    auto it = s.configs.find(path);
    if (it != s.configs.end()) return it->second;
    try {
        OCIO::ConstConfigRcPtr c;
        if (path == kEmbeddedConfigName) {
            std::istringstream text(kEmbeddedOcioConfig);
            c = OCIO::Config::CreateFromStream(text);
        } else {
            c = OCIO::Config::CreateFromFile(path.c_str());
        }
        c->validate();
        s.configs[path] = c;
        return c;
    } catch (const OCIO::Exception& e) {
        throw Error(Error::Kind::Input, "OpenColorIO config '" + path + "' cannot be used: " + e.what() +
                                            " (set ENVMAP_OCIO_CONFIG to a valid config)");
    }
}

OCIO::ConstCPUProcessorRcPtr processor(const std::string& from, const std::string& to) {
    OCIO::ConstConfigRcPtr c = config();
    OcioState& s = ocio();
    const std::string key = configPath() + '\n' + from + '\n' + to;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        auto it = s.processors.find(key);
        if (it != s.processors.end()) return it->second;
    }
    try {
        // LOSSLESS: no fast pow/log approximations; the sRGB curve stays within 1e-6.
        OCIO::ConstCPUProcessorRcPtr p =
            c->getProcessor(from.c_str(), to.c_str())->getOptimizedCPUProcessor(OCIO::OPTIMIZATION_LOSSLESS);
        std::lock_guard<std::mutex> lock(s.mutex);
        s.processors[key] = p;
        return p;
    } catch (const OCIO::Exception& e) {
        throw Error(Error::Kind::Usage, "OpenColorIO cannot convert '" + from + "' to '" + to + "': " + e.what());
    }
}

#else

std::string lowerCase(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Built-in spaces when OCIO is not built in: exact sRGB piecewise curve, linear, raw.
struct BuiltinSpace {
    const char* name;
    std::vector<const char*> aliases;
};
const std::vector<BuiltinSpace>& builtinSpaces() {
    static const std::vector<BuiltinSpace> s{{"lin_rec709", {"linear", "lin_srgb"}},
                                             {"srgb_texture", {"srgb", "srgb_tx"}},
                                             {"raw", {"none"}}};
    return s;
}

// IEC 61966-2-1.
float srgbToLinear(float v) {
    return v <= 0.04045f ? v / 12.92f : float(std::pow((double(v) + 0.055) / 1.055, 2.4));
}
float linearToSrgb(float v) {
    return v <= 0.0031308f ? v * 12.92f : float(1.055 * std::pow(double(v), 1.0 / 2.4) - 0.055);
}

#endif

}  // namespace

std::string ocioConfigPath() {
#ifdef ENVMAP_HAS_OCIO
    return configPath();
#else
    return "";
#endif
}

std::vector<std::string> colorspaces() {
    std::vector<std::string> names;
#ifdef ENVMAP_HAS_OCIO
    OCIO::ConstConfigRcPtr c = config();
    for (int i = 0; i < c->getNumColorSpaces(); ++i) names.emplace_back(c->getColorSpaceNameByIndex(i));
#else
    for (const auto& s : builtinSpaces()) names.emplace_back(s.name);
#endif
    return names;
}

namespace io {

std::string tryCanonicalColorspace(const std::string& name) {
    if (name.empty()) return "";
#ifdef ENVMAP_HAS_OCIO
    const char* canonical = config()->getCanonicalName(name.c_str());
    return canonical ? std::string(canonical) : std::string();
#else
    const std::string k = lowerCase(name);
    for (const auto& s : builtinSpaces()) {
        if (k == s.name) return s.name;
        for (const char* a : s.aliases)
            if (k == a) return s.name;
    }
    return "";
#endif
}

std::string canonicalColorspace(const std::string& name, const std::string& what) {
    std::string c = tryCanonicalColorspace(name);
    if (c.empty())
        throw Error(Error::Kind::Usage, what + ": unknown colour space '" + name + "'; expected one of " +
                                            joinNames(colorspaces()) +
                                            (ocioConfigPath().empty() ? " (OpenColorIO is not built in)"
                                                                      : " (from " + ocioConfigPath() + ")"));
    return c;
}

void transformColor(float* data, std::size_t pixels, int channels, const std::string& from, const std::string& to) {
    if (from == to || pixels == 0) return;
#ifdef ENVMAP_HAS_OCIO
    OCIO::ConstCPUProcessorRcPtr p = processor(from, to);
    if (p->isNoOp()) return;
    if (channels == 3 || channels == 4) {
        // OCIO walks the image in rows; one long row of `pixels` texels is fine.
        OCIO::PackedImageDesc desc(data, long(pixels), 1, channels);
        p->apply(desc);
        return;
    }
    // Grey (with or without alpha): replicate into RGB, transform, take the mean back.
    std::vector<float> rgb(3 * std::min<std::size_t>(pixels, 65536));
    for (std::size_t begin = 0; begin < pixels; begin += 65536) {
        const std::size_t n = std::min<std::size_t>(65536, pixels - begin);
        for (std::size_t i = 0; i < n; ++i)
            std::fill_n(&rgb[3 * i], 3, data[(begin + i) * std::size_t(channels)]);
        OCIO::PackedImageDesc desc(rgb.data(), long(n), 1, 3);
        p->apply(desc);
        for (std::size_t i = 0; i < n; ++i)
            data[(begin + i) * std::size_t(channels)] = (rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / 3.0f;
    }
#else
    const int colour = channels >= 3 ? 3 : 1;
    if (from == "raw" || to == "raw") return;  // data is never transformed
    float (*f)(float) = nullptr;
    if (from == "srgb_texture" && to == "lin_rec709") f = srgbToLinear;
    else if (from == "lin_rec709" && to == "srgb_texture") f = linearToSrgb;
    else
        throw Error(Error::Kind::Internal, "no built-in transform from '" + from + "' to '" + to + "'");
    for (std::size_t i = 0; i < pixels; ++i)
        for (int k = 0; k < colour; ++k) {
            float& v = data[i * std::size_t(channels) + std::size_t(k)];
            v = f(v);
        }
#endif
}

}  // namespace io

}  // namespace envmap
