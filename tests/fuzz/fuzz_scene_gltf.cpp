// libFuzzer target fuzz_scene_gltf: see harness.h (gltfInput) for what the bytes mean and what is checked.
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    envmap::fuzz::gltfInput(data, size);
    return 0;
}
