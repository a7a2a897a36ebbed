// The triangle rasterizer's own cost (docs/performance.md, "The triangle
// rasterizer"): a 1024 x 768 frame, 16 passes, one spatial sample, unorm8
// colour and snorm16 accumulation, fused, over a synthetic sphere of about
// 100 000 smooth-shaded triangles (a 224 x 224 latitude-longitude grid of
// radius 300 px, both hemispheres drawn, so every covered pixel depth-tests
// two layers), its triangles made by hand in window coordinates, as the
// vertex stage would hand them over (its cost is not in these figures):
//
// - spinning: the sphere turns 0.01 turns per frame, so every pass has its
//   own 100k triangles;
// - still: the sphere still, a small triangle moving in front of it; culled
//   (still tiles drawn once) and --full.
//
// Counters: ms per pass (the frame's wall time / 16, host stages included),
// the host's share in set_passes (setup) and binning, triangles and samples
// per second, bytes per triangle on the device (its record and its bin
// entries).
#include "accumcl/accum_buffer.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/mesh_renderer.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>

namespace {

using namespace accumcl;

Device& device() {
  static Device d = Device::open();
  return d;
}

constexpr int kW = 1024, kH = 768, kPasses = 16, kGrid = 224;

std::vector<ScreenTriangle> sphere(double turn) {
  std::vector<ScreenTriangle> out;
  out.reserve(2 * kGrid * kGrid);
  const double pi = 3.14159265358979323846;
  auto vertex = [&](int i, int j) {
    const double th = pi * j / kGrid, ph = 2 * pi * i / kGrid + 2 * pi * turn;
    const double x = std::sin(th) * std::cos(ph), y = std::cos(th), z = std::sin(th) * std::sin(ph);
    ScreenVertex v;
    v.x = static_cast<std::int32_t>(std::lround((512 + 300 * x) * 256));
    v.y = static_cast<std::int32_t>(std::lround((384 - 300 * y) * 256));
    v.z = static_cast<float>(0.5 - 0.25 * z);
    v.inv_w = static_cast<float>(1.0 / (4 - z));
    const float l = static_cast<float>(std::max(0.0, 0.3 * x + 0.5 * y - 0.8 * z));
    v.color = {0.1f + 0.8f * l, 0.05f + 0.5f * l, 0.05f, 1};
    return v;
  };
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      ScreenTriangle a, b;
      a.v = {vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)};
      b.v = {vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)};
      out.push_back(a);
      out.push_back(b);
    }
  return out;
}

std::vector<Pass> passes() {
  std::vector<Pass> p;
  for (int i = 0; i < kPasses; ++i) p.push_back({(i + 0.5) / kPasses - 0.5, 1.0 / kPasses, 0, 0, 0, 0});
  return p;
}

Scene scene() {
  Scene s;
  s.width = kW;
  s.height = kH;
  return s;
}

void run(benchmark::State& state, bool spinning, bool cull) {
  static const Scene sc = scene();
  AccumConfig c;
  c.width = kW;
  c.height = kH;
  c.channels = 3;
  c.color = ColorFormat::Unorm8;
  c.accum = AccumFormat::Snorm16;
  MeshSceneInfo info;
  info.meshes = 2;
  info.moving = {spinning, true};
  static const std::vector<ScreenTriangle> still = sphere(0);
  auto source = [spinning](int mesh, const PassView& v, std::vector<ScreenTriangle>& out, PipelineStats& st) {
    if (mesh == 0) {
      if (spinning) {
        const auto s = sphere(0.01 * v.time);
        out.insert(out.end(), s.begin(), s.end());
      } else {
        out.insert(out.end(), still.begin(), still.end());
      }
    } else {
      const double ox = 300 + 200 * (v.time - 0.0);
      ScreenTriangle t;
      t.v[0].x = static_cast<std::int32_t>(ox * 256), t.v[0].y = 300 * 256;
      t.v[1].x = static_cast<std::int32_t>((ox + 40) * 256), t.v[1].y = 320 * 256;
      t.v[2].x = static_cast<std::int32_t>((ox + 10) * 256), t.v[2].y = 350 * 256;
      for (auto& q : t.v) q.z = 0.1f, q.color = {1, 1, 0, 1};
      out.push_back(t);
    }
    st.drawn += static_cast<std::int64_t>(out.size());
  };
  auto r = std::make_unique<MeshRenderer>(device(), sc, c, info, source);
  MeshRenderer* mr = r.get();
  const std::vector<Pass> ps = passes();
  PassIntegrator integ(std::move(r), std::make_unique<AccumBuffer>(device(), c),
                       [ps](std::int64_t) { return Schedule{ps, {}}; }, true, cull);
  integ.enqueue(0);
  (void)integ.download();  // warm: the program built
  double best = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    integ.enqueue(0);
    (void)integ.download();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
    state.SetIterationTime(s);
  }
  const double tris = 2.0 * kGrid * kGrid * kPasses;
  state.counters["ms_per_pass"] = 1e3 * best / kPasses;
  state.counters["host_setup_ms"] = 1e3 * mr->vertex_seconds();
  state.counters["host_bin_ms"] = 1e3 * mr->bin_seconds();
  state.counters["tris_per_s"] = tris / best;
  state.counters["samples_per_s"] = double(kW) * kH * kPasses / best;
  state.counters["device_bytes_per_tri"] =
      (176.0 * double(mr->triangles_stored()) + 4.0 * double(mr->bin_entries())) / tris;
}

void BM_Spinning(benchmark::State& s) { run(s, true, true); }
void BM_StillCulled(benchmark::State& s) { run(s, false, true); }
void BM_StillFull(benchmark::State& s) { run(s, false, false); }
BENCHMARK(BM_Spinning)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StillCulled)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StillFull)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
