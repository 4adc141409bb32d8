// Throughput of the CPU conversion (output Mtexel/s, and per core) for each filter, beside the
// time to memcpy the same bytes (input + output) measured in the same case: `vs_memcpy` is
// how many memcpys of the case's bytes one conversion costs (the distance to the memory limit).
//   build/bin/envmap_bench --benchmark_filter=Convert
//   scripts/throughput   (runs it and writes bench/results/throughput.{json,md})
#include "../tests/support/analytic_env.h"

#include <envmap/convert.h>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

using namespace envmap;

namespace {

const EnvMap& source(Format f, int size) {
    static std::vector<std::pair<std::pair<int, int>, EnvMap>> cache;
    for (auto& [k, m] : cache)
        if (k.first == int(f) && k.second == size) return m;
    test::AnalyticEnv env;
    env.lobePeak = 1000;
    cache.push_back({{int(f), size}, test::makeAnalytic(f, size, env)});
    return cache.back().second;
}

// args: from, to, source size, output size, filter, threads
void BM_Convert(benchmark::State& state) {
    const Format from = Format(state.range(0)), to = Format(state.range(1));
    const EnvMap& src = source(from, int(state.range(2)));
    ConvertOptions o;
    o.to = to;
    o.size = int(state.range(3));
    o.filter = Filter(state.range(4));
    o.threads = int(state.range(5));
    std::size_t texels = 0, outFloats = 0;
    double seconds = 0;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        EnvMap out = convert(src, o);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        texels = out.texelCount();
        outFloats = out.storage().pixels().size();
        benchmark::DoNotOptimize(out.storage().data());
    }
    // memcpy of the input + output bytes, best of 5, in the same case.
    {
        const std::size_t floats = src.storage().pixels().size() + outFloats;
        std::vector<float> a(floats, 1.0f), b(floats);
        double best = 1e30;
        for (int i = 0; i < 5; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            std::memcpy(b.data(), a.data(), floats * sizeof(float));
            benchmark::ClobberMemory();
            best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        state.counters["memcpy_ms"] = best * 1e3;
        state.counters["vs_memcpy"] = seconds / double(state.iterations()) / best;
    }
    state.counters["Mtexel/s"] = benchmark::Counter(double(texels) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["Mtexel/s/core"] =
        benchmark::Counter(double(texels) * 1e-6 / resolveThreads(o.threads), benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(std::string(toString(from)) + "->" + std::string(toString(to)) + " " +
                   std::string(toString(o.filter)));
}

// memcpy of input + output bytes of the same case.
void BM_Memcpy(benchmark::State& state) {
    const std::size_t bytes = std::size_t(state.range(0)) * 3 * sizeof(float);
    std::vector<float> a(bytes / sizeof(float), 1.0f), b(a.size());
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(bytes));
}

void convertArgs(benchmark::internal::Benchmark* b) {
    const int L = int(Format::LatLong), C = int(Format::Cube), S = int(Format::Sphere), P = int(Format::Paraboloid);
    for (int filter : {int(Filter::Nearest), int(Filter::Bilinear), int(Filter::Bicubic), int(Filter::Area)})
        for (int threads : {1, 0}) {
            b->Args({L, C, 2048, 256, filter, threads});   // reduce 2x
            b->Args({C, L, 256, 1024, filter, threads});
            b->Args({L, S, 2048, 512, filter, threads});
            b->Args({L, P, 2048, 512, filter, threads});
        }
    // Bilinear cost must not grow with the source size: the same output from 4x larger sources.
    for (int srcSize : {512, 2048, 8192}) b->Args({L, C, srcSize, 256, int(Filter::Bilinear), 1});
    // The area filter's conservative remapping (convert/area.cpp) on one and two threads: a
    // 2048 lat-long to cubes of 128, 256 and 1024, and cubes to lat-long.
    for (int threads : {1, 2}) {
        for (int outSize : {128, 256, 1024}) b->Args({L, C, 2048, outSize, int(Filter::Area), threads});
        b->Args({C, L, 512, 512, int(Filter::Area), threads});
        b->Args({C, L, 1024, 512, int(Filter::Area), threads});
    }
    // Cost grows linearly with the output texels: 16x the texels per step, same source.
    for (int filter : {int(Filter::Bilinear), int(Filter::Area)})
        for (int outSize : {64, 256, 1024}) b->Args({L, C, 4096, outSize, filter, 1});
    // The speed target's case: lat-long 4096 -> cube 1024, bilinear, on two threads.
    b->Args({L, C, 4096, 1024, int(Filter::Bilinear), 2});
}

}  // namespace

BENCHMARK(BM_Convert)->Apply(convertArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
// input 2048x1024 + output 6x256^2 texels
BENCHMARK(BM_Memcpy)->Arg(2048 * 1024 + 6 * 256 * 256)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
