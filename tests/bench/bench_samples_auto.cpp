// --samples auto against a fixed N (docs/performance.md, "--samples auto"):
// the fence, the star and the wheel of examples/ at half size (so that a run
// stays within minutes on two cores) and a scene of uneven motion ("mixed"),
// one frame each, box shutter, S spatial
// samples per pixel. The reference is --integrate exact with the same
// spatial pattern. Before timing, the auto frame's error is measured (the
// largest and the 99th-percentile per-pixel error over channels), then
// fixed N = 16, 24, 32, 48, ... (render's defaults: weighted grid, fp32,
// culled multi-pass) until the N whose error is no larger, once by the largest
// error (N_max) and once by the 99th percentile (N_p99). Each iteration then
// times auto, fixed N_p99 (multi-pass and --fused) and fixed N_max back to
// back (the order rotates),
// so they see the same machine load; the counters are the best times, the
// errors, the passes per tile and the two N.
//
//   ACCUMCL_BENCH_SPATIAL (default 4), ACCUMCL_BENCH_TOL (default 1/512)
#include "scene_builder.hpp"
#include "accumcl/renderer.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

using namespace accumcl;

Device& device() {
  static Device d = Device::open();
  return d;
}

const int kSpatial = [] {
  const char* v = std::getenv("ACCUMCL_BENCH_SPATIAL");
  return v && *v ? std::atoi(v) : 4;
}();
const double kTol = [] {
  const char* v = std::getenv("ACCUMCL_BENCH_TOL");
  return v && *v ? std::atof(v) : kDefaultTolerance;
}();

struct Case {
  Scene scene;
  std::int64_t frame = 0;
};

// examples/picket_fence.json at frame 3 (48 px/frame), 256 x 32;
// examples/star.json (36 spokes, 12 px/frame), radius 60 in 128 x 128;
// examples/wagon_wheel.json (8 spokes, 0.1125 turns/frame), radius 56 in 128 x 128;
// "mixed": uneven motion, where a tile's own N pays: in 256 x 128, a star
// moving 24 px/frame, one moving 2 px/frame and a still polygon (off the
// pixel grid: an edge through sample points is decided differently by the
// fp32 raster test and the exact integrator's double one).
// "photo": what a tile's own choice is for, in 256 x 128: a still
// photograph filling the frame (an image of smooth gradients and fine
// detail, the plate of a composite), a star moving 2 px/frame over its top
// right and a fast fence of eight slats (polygons, 40 px/frame) over its
// bottom.
Scene photo_scene() {
  Image photo(256, 128, 3);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) {
      const double fine = 0.5 + 0.5 * std::sin(0.9 * x) * std::cos(0.7 * y);
      photo.at(x, y, 0) = float(0.2 + 0.6 * x / 255.0);
      photo.at(x, y, 1) = float(0.3 + 0.4 * fine);
      photo.at(x, y, 2) = float(0.8 - 0.6 * y / 127.0);
    }
  std::vector<SceneObject> objects{testing::sprite({128, 64}, photo),
                                   testing::star({212, 32}, 18, 24, testing::velocity(2, 0))};
  for (int k = 0; k < 8; ++k) {
    SceneObject slat = testing::polygon({16.0 + 32 * k, 112}, {{-6, -12}, {6, -12}, {6, 12}, {-6, 12}},
                                        testing::velocity(40, 0));
    slat.color = {0.9f, 0.9f, 0.9f};
    objects.push_back(slat);
  }
  return testing::scene(256, 128, objects, {0.1f, 0.1f, 0.1f});
}

Case make_case(const std::string& name) {
  if (name == "photo") return {photo_scene(), 0};
  if (name == "mixed")
    return {testing::scene(256, 128,
                           {testing::star({64, 64}, 40, 24, testing::velocity(2, 0)),
                            testing::star({190, 64}, 24, 24, testing::velocity(24, 0)),
                            testing::polygon({128.3, 20.2}, {{-20, -10}, {20, -8}, {0, 12}})},
                           {0.1f, 0.1f, 0.1f}),
            0};
  if (name == "fence") {
    Motion m;
    m.acceleration = {16, 0};
    SceneObject f = testing::fence(16, 0.5, {0, 0}, m);
    f.color = {0.9f, 0.9f, 0.9f};
    return {testing::scene(256, 32, {f}, {0.1f, 0.1f, 0.1f}), 3};
  }
  if (name == "star") return {testing::scene(128, 128, {testing::star({64, 64}, 60, 36, testing::velocity(12, 0))}), 0};
  Motion m;
  m.angular_velocity = 0.1125;
  SceneObject w = testing::wheel({64, 64}, 56, 8, 5, 6, 8, m);
  w.color = {0.9f, 0.8f, 0.6f};
  return {testing::scene(128, 128, {w}, {0.05f, 0.05f, 0.05f}), 5};
}

RenderOptions base() {
  RenderOptions o;
  o.filter = parse_filter("box");
  o.spatial_samples = kSpatial;
  return o;
}

struct Error {
  double max = 0, p99 = 0;
};

Error error_of(const Image& a, const Image& b) {
  std::vector<double> d(static_cast<std::size_t>(a.width) * a.height, 0.0);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    double& e = d[i / static_cast<std::size_t>(a.channels)];
    e = std::max(e, double(std::fabs(a.pixels[i] - b.pixels[i])));
  }
  std::sort(d.begin(), d.end());
  return {d.back(), d[static_cast<std::size_t>(0.99 * double(d.size() - 1))]};
}

double seconds_of(Renderer& r, std::int64_t frame) {
  const auto t0 = std::chrono::steady_clock::now();
  r.enqueue(frame);
  r.finish();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(benchmark::State& state, const std::string& name) {
  const Case c = make_case(name);
  RenderOptions ex = base();
  ex.integrate = Integrate::Exact;
  const Image exact = Renderer(device(), c.scene, ex).render(c.frame);

  RenderOptions eo = base();
  eo.integrate = Integrate::Exact;
  Renderer exact_renderer(device(), c.scene, eo);

  RenderOptions ao = base();
  ao.schedule.points = PointSet::Sobol;
  ao.schedule.weighting = Weighting::Importance;
  ao.accum.accum = AccumFormat::Fp64;
  ao.auto_samples = AutoSamples{kTol, kDefaultMaxSamples};
  Renderer adaptive(device(), c.scene, ao);
  const Error ea = error_of(adaptive.render(c.frame), exact);
  const TilePassStats tiles = adaptive.integrator().last_stats().tiles;

  // The smallest fixed N at least as good, by each measure, in steps of
  // about sqrt(2): 16, 24, 32, 48, ..., 3072, 4096.
  std::int64_t n_max = 0, n_p99 = 0;
  Error e_max, e_p99;
  for (std::int64_t step = 0, n = 16; n <= 4096 && (n_max == 0 || n_p99 == 0);
       ++step, n = (step % 2 ? 24 : 16) << (step / 2)) {
    RenderOptions fo = base();
    fo.schedule.samples = n;
    const Error e = error_of(Renderer(device(), c.scene, fo).render(c.frame), exact);
    if (n_p99 == 0 && e.p99 <= ea.p99) n_p99 = n, e_p99 = e;
    if (n_max == 0 && e.max <= ea.max) n_max = n, e_max = e;
  }
  auto fixed = [&](std::int64_t n, bool fused) {
    RenderOptions fo = base();
    fo.schedule.samples = n ? n : 4096;
    fo.fused = fused;
    return std::make_unique<Renderer>(device(), c.scene, fo);
  };
  auto by_p99 = fixed(n_p99, false), by_max = fixed(n_max, false), by_p99_fused = fixed(n_p99, true);
  by_p99->render(c.frame);
  by_max->render(c.frame);
  by_p99_fused->render(c.frame);
  exact_renderer.render(c.frame);
  double t_auto = 1e30, t_p99 = 1e30, t_max = 1e30, t_p99_fused = 1e30, t_exact = 1e30;
  int turn = 0;
  for (auto _ : state) {
    for (int k = 0; k < 5; ++k) {
      switch ((turn + k) % 5) {
        case 0: t_auto = std::min(t_auto, seconds_of(adaptive, c.frame)); break;
        case 1: t_p99 = std::min(t_p99, seconds_of(*by_p99, c.frame)); break;
        case 2: t_p99_fused = std::min(t_p99_fused, seconds_of(*by_p99_fused, c.frame)); break;
        case 3: t_exact = std::min(t_exact, seconds_of(exact_renderer, c.frame)); break;
        default: t_max = std::min(t_max, seconds_of(*by_max, c.frame)); break;
      }
    }
    ++turn;
  }
  // The best single choice: exact integration, or the fused fixed N of the
  // same 99th-percentile error where one up to 4096 reaches it.
  const double t_best = n_p99 ? std::min(t_exact, t_p99_fused) : t_exact;
  state.counters["exact_ms"] = t_exact * 1e3;
  state.counters["auto_tiles_exact"] = double(tiles.exact_tiles);
  state.counters["auto_tiles_passes"] = double(tiles.pass_tiles);
  state.counters["auto_tiles_still"] = double(tiles.still_tiles);
  state.counters["speedup_best"] = t_best / t_auto;
  state.counters["auto_ms"] = t_auto * 1e3;
  state.counters["auto_err_max"] = ea.max;
  state.counters["auto_err_p99"] = ea.p99;
  state.counters["auto_passes_mean"] = tiles.mean;
  state.counters["auto_passes_max"] = double(tiles.max);
  state.counters["N_p99"] = double(n_p99);  // 0: not reached by 4096 (timed at 4096)
  state.counters["N_p99_ms"] = t_p99 * 1e3;
  state.counters["N_p99_err_p99"] = e_p99.p99;
  state.counters["N_p99_fused_ms"] = t_p99_fused * 1e3;
  state.counters["N_max"] = double(n_max);
  state.counters["N_max_ms"] = t_max * 1e3;
  state.counters["N_max_err_max"] = e_max.max;
  state.counters["speedup_p99"] = t_p99 / t_auto;
  state.counters["speedup_max"] = t_max / t_auto;
}

const bool registered = [] {
  for (const char* scene : {"fence", "star", "wheel", "mixed", "photo"}) {
    auto* b = benchmark::RegisterBenchmark(scene, [=](benchmark::State& s) { run(s, scene); });
    b->UseRealTime()->Unit(benchmark::kSecond)->Iterations(2);
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
