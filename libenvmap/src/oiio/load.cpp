// Finds and loads libenvmap_oiio.so (rule in src/oiio/api.h). Never dlclose()d: OpenImageIO
// keeps plugins, threads and atexit handlers.
#include "oiio/api.h"

#include "envmap/error.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

namespace envmap::oiio {

namespace {

struct Loaded {
    const Api* api = nullptr;
    std::string failure;
};

// Candidate paths, in order.
std::vector<std::string> candidates() {
    if (const char* env = std::getenv("ENVMAP_OIIO_MODULE"); env && *env) return {env};
    std::vector<std::string> paths;
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&tryModule), &info) && info.dli_fname && *info.dli_fname) {
        std::error_code ec;
        const std::filesystem::path self = std::filesystem::canonical(info.dli_fname, ec);
        if (!ec) {
            const std::filesystem::path dir = self.parent_path();
            paths.push_back((dir.parent_path() / "lib" / kModuleName).string());
            paths.push_back((dir / kModuleName).string());
        }
    }
    paths.emplace_back(kModuleName);  // the dynamic linker's search path
    return paths;
}

Loaded load() {
    Loaded l;
    std::string tried;
    for (const std::string& path : candidates()) {
        const bool bare = path.find('/') == std::string::npos;
        std::error_code ec;
        if (!bare && !std::filesystem::exists(path, ec)) {
            tried += (tried.empty() ? "" : ", ") + path + " (missing)";
            continue;
        }
        void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            const char* e = dlerror();
            tried += (tried.empty() ? "" : ", ") + path + " (" + (e ? e : "dlopen failed") + ")";
            continue;
        }
        using Entry = const Api* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(lib, kEntryPoint));
        const Api* api = entry ? entry() : nullptr;
        if (!api || api->abi != kAbi) {
            tried += (tried.empty() ? "" : ", ") + path + " (not a module of this build)";
            continue;
        }
        l.api = api;
        return l;
    }
    l.failure = std::string("the OpenImageIO module ") + kModuleName + " cannot be loaded: tried " + tried +
                " (set ENVMAP_OIIO_MODULE to its path)";
    return l;
}

const Loaded& loaded() {
    static std::once_flag once;
    static Loaded l;
    std::call_once(once, [] { l = load(); });
    return l;
}

}  // namespace

const Api* tryModule(std::string* why) {
    const Loaded& l = loaded();
    if (!l.api && why) *why = l.failure;
    return l.api;
}

const Api& module(const std::string& what) {
    const Loaded& l = loaded();
    if (!l.api) throw Error(Error::Kind::Unsupported, what + " needs OpenImageIO, but " + l.failure);
    return *l.api;
}

}  // namespace envmap::oiio
