// The triangle rasterizer's own cost (docs/performance.md, "The triangle
// rasterizer"): a 1024 x 768 frame, 16 passes, one spatial sample, unorm8
// colour and snorm16 accumulation, fused, over a synthetic sphere of about
// 100 000 smooth-shaded triangles (a 224 x 224 latitude-longitude grid of
// radius 300 px, both hemispheres drawn, so every covered pixel depth-tests
// two layers), its triangles made by hand in window coordinates, as the
// vertex stage would hand them over (its cost is not in these figures):
//
// - spinning: the sphere turns 0.01 turns per frame, so every pass has its
//   own 100k triangles (made before timing, on both sides);
// - still: the sphere still, a small triangle moving in front of it; culled
//   (still tiles drawn once) and --full.
//
// Counters: ms per pass (the frame's best wall time / 16, host stages
// included), the host's share in set_passes (setup) and binning, triangles
// and samples per second, bytes per triangle on the device (its record and
// its bin entries).
//
// Beside them, in the same run (so under the same machine load), Mesa's
// llvmpipe through OSMesa draws the same triangles (glOrtho in window
// coordinates, GL_LESS depth, smooth colours) and glAccum-s the 16 passes
// (GL_ACCUM 1/16 each, GL_RETURN 1) into an RGBA8 frame with a 16-bit
// accumulation buffer: BM_Llvmpipe_Spinning redraws the spinning sphere,
// BM_Llvmpipe_Still the still one with the moving triangle (llvmpipe redraws
// everything every pass either way).
#include "accumcl/accum_buffer.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/mesh_renderer.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <cmath>
#include <memory>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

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
  // The spinning sphere of each pass, made before timing (as llvmpipe's).
  static const auto spun = [] {
    std::map<double, std::vector<ScreenTriangle>> m;
    for (const Pass& p : passes()) m[p.t] = sphere(0.01 * p.t);
    return m;
  }();
  auto source = [spinning](int mesh, const PassView& v, std::vector<ScreenTriangle>& out, PipelineStats& st) {
    if (mesh == 0) {
      if (spinning) {
        const auto& s = spun.at(v.time);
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

#if ACCUMCL_HAVE_OSMESA
void draw_gl(const std::vector<ScreenTriangle>& tris) {
  glBegin(GL_TRIANGLES);
  for (const ScreenTriangle& t : tris)
    for (const ScreenVertex& v : t.v) {
      glColor4f(v.color[0], v.color[1], v.color[2], v.color[3]);
      // Window coordinates; glOrtho's z maps -z_eye, depth = (z + 1) / 2.
      glVertex3d(v.x / 256.0, kH - v.y / 256.0, 1.0 - 2.0 * v.z);
    }
  glEnd();
}

void llvmpipe(benchmark::State& state, bool spinning) {
  std::vector<unsigned char> frame(static_cast<std::size_t>(kW) * kH * 4);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 16, nullptr);
  if (!ctx || !OSMesaMakeCurrent(ctx, frame.data(), GL_UNSIGNED_BYTE, kW, kH)) {
    state.SkipWithError("no OSMesa context with depth and a 16-bit accumulation buffer");
    return;
  }
  glViewport(0, 0, kW, kH);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, kW, 0, kH, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glShadeModel(GL_SMOOTH);
  glDisable(GL_DITHER);
  // The passes' triangles made before timing (the vertex stage is not timed
  // on either side).
  std::vector<std::vector<ScreenTriangle>> per_pass;
  for (const Pass& p : passes()) {
    per_pass.push_back(sphere(spinning ? 0.01 * p.t : 0));
    if (!spinning) {
      const double ox = 300 + 200 * p.t;
      ScreenTriangle t;
      t.v[0].x = static_cast<std::int32_t>(ox * 256), t.v[0].y = 300 * 256;
      t.v[1].x = static_cast<std::int32_t>((ox + 40) * 256), t.v[1].y = 320 * 256;
      t.v[2].x = static_cast<std::int32_t>((ox + 10) * 256), t.v[2].y = 350 * 256;
      for (auto& q : t.v) q.z = 0.1f, q.color = {1, 1, 0, 1};
      per_pass.back().push_back(t);
    }
  }
  double best = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    glClearAccum(0, 0, 0, 0);
    glClear(GL_ACCUM_BUFFER_BIT);
    for (const auto& tris : per_pass) {
      glClearColor(0, 0, 0, 1);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      draw_gl(tris);
      glAccum(GL_ACCUM, 1.0f / kPasses);
    }
    glAccum(GL_RETURN, 1.0f);
    glFinish();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
    state.SetIterationTime(s);
  }
  state.counters["ms_per_pass"] = 1e3 * best / kPasses;
  OSMesaDestroyContext(ctx);
}
void BM_Llvmpipe_Spinning(benchmark::State& s) { llvmpipe(s, true); }
void BM_Llvmpipe_Still(benchmark::State& s) { llvmpipe(s, false); }
BENCHMARK(BM_Llvmpipe_Spinning)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Llvmpipe_Still)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
#endif

void BM_Spinning(benchmark::State& s) { run(s, true, true); }
void BM_StillCulled(benchmark::State& s) { run(s, false, true); }
void BM_StillFull(benchmark::State& s) { run(s, false, false); }
BENCHMARK(BM_Spinning)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StillCulled)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StillFull)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
