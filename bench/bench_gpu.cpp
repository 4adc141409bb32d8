// GPU conversion against the CPU conversion of the same case, in the same run:
// cube N (bilinear, smooth field plus per-texel noise) -> lat-long 4N.
// Counters: Mtexel/s (output texels per second of wall time), and for the GPU the mean
// milliseconds per call of prepare (CPU-side padding), upload, draw and read-back.
#include <envmap/convert.h>
#include <envmap/gpu.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

namespace {

using namespace envmap;

EnvMap source(int n) {
    EnvMap m(Format::Cube, n, 3);
    std::uint32_t h = 1;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d d = faceToDirection(Format::Cube, f, (x + 0.5) / n, (y + 0.5) / n);
                float* p = m.face(f).at(x, y);
                for (int k = 0; k < 3; ++k) {
                    h = h * 1664525u + 1013904223u;
                    p[k] = float(1.0 + 0.5 * d.x + 0.3 * d.y * d.y) + float(h >> 24) * 1e-3f;
                }
            }
    return m;
}

ConvertOptions options(int n) {
    ConvertOptions o;
    o.to = Format::LatLong;
    o.size = 4 * n;
    o.filter = Filter::Bilinear;
    return o;
}

void BM_ConvertGpu(benchmark::State& state) {
    const int n = int(state.range(0));
    const GpuInfo info = gpuInfo();
    if (!info.available) {
        state.SkipWithError(("no GPU context: " + info.reason).c_str());
        return;
    }
    const EnvMap src = source(n);
    const ConvertOptions o = options(n);
    GpuTimings t;
    (void)convertGpu(src, o, &t);  // compiles the variant outside the timed loop
    double prepare = 0, upload = 0, draw = 0, readback = 0;
    std::int64_t texels = 0;
    for (auto _ : state) {
        EnvMap dst = convertGpu(src, o, &t);
        benchmark::DoNotOptimize(dst.storage().data());
        prepare += t.prepare;
        upload += t.upload;
        draw += t.draw;
        readback += t.readback;
        texels += std::int64_t(dst.texelCount());
    }
    using C = benchmark::Counter;
    state.counters["Mtexel/s"] = C(double(texels) * 1e-6, C::kIsRate);
    state.counters["prepare_ms"] = C(prepare * 1e3, C::kAvgIterations);
    state.counters["upload_ms"] = C(upload * 1e3, C::kAvgIterations);
    state.counters["draw_ms"] = C(draw * 1e3, C::kAvgIterations);
    state.counters["readback_ms"] = C(readback * 1e3, C::kAvgIterations);
    state.counters["draw_Mtexel/s"] = C(draw > 0 ? double(texels) * 1e-6 / draw : 0.0);
    state.SetLabel(info.glRenderer);
}

void BM_ConvertCpu(benchmark::State& state) {
    const int n = int(state.range(0));
    const EnvMap src = source(n);
    const ConvertOptions o = options(n);
    std::int64_t texels = 0;
    for (auto _ : state) {
        EnvMap dst = convert(src, o);
        benchmark::DoNotOptimize(dst.storage().data());
        texels += std::int64_t(dst.texelCount());
    }
    state.counters["Mtexel/s"] = benchmark::Counter(double(texels) * 1e-6, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_ConvertGpu)->Arg(128)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ConvertCpu)->Arg(128)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
