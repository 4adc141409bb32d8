// Bake speed: Embree rays per second and raster frames (six faces) per second on the
// bundled room scene with a point light (docs/baking.md quotes the numbers).
#include <envmap/bake.h>
#include <envmap/scene.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

envmap::Scene roomScene() {
    envmap::Scene s = envmap::loadScene(
        (std::filesystem::path(__FILE__).parent_path().parent_path() / "data/scenes/room/room.obj").string());
    envmap::SceneLight l;
    l.type = envmap::LightType::Point;
    l.position = {0.3f, 2.5f, 0.2f};
    l.color = envmap::Vec3f(4.0f);
    s.lights.push_back(l);
    return s;
}

void bakeBench(benchmark::State& state, envmap::BakeMethod method, bool shadows) {
    if (!envmap::bakeAvailable(method)) {
        state.SkipWithError("this baker is not available here");
        return;
    }
    const envmap::Scene scene = roomScene();
    envmap::BakeOptions o;
    o.method = method;
    o.size = int(state.range(0));
    o.spp = int(state.range(1));
    o.position = {0.0, 1.5, 0.0};
    o.shadows = shadows;
    double rays = 0, seconds = 0, frames = 0;
    for (auto _ : state) {
        envmap::BakeReport r;
        envmap::EnvMap m = envmap::bake(scene, o, &r);
        benchmark::DoNotOptimize(m.storage().data());
        rays += double(r.primaryRays + r.shadowRays);
        seconds += r.renderSeconds;
        frames += 1;
    }
    if (method == envmap::BakeMethod::Embree) state.counters["Mrays/s"] = seconds > 0 ? rays / seconds * 1e-6 : 0;
    else state.counters["frames/s"] = seconds > 0 ? frames / seconds : 0;
}

void BM_BakeEmbree(benchmark::State& s) { bakeBench(s, envmap::BakeMethod::Embree, false); }
void BM_BakeEmbreeShadows(benchmark::State& s) { bakeBench(s, envmap::BakeMethod::Embree, true); }
void BM_BakeRaster(benchmark::State& s) { bakeBench(s, envmap::BakeMethod::Raster, false); }

}  // namespace

BENCHMARK(BM_BakeEmbree)->Args({128, 1})->Args({128, 4})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BakeEmbreeShadows)->Args({128, 4})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BakeRaster)->Args({128, 1})->Args({128, 4})->Unit(benchmark::kMillisecond)->UseRealTime();
