// Render throughput: samples per second (pixels x passes / s) at 1024x512,
// N = 64 passes, for the fence and the star, with 1 and 16 spatial samples
// per pixel, on three paths measured in the same run:
//   raster_only  every pass rasterized per pixel, summed in a register (the floor)
//   fused        the same plus the accumulation-format arithmetic (--fused)
//   multipass    per pass: rasterize into the colour buffer, ACCUM; then RETURN
// Each path renders one frame, enqueued and finished (wall time); counters
// give each path's best time, its pixel-passes per second (Mpp/s) and the
// ratios to rasterize-only. docs/performance.md.
#include "scene_builder.hpp"
#include "accumcl/renderer.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <tuple>
#include <memory>

namespace {

using namespace accumcl;

constexpr int kWidth = 1024;
constexpr int kHeight = 512;
constexpr int kPasses = 64;

Device& device() {
  static Device d = Device::open();
  return d;
}

Scene make_scene(bool star) {
  return testing::scene(kWidth, kHeight,
                        {star ? testing::star({kWidth / 2.0, kHeight / 2.0}, kHeight / 2.0 - 8, 36, testing::velocity(12, 0))
                              : testing::fence(16, 0.5, {}, testing::velocity(48, 0))});
}

enum class Path { RasterOnly, Fused, MultiPass };

Renderer& renderer(bool star, int spatial, bool fused) {
  static std::map<std::tuple<bool, int, bool>, std::unique_ptr<Renderer>> cache;
  auto& r = cache[{star, spatial, fused}];
  if (!r) {
    RenderOptions o;
    o.filter = parse_filter("box:width=0.5");
    o.schedule.samples = kPasses;
    o.spatial_samples = spatial;
    o.fused = fused;
    r = std::make_unique<Renderer>(device(), make_scene(star), o);
  }
  return *r;
}

// The floor: the rasterize-only kernel of raster.cl over every pass, summed in
// a register and written once, with the renderer's scene, pattern and passes.
void enqueue_raster_only(const Renderer& r) {
  static std::map<const Renderer*, std::pair<cl::Kernel, cl::Buffer>> kernels;
  auto& [kernel, out] = kernels[&r];
  const Rasterizer& ras = *r.rasterizer();
  if (!kernel()) {
    kernel = cl::Kernel(device().program(Rasterizer::kernel_files(), ras.build_options()),
                        "raster_only");
    out = cl::Buffer(device().context(), CL_MEM_READ_WRITE,
                     sizeof(float) * kWidth * kHeight * ras.channels());
  }
  kernel.setArg(ras.set_scene_args(kernel, ras.num_passes()), out);
  device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(kWidth, kHeight));
}

double seconds_of(bool star, int spatial, Path path) {
  Renderer& r = renderer(star, spatial, path == Path::Fused);
  const auto t0 = std::chrono::steady_clock::now();
  if (path == Path::RasterOnly)
    enqueue_raster_only(r);
  else
    r.enqueue(0);
  r.finish();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One benchmark per (scene, spatial samples). Each iteration times the three
// paths back to back, so that on a shared, noisy machine they see the same
// load; the counters are the minimum over iterations of each path (the
// benchmark's own time is the sum of the three).
void run(benchmark::State& state, bool star, int spatial) {
  // The multi-pass renderer enqueues first, so that the raster-only kernel
  // finds the frame's passes in its rasterizer.
  const Path paths[3] = {Path::RasterOnly, Path::Fused, Path::MultiPass};
  seconds_of(star, spatial, Path::MultiPass);
  for (Path p : paths) seconds_of(star, spatial, p);  // warm-up: compilation per work size
  double best[3] = {1e30, 1e30, 1e30};
  for (auto _ : state)
    for (int i = 0; i < 3; ++i) best[i] = std::min(best[i], seconds_of(star, spatial, paths[i]));
  const double pixel_passes = double(kWidth) * kHeight * kPasses;
  const char* names[3] = {"raster_only", "fused", "multipass"};
  for (int i = 0; i < 3; ++i) {
    state.counters[std::string(names[i]) + "_ms"] = best[i] * 1e3;
    state.counters[std::string(names[i]) + "_Mpp/s"] = pixel_passes / best[i] * 1e-6;
  }
  state.counters["fused/raster"] = best[1] / best[0];
  state.counters["multi/raster"] = best[2] / best[0];
}

const bool registered = [] {
  for (int spatial : {1, 16})
    for (bool star : {false, true}) {
      const std::string n =
          std::string(star ? "star" : "fence") + "/S" + std::to_string(spatial);
      auto* b = benchmark::RegisterBenchmark(n.c_str(), [=](benchmark::State& s) {
        run(s, star, spatial);
      });
      b->UseRealTime()->Unit(benchmark::kSecond)->Iterations(spatial == 1 ? 7 : 3);
    }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
