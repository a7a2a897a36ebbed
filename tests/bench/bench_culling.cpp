// Culling against the full render (docs/performance.md, "Culling"): the
// example scenes examples/sprite_1080p.json (a 64 x 64 sprite over a still
// 1920 x 1080 image), examples/fence_objects_1080p.json (a few objects over a
// still fence) and examples/fence_1080p.json (a moving fence across the whole
// frame), one frame each of N passes (box shutter, weighted grid), S spatial
// samples per pixel, fp32 buffers, on the multi-pass path (render's default)
// and --fused. Each of 4 iterations renders the frame culled (the default)
// and with --full back to back (in alternating order), so both see the same machine load; the counters
// are each one's best time, its frames per second, the samples it rasterized
// per frame, and the speed-up full / culled. Before timing, the two frames
// are compared: they must be equal bit for bit.
//
//   ACCUMCL_BENCH_PASSES (default 32), ACCUMCL_BENCH_SPATIAL (default 4)
#include "accumcl/renderer.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

namespace {

using namespace accumcl;

Device& device() {
  static Device d = Device::open();
  return d;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

const int kPasses = env_int("ACCUMCL_BENCH_PASSES", 32);
const int kSpatial = env_int("ACCUMCL_BENCH_SPATIAL", 4);

Renderer& renderer(const std::string& scene, bool fused, bool cull) {
  static std::map<std::tuple<std::string, bool, bool>, std::unique_ptr<Renderer>> cache;
  auto& r = cache[{scene, fused, cull}];
  if (!r) {
    RenderOptions o;
    o.filter = parse_filter("box");
    o.schedule.samples = kPasses;
    o.spatial_samples = kSpatial;
    o.fused = fused;
    o.cull = cull;
    r = std::make_unique<Renderer>(
        device(), load_scene(std::string(ACCUMCL_SOURCE_DIR) + "/examples/" + scene + ".json"), o);
  }
  return *r;
}

double seconds_of(Renderer& r) {
  const auto t0 = std::chrono::steady_clock::now();
  r.enqueue(0);
  r.finish();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(benchmark::State& state, const std::string& scene, bool fused) {
  Renderer& culled = renderer(scene, fused, true);
  Renderer& full = renderer(scene, fused, false);
  // Also the warm-up (kernel builds, work-group sizes): the same frame?
  if (culled.render(0).pixels != full.render(0).pixels) {
    state.SkipWithError("the culled frame differs from the full one");
    return;
  }
  double best_culled = 1e30, best_full = 1e30;
  // Which one goes first alternates, so that neither always follows the other.
  bool culled_first = true;
  for (auto _ : state) {
    if (culled_first) best_culled = std::min(best_culled, seconds_of(culled));
    best_full = std::min(best_full, seconds_of(full));
    if (!culled_first) best_culled = std::min(best_culled, seconds_of(culled));
    culled_first = !culled_first;
  }
  const double spp = double(culled.spatial_pattern().size());
  state.counters["culled_ms"] = best_culled * 1e3;
  state.counters["full_ms"] = best_full * 1e3;
  state.counters["culled_fps"] = 1.0 / best_culled;
  state.counters["full_fps"] = 1.0 / best_full;
  state.counters["culled_samples"] = double(culled.integrator().last_stats().pixel_passes) * spp;
  state.counters["full_samples"] = double(full.integrator().last_stats().pixel_passes) * spp;
  state.counters["speedup"] = best_full / best_culled;
}

const bool registered = [] {
  for (bool fused : {false, true})
    for (const char* scene : {"sprite_1080p", "fence_objects_1080p", "fence_1080p"}) {
      const std::string n = std::string(scene) + (fused ? "/fused" : "/multipass");
      auto* b = benchmark::RegisterBenchmark(n.c_str(), [=](benchmark::State& s) {
        run(s, scene, fused);
      });
      b->UseRealTime()->Unit(benchmark::kSecond)->Iterations(4);
    }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
