// MeshRenderer behind the pass integrators: every path a 2D scene has gives
// the same frame for triangles, bit for bit: fused and multi-pass, culled and
// --full (a still mesh's tiles drawn once), bands and the whole frame, the
// T-buffer fused and multi-pass; a still mesh's triangles made once.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/mesh_renderer.hpp"
#include "accumcl/tbuffer.hpp"
#include "device_fixture.hpp"
#include "mesh_testing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace accumcl {
namespace {

using testing::fixed_vertex;

constexpr std::int32_t P = 256;
constexpr int W = 70, H = 45;

// Mesh 0: a still plane of 2 x 2 px quads over x < 44 px, smooth colours, at
// depth 0.6; mesh 1: a small triangle moving right 24 px per frame, in front
// (depth 0.3) over [8, 24] in y, at x = 30 px at time 3. A pass's jitter shifts every vertex by (dx,
// dy) px, as the vertex stage's shifted window does.
std::vector<std::vector<ScreenTriangle>> scene_at(const PassView& v) {
  auto fx = [&](double x) { return static_cast<std::int32_t>(std::lround((x + v.dx) * P)); };
  auto fy = [&](double y) { return static_cast<std::int32_t>(std::lround((y + v.dy) * P)); };
  std::vector<std::vector<ScreenTriangle>> m(2);
  auto col = [](double x, double y) {
    return std::array<float, 4>{static_cast<float>(x / 44), static_cast<float>(y / 45), 0.5f, 1};
  };
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 22; ++i) {
      const double x0 = 2.0 * i + 0.3, y0 = 2.0 * j - 1.7, x1 = x0 + 2, y1 = y0 + 2;
      ScreenTriangle a, b;
      a.v = {fixed_vertex(fx(x0), fy(y0), 0.6f, col(x0, y0)), fixed_vertex(fx(x1), fy(y0), 0.6f, col(x1, y0)),
             fixed_vertex(fx(x1), fy(y1), 0.6f, col(x1, y1))};
      b.v = {fixed_vertex(fx(x0), fy(y0), 0.6f, col(x0, y0)), fixed_vertex(fx(x1), fy(y1), 0.6f, col(x1, y1)),
             fixed_vertex(fx(x0), fy(y1), 0.6f, col(x0, y1))};
      m[0].push_back(a);
      m[0].push_back(b);
    }
  const double ox = 30 + 24 * (v.time - 3);
  ScreenTriangle s;
  s.v = {fixed_vertex(fx(ox), fy(8), 0.3f, {1, 0, 0, 1}), fixed_vertex(fx(ox + 9), fy(14), 0.3f, {1, 1, 0, 1}),
         fixed_vertex(fx(ox + 1), fy(24), 0.3f, {0, 0, 1, 1})};
  m[1].push_back(s);
  return m;
}

std::vector<Pass> passes(bool jitter) {
  std::vector<Pass> p;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 8; ++i) {
    Pass q;
    q.t = (i + 0.5) / 8 - 0.5;
    q.weight = 1.0 / 8;
    if (jitter) {
      q.dx = u(rng);
      q.dy = u(rng);
    }
    p.push_back(q);
  }
  return p;
}

struct Path {
  bool fused = false, cull = false;
  int band = 0;  // rows per band; 0: the whole frame
  int tbuffer = 0;  // M; 0: the accumulation buffer
};

class MeshRenderPaths : public testing::DeviceTest {
 protected:
  Scene scene = testing::mesh_test_scene(W, H, {0.05f, 0.1f, 0.15f});

  double rolling = 0;  // --rolling-shutter's D

  std::unique_ptr<MeshRenderer> renderer(const AccumConfig& c) {
    return testing::mesh_renderer(device(), scene, c, 2, {false, true}, scene_at, {}, rolling);
  }

  Image render(AccumConfig c, const Path& path, bool jitter, std::int64_t frame = 3) {
    const std::vector<Pass> ps = passes(jitter);
    auto schedule = [ps](std::int64_t) { return Schedule{ps, {}}; };
    const int rows = path.band ? path.band : H;
    c.width = W;
    c.height = rows;
    Image out(W, H, c.channels);
    std::unique_ptr<Integrator> integ;
    if (path.tbuffer)
      integ = std::make_unique<PassIntegrator>(renderer(c), std::make_unique<TBuffer>(device(), c, path.tbuffer),
                                               schedule, path.fused, path.cull);
    else
      integ = std::make_unique<PassIntegrator>(renderer(c), std::make_unique<AccumBuffer>(device(), c), schedule,
                                               path.fused, path.cull);
    for (int y0 = 0; y0 < H; y0 += rows) {
      const Rect band{0, y0, W, std::min(rows, H - y0)};
      integ->set_region(band);
      integ->enqueue(frame);
      const Image img = integ->download();
      for (int y = 0; y < band.height; ++y)
        for (int x = 0; x < W; ++x)
          for (int k = 0; k < c.channels; ++k) out.at(x, y0 + y, k) = img.at(x, y, k);
    }
    return out;
  }
};

std::size_t differing(const Image& a, const Image& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    n += std::memcmp(&a.pixels[i], &b.pixels[i], sizeof(float)) != 0;
  return n;
}

AccumConfig config(ColorFormat color, AccumFormat accum) {
  AccumConfig c;
  c.channels = 3;
  c.color = color;
  c.accum = accum;
  return c;
}

TEST_F(MeshRenderPaths, EveryAccumPathGivesTheFullMultiPassFrame) {
  for (bool jitter : {false, true})
    for (const auto& [color, accum] : {std::pair{ColorFormat::Unorm8, AccumFormat::Snorm16},
                                       std::pair{ColorFormat::Fp32, AccumFormat::Fp32},
                                       std::pair{ColorFormat::Unorm8, AccumFormat::Fp16}}) {
      const AccumConfig c = config(color, accum);
      const Image want = render(c, Path{false, false, 0, 0}, jitter);
      for (const Path& p : {Path{true, false, 0, 0}, Path{true, true, 0, 0}, Path{false, true, 0, 0},
                            Path{false, true, 16, 0}, Path{true, true, 16, 0}, Path{false, false, 16, 0}})
        EXPECT_EQ(differing(render(c, p, jitter), want), 0u)
            << "fused " << p.fused << " cull " << p.cull << " band " << p.band << " jitter " << jitter
            << " " << to_string(accum);
      // The moving triangle shows: the frame is not the still plane alone.
      EXPECT_NE(differing(render(c, Path{}, jitter, 3), render(c, Path{}, jitter, 4)), 0u);
    }
}

TEST_F(MeshRenderPaths, TBufferFusedCulledAndBandsGiveTheMultiPassFrame) {
  for (bool jitter : {false, true}) {
    const AccumConfig c = config(ColorFormat::Unorm8, AccumFormat::Fp32);
    const Image want = render(c, Path{false, false, 0, 8}, jitter);
    for (const Path& p : {Path{true, false, 0, 8}, Path{true, true, 0, 8}, Path{false, true, 0, 8},
                          Path{true, true, 16, 8}})
      EXPECT_EQ(differing(render(c, p, jitter), want), 0u)
          << "fused " << p.fused << " cull " << p.cull << " band " << p.band << " jitter " << jitter;
  }
}

// Culling finds still tiles (the plane's, away from the moving triangle)
// only when every pass has one offset, and the still mesh's triangles are
// made once then.
TEST_F(MeshRenderPaths, StillMeshIsSharedAndItsTilesAreStill) {
  AccumConfig c = config(ColorFormat::Unorm8, AccumFormat::Snorm16);
  c.width = W;
  c.height = H;
  auto r = renderer(c);
  const std::size_t plane = scene_at(PassView{})[0].size();
  for (bool jitter : {false, true}) {
    const std::vector<Pass> ps = passes(jitter);
    r->set_passes(3, ps);
    EXPECT_EQ(r->triangles_stored(), static_cast<std::int64_t>(jitter ? 8 * (plane + 1) : plane + 8));
    EXPECT_EQ(r->pipeline_stats().submitted, static_cast<std::int64_t>(8 * (plane + 1)));
    const TileBounds b = r->tile_bounds(3, ps);
    ASSERT_EQ(b.tiles(), 5 * 3);
    // Tile column 4 (x 64..69) holds no mesh: still always. Column 0 is
    // the plane's alone (the triangle stays right of x = 8 px).
    for (int row = 0; row < 3; ++row) {
      EXPECT_EQ(b.still[static_cast<std::size_t>(row * 5 + 4)], 1);
      EXPECT_EQ(b.still[static_cast<std::size_t>(row * 5)], jitter ? 0 : 1);
    }
    // Row 0, column 1 (x 16..31, y 0..15) meets the moving triangle.
    EXPECT_EQ(b.still[1], 0);
  }
}

// A rolling shutter: frame row y sees the pass at t + D((y + 1/2)/H - 1/2):
// each row equals the reference's row of the scene at that time.
TEST_F(MeshRenderPaths, RollingShutterRowsSeeTheirOwnTime) {
  rolling = 0.75;
  AccumConfig c = config(ColorFormat::Fp32, AccumFormat::Fp32);
  c.width = W;
  c.height = H;
  c.channels = 4;
  auto r = renderer(c);
  const Pass pass{0.125, 1.0, 0, 0, 0, 0};
  r->set_passes(3, std::span<const Pass>(&pass, 1));
  AccumBuffer buffer(device(), c);
  r->rasterize(0, buffer.color_buffer());
  const Image got = buffer.download_color();
  std::size_t moved_rows = 0;
  for (int y = 0; y < H; ++y) {
    const double t = 3 + pass.t + rolling * ((y + 0.5) / H - 0.5);
    auto m = scene_at(PassView{t, 0, 0, 0, 0});
    std::vector<ScreenTriangle> all = m[0];
    all.insert(all.end(), m[1].begin(), m[1].end());
    const auto want = mesh_reference_pass(all, {}, {{0, 0, 1}}, scene.background, Rect{0, y, W, 1});
    for (int x = 0; x < W; ++x)
      for (int k = 0; k < 4; ++k)
        ASSERT_EQ(got.at(x, y, k), want[static_cast<std::size_t>(x)][static_cast<std::size_t>(k)])
            << x << "," << y << "," << k;
    // Without the shutter the row would differ where the triangle crosses it.
    auto still = scene_at(PassView{3 + pass.t, 0, 0, 0, 0});
    std::vector<ScreenTriangle> global = still[0];
    global.insert(global.end(), still[1].begin(), still[1].end());
    const auto flat = mesh_reference_pass(global, {}, {{0, 0, 1}}, scene.background, Rect{0, y, W, 1});
    bool differs = false;
    for (int x = 0; x < W; ++x) differs = differs || flat[static_cast<std::size_t>(x)] != want[static_cast<std::size_t>(x)];
    moved_rows += differs;
  }
  EXPECT_GT(moved_rows, 5u);
  // And through every path, bit for bit.
  const AccumConfig u = config(ColorFormat::Unorm8, AccumFormat::Snorm16);
  const Image full = render(u, Path{false, false, 0, 0}, false);
  for (const Path& p : {Path{true, false, 0, 0}, Path{true, true, 0, 0}, Path{false, true, 0, 0},
                        Path{false, true, 16, 0}, Path{true, true, 16, 0}})
    EXPECT_EQ(differing(render(u, p, false), full), 0u)
        << "fused " << p.fused << " cull " << p.cull << " band " << p.band;
}

// The triangle counts reach the integrator's stats: every pass's, a zero-area
// triangle among them counted as skipped.
TEST_F(MeshRenderPaths, TriangleCountsReachTheStats) {
  AccumConfig c = config(ColorFormat::Unorm8, AccumFormat::Snorm16);
  c.width = W;
  c.height = H;
  auto at = [](const PassView& v) {
    auto m = scene_at(v);
    ScreenTriangle line;
    line.v = {fixed_vertex(0, 0), fixed_vertex(P, P), fixed_vertex(2 * P, 2 * P)};
    m[1].push_back(line);
    return m;
  };
  const std::vector<Pass> ps = passes(false);
  PassIntegrator integ(testing::mesh_renderer(device(), scene, c, 2, {false, true}, at),
                       std::make_unique<AccumBuffer>(device(), c), [ps](std::int64_t) { return Schedule{ps, {}}; },
                       true, true);
  integ.enqueue(3);
  const RenderStats st = integ.last_stats();
  const std::int64_t plane = static_cast<std::int64_t>(scene_at(PassView{})[0].size());
  EXPECT_EQ(st.triangles, 8 * (plane + 1));
  EXPECT_EQ(st.degenerate_triangles, 8);
}

}  // namespace
}  // namespace accumcl
