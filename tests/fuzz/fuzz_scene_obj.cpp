// libFuzzer target fuzz_scene_obj: see harness.h (objInput) for what the bytes mean and what is checked.
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    envmap::fuzz::objInput(data, size);
    return 0;
}
