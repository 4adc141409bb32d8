// envmap — the command-line tool. A table of subcommands, each in cmd_<name>.cpp.
#include "cli.h"

#include <envmap/features.h>
#include <envmap/gpu.h>

#include <envmap/io.h>

#include <csignal>
#include <iostream>
#include <signal.h>

namespace envmap::cli {

const std::vector<Command>& commands() {
    static const std::vector<Command> table{
        {"convert", "convert an environment map between formats and layouts", cmdConvert, convertOptions},
        {"info", "describe a map file: format, layout, size, conventions, statistics", cmdInfo, infoOptions},
        {"analyze", "per-texel solid angle and distortion of a format", cmdAnalyze, analyzeOptions},
        {"bake", "bake a cube map from a scene (raster on the GPU or Embree rays)", cmdBake, bakeOptions},
        {"preview", "render a reflective object lit by a map", cmdPreview, previewOptions},
        {"ibl", "prefiltered lighting: GGX specular mip chain, irradiance, SH, DFG table", cmdIbl, iblOptions},
        {"batch", "run many jobs from a manifest or a glob, resumable and sharded (Slurm, GNU parallel)", cmdBatch,
         batchOptions},
    };
    return table;
}

}  // namespace envmap::cli

namespace {

// SIGINT, SIGTERM, SIGHUP: the temporaries being written are removed, then the signal ends
// the process as it would have (default action, re-raised), so the exit status still tells.
extern "C" void removeTemporariesAndDie(int sig) {
    envmap::removeTemporaries();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void installSignalHandlers() {
    struct sigaction sa {};
    sa.sa_handler = removeTemporariesAndDie;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        // A signal ignored by the parent (nohup, a shell's background job) stays ignored.
        if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sig, &sa, nullptr);
    }
}

void printVersion() {
    const auto f = envmap::buildFeatures();
    std::cout << "envmap " << f.version << " (OpenImageIO " << f.oiioVersion << ")\n"
              << "  OpenColorIO: " << (f.ocio ? "built in" : "not built (8-bit files use the sRGB curve)") << "\n"
              << "  OpenGL/EGL:  " << (f.gl ? "built in" : "not built") << "\n"
              << "  Embree:      " << (f.embree ? "built in" : "not built") << "\n";
    if (f.gl) {  // --version asks for the GPU explicitly: this makes the headless context
        const auto g = envmap::gpuInfo();
        if (g.available)
            std::cout << "  GPU:         " << g.glRenderer << ", OpenGL " << g.glVersion << " (EGL " << g.eglVendor << " "
                      << g.eglVersion << ", " << g.platform << ")\n";
        else
            std::cout << "  GPU:         unavailable: " << g.reason << "\n";
    }
}

void printHelp() {
    std::cout << "usage: envmap <command> [options]    (envmap help <command> or envmap <command> --help for details)\n\ncommands:\n";
    std::cout << envmap::cli::commandList(envmap::cli::commands()) << "\nexit codes: 0 ok, 1 internal error, 2 usage, 3 bad input, 4 output failed,\n"
                 "            5 unsupported here (back-end missing), 6 numeric policy (--nan error),\n"
                 "            7 batch: at least one job failed\n";
}

}  // namespace

int main(int argc, char** argv) {
    using namespace envmap::cli;
    installSignalHandlers();
    std::vector<std::string> args(argv + 1, argv + argc);
    // `envmap help CMD` is `envmap CMD --help`.
    if (args.size() == 2 && args[0] == "help") return dispatch("envmap", commands(), {args[1], "--help"});
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        printHelp();
        return checkStdout("envmap", args.empty() ? kUsage : kOk);
    }
    if (args[0] == "--version" || args[0] == "version") {
        printVersion();
        return checkStdout("envmap", kOk);
    }
    return dispatch("envmap", commands(), args);
}
