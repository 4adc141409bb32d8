// envmap-bench — benchmarks and verification reports (bench_tool.h).
#include "bench_tool.h"
#include "cli.h"

#include <iostream>

namespace envmap::bench {

std::vector<int> intList(const std::string& s, const char* option) {
    std::vector<int> out;
    for (const auto& i : cli::splitList(s)) {
        try {
            out.push_back(std::stoi(i));
        } catch (const std::exception&) {
            throw Error(Error::Kind::Usage, std::string(option) + ": '" + i + "' is not an integer");
        }
    }
    return out;
}

namespace {

const std::vector<cli::Command>& commands() {
    static const std::vector<cli::Command> table{
        {"accuracy", "error against run time of every conversion, with peers (exrenvmap, ffmpeg, cmgen)", cmdAccuracy},
        {"budget", "every format at equal texel budgets: reconstruction error and conversion time", cmdBudget},
        {"ibl", "prefiltered IBL: fast GGX chains and cmgen against the exact chain, SH irradiance, with times", cmdIbl},
        {"solid-angle", "texel solid angles against a 113-bit reference and the textbook formulas", cmdSolidAngle},
        {"stability-report", "write docs/stability.md: the stiff and extreme cases, measured", cmdStabilityReport},
    };
    return table;
}

}  // namespace

}  // namespace envmap::bench

int main(int argc, char** argv) {
    using namespace envmap;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        std::cout << "usage: envmap-bench <command> [options]    (envmap-bench <command> --help for details)\n\n"
                     "Benchmarks and verification reports of libenvmap; nothing here is part of `envmap`.\n\ncommands:\n"
                  << cli::commandList(bench::commands());
        return args.empty() ? cli::kUsage : cli::kOk;
    }
    return cli::dispatch("envmap-bench", bench::commands(), args);
}
