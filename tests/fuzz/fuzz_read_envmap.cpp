// libFuzzer target fuzz_read_envmap: see harness.h (readEnvMapInput) for what the bytes mean
// and what is checked.
#include "harness.h"

#include <OpenImageIO/imageio.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // The selector byte picks the file's extension, so its reader is the one to exercise:
    // without this, OpenImageIO retries every broken file with all of its ~30 readers
    // (9 inputs/s instead of hundreds).
    OIIO::attribute("try_all_readers", 0);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    envmap::fuzz::readEnvMapInput(data, size);
    return 0;
}
