// Replays the fuzz seed corpus (tests/fuzz/corpus/<target>/) and every input a fuzzer ever
// crashed on (tests/data/regress/<target>-<what>.bin) through the fuzz harnesses, in the
// ordinary test binary (and so under the sanitizer build too). A harness aborts on a broken
// invariant; an exception other than envmap::Error fails the test.
#include "fuzz/harness.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

namespace fs = std::filesystem;

namespace {

using Harness = void (*)(const std::uint8_t*, std::size_t);

const std::map<std::string, Harness>& harnesses() {
    static const std::map<std::string, Harness> h{{"read_envmap", envmap::fuzz::readEnvMapInput},
                                                   {"layout", envmap::fuzz::layoutInput},
                                                   {"scene_obj", envmap::fuzz::objInput},
                                                   {"scene_gltf", envmap::fuzz::gltfInput}};
    return h;
}

std::vector<std::uint8_t> bytesOf(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void replay(Harness h, const fs::path& p) {
    SCOPED_TRACE(p.string());
    const std::vector<std::uint8_t> b = bytesOf(p);
    try {
        h(b.data(), b.size());
    } catch (const std::exception& e) {
        ADD_FAILURE() << p << ": an exception other than envmap::Error escaped: " << e.what();
    }
}

}  // namespace

TEST(FuzzRegress, SeedCorpusIsHandled) {
    const fs::path root = fs::path(ENVMAP_SOURCE_DIR) / "tests/fuzz/corpus";
    int files = 0;
    for (const auto& [target, h] : harnesses()) {
        ASSERT_TRUE(fs::is_directory(root / target)) << "no seeds for fuzz_" << target;
        for (const auto& e : fs::directory_iterator(root / target)) {
            replay(h, e.path());
            ++files;
        }
    }
    EXPECT_GE(files, 20);
}

TEST(FuzzRegress, EveryCrashInputIsHandled) {
    const fs::path dir = fs::path(ENVMAP_SOURCE_DIR) / "tests/data/regress";
    if (!fs::is_directory(dir)) GTEST_SKIP() << "no regression inputs yet";
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name == "README.md") continue;
        const auto dash = name.find('-');
        ASSERT_NE(dash, std::string::npos) << name << ": expected <target>-<what>.bin";
        const auto it = harnesses().find(name.substr(0, dash));
        ASSERT_NE(it, harnesses().end()) << name << ": unknown fuzz target '" << name.substr(0, dash) << "'";
        replay(it->second, e.path());
    }
}
