// Running the built `envmap` (ENVMAP_CLI) and `envmap-bench` (ENVMAP_BENCH_TOOL) from the CLI tests: a per-test temporary folder,
// the command's exit code and captured output.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace envmap::test {

// A fresh folder for the running test (suite, name and pid in its name), removed afterwards.
class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = std::filesystem::temp_directory_path() /
                ("envmap_cli_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() { std::filesystem::remove_all(path_); }
    std::string operator/(const std::string& n) const { return (path_ / n).string(); }
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

inline std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Result {
    int code = -1;
    std::string out, err;
};

// Runs `PROGRAM ARGS` (arguments already shell-quoted where needed).
inline Result runProgram(const std::string& program, const std::string& args, const TempDir& dir) {
    const std::string o = dir / "stdout.txt", e = dir / "stderr.txt";
    const int status = std::system(("'" + program + "' " + args + " > '" + o + "' 2> '" + e + "'").c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(o);
    r.err = readText(e);
    return r;
}

#ifdef ENVMAP_CLI  // the CLI tests; the unit tests use the folder only
// Runs `envmap ARGS`.
inline Result runEnvmap(const std::string& args, const TempDir& dir) { return runProgram(ENVMAP_CLI, args, dir); }
#endif

inline std::string q(const std::string& s) { return "'" + s + "'"; }

}  // namespace envmap::test
