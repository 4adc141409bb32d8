// libFuzzer target fuzz_layout: see harness.h (layoutInput) for what the bytes mean and what is checked.
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    envmap::fuzz::layoutInput(data, size);
    return 0;
}
