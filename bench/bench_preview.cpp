// Preview frame time, GPU and CPU, for the same scene: a 512 x 512 frame of a mirror (or
// glossy) sphere, torus or teapot in front of a 256 cube / 1024 lat-long. Preparation
// (chain, geometry, uploads, compiles) is outside the timed loop; each iteration is one frame,
// to completion (GPU: draw and read-back). Counter: ms per frame.
#include <envmap/features.h>
#include <envmap/gpu.h>
#include <envmap/preview.h>

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace envmap;

EnvMap environment(Format f) {
    EnvMap m(f, f == Format::Cube ? 256 : 1024, 3);
    const int w = m.faceWidth(), h = m.faceHeight();
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec3d d = faceToDirection(f, face, (x + 0.5) / w, (y + 0.5) / h);
                float* p = m.face(face).at(x, y);
                p[0] = float(1.0 + 0.5 * d.x);
                p[1] = float(1.0 + 0.3 * d.y * d.y);
                p[2] = float(1.0 + 0.5 * std::sin(8 * d.z));
            }
    return m;
}

// range(0): device (0 cpu, 1 gpu), range(1): object, range(2): material, range(3): format
void BM_PreviewFrame(benchmark::State& state) {
    const PreviewDevice device = state.range(0) ? PreviewDevice::Gpu : PreviewDevice::Cpu;
    if (device == PreviewDevice::Gpu && !gpuAvailable()) {
        state.SkipWithError(("no GPU context: " + gpuInfo().reason).c_str());
        return;
    }
    PreviewOptions o;
    o.object = PreviewObject(state.range(1));
    o.material = PreviewMaterial(state.range(2));
    if (device == PreviewDevice::Cpu && o.object == PreviewObject::Teapot && !buildFeatures().embree) {
        state.SkipWithError("the CPU teapot needs Embree");
        return;
    }
    const EnvMap env = environment(Format(state.range(3)));
    PreviewRenderer r(env, o, device);
    double total = 0;
    int frames = 0;
    for (auto _ : state) {
        double s = 0;
        Image img = r.render(previewFrame(frames, 60, true), &s);
        benchmark::DoNotOptimize(img.data());
        total += s;
        ++frames;
    }
    state.counters["ms_per_frame"] = 1e3 * total / frames;
    state.counters["prepare_ms"] = 1e3 * r.info().prepareSeconds;
    state.SetLabel(std::string(toString(device)) + " " + std::string(toString(o.object)) + " " +
                   std::string(toString(o.material)) + " " + std::string(toString(Format(state.range(3)))));
}

}  // namespace

BENCHMARK(BM_PreviewFrame)
    ->ArgNames({"gpu", "object", "material", "format"})
    ->Args({0, 0, 0, 0})->Args({1, 0, 0, 0})
    ->Args({0, 0, 0, 1})->Args({1, 0, 0, 1})
    ->Args({0, 1, 0, 0})->Args({1, 1, 0, 0})
    ->Args({0, 2, 0, 0})->Args({1, 2, 0, 0})
    ->Args({0, 0, 2, 0})->Args({1, 0, 2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
