// 3D scenes through the Renderer (the vertex stage, MeshRenderer and the
// integrator kinds): every path a 2D scene has gives the frames it promises
// for a scene of meshes: culled = --full, bands = the whole frame, --fused =
// multi-pass for the integer formats, the T-buffer fused = multi-pass,
// --split passes (two parts) = one process, --samples auto and
// --rolling-shutter run through every path; --integrate exact is refused.
#include "accumcl/error.hpp"
#include "accumcl/renderer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

namespace accumcl {
namespace {

constexpr int kW = 48, kH = 40;

// An orthographic camera over [-24, 24] x [-20, 20] scene units (one unit a
// pixel) looking down -z; a still 6 x 5 grid of quads (two triangles each,
// shared edges) at z = -5 with vertex colours, and a small triangle at
// z = -2 moving 12 px per frame to the right.
Scene mesh_scene(bool camera_moves = false) {
  auto w = std::make_shared<World>();
  w->camera.type = Projection::Orthographic;
  w->camera.xmag = kW / 2.0;
  w->camera.ymag = kH / 2.0;
  w->camera.near = 1;
  w->camera.far = 10;
  if (camera_moves) w->camera.motion.velocity = {0, 3, 0};
  auto grid = std::make_shared<MeshData>();
  const int nx = 6, ny = 5;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      grid->positions.push_back({-15.3f + 5.1f * i, -12.7f + 4.9f * j, -5});
      grid->colors.push_back({i / 6.0f, j / 5.0f, 0.4f, 1});
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      grid->triangles.push_back({a, b, c});
      grid->triangles.push_back({a, c, d});
    }
  MeshObject plane;
  plane.name = "plane";
  Primitive p;
  p.data = grid;
  plane.primitives.push_back(p);
  auto tri = std::make_shared<MeshData>();
  tri->positions = {{-8, 2, -2}, {-1, 5, -2}, {-6, 10, -2}};
  tri->triangles = {{0, 1, 2}};
  MeshObject mover;
  mover.name = "mover";
  Primitive q;
  q.data = tri;
  q.color = {1, 0.2f, 0.1f, 1};
  mover.primitives.push_back(q);
  mover.motion.velocity = {12, 0, 0};
  w->meshes = {plane, mover};
  Scene s;
  s.width = kW;
  s.height = kH;
  s.background = {0.1f, 0.1f, 0.2f};
  s.world = w;
  return s;
}

RenderOptions options(int samples = 8) {
  RenderOptions o;
  o.filter = parse_filter("box");
  o.schedule.samples = samples;
  o.spatial_samples = 2;
  o.accum.color = ColorFormat::Unorm8;
  o.accum.accum = AccumFormat::Snorm16;
  return o;
}

std::size_t differing(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
    n += std::memcmp(&a.pixels[i], &b.pixels[i], sizeof(float)) != 0;
  return n;
}

class MeshRendererPaths : public testing::DeviceTest {
 protected:
  Image render(const RenderOptions& o, bool camera_moves = false, std::int64_t frame = 1) {
    Renderer r(device(), mesh_scene(camera_moves), o);
    return r.render(frame);
  }
};

TEST_F(MeshRendererPaths, CulledBandsFusedAndSplitEqualTheFullMultiPassFrame) {
  // One spatial sample (reach 0: the tiles from mesh_screen_bounds) and two
  // of the default filter (reach past half a pixel: from the triangles).
  for (int spatial : {1, 2})
  for (bool camera_moves : {false, true})
    for (double rolling : {0.0, 0.5}) {
      RenderOptions base = options();
      base.spatial_samples = spatial;
      base.rolling_shutter = rolling;
      RenderOptions full = base;
      full.cull = false;
      const Image want = render(full, camera_moves);
      const std::string what = std::to_string(spatial) + " spatial, " +
                               std::string(camera_moves ? "camera moving" : "camera still") +
                               (rolling != 0 ? ", rolling shutter" : "");
      {
        Renderer culled(device(), mesh_scene(camera_moves), base);
        EXPECT_EQ(differing(culled.render(1), want), 0u) << "culled, " << what;
        // With the camera still and no rolling shutter, the plane's tiles
        // away from the mover are still: drawn once.
        const RenderStats st = culled.integrator().last_stats();
        if (!camera_moves && rolling == 0) EXPECT_LT(st.pixel_passes, std::int64_t{kW} * kH * 8) << what;
        else EXPECT_EQ(st.pixel_passes, std::int64_t{kW} * kH * 8) << what;
      }
      RenderOptions fused = base;
      fused.fused = true;
      EXPECT_EQ(differing(render(fused, camera_moves), want), 0u) << "fused, " << what;
      // Bands of 8 rows (every buffer of a row is 48 x 3 bytes or less x a few).
      for (bool f : {false, true}) {
        RenderOptions bands = base;
        bands.fused = f;
        bands.max_alloc_bytes = 8 * kW * 3 * 2;
        Renderer r(device(), mesh_scene(camera_moves), bands);
        EXPECT_GT(r.bands().size(), 1u);
        EXPECT_EQ(differing(r.render(1), want), 0u) << "bands, fused " << f << ", " << what;
      }
      // --split passes: two parts summed as two ranks would.
      Renderer split(device(), mesh_scene(camera_moves), base);
      split.check_split();
      const Image parts = split.return_parts({split.accumulate_part(1, 0, 2), split.accumulate_part(1, 1, 2)});
      EXPECT_EQ(differing(parts, want), 0u) << "split, " << what;
      // The frame is not the background alone, and the mover moves.
      EXPECT_NE(differing(render(full, camera_moves, 2), want), 0u) << what;
    }
}

TEST_F(MeshRendererPaths, TBufferAndTheFormatsGiveTheirFrames) {
  RenderOptions t = options();
  t.hardware = parse_hardware("tbuffer:8");
  RenderOptions tf = t;
  tf.fused = true;
  RenderOptions tfull = t;
  tfull.cull = false;
  const Image want = render(tfull);
  EXPECT_EQ(differing(render(t), want), 0u);
  EXPECT_EQ(differing(render(tf), want), 0u);
  // (snorm16 with unorm8 is options()'s; fp64 is --samples auto's below.)
  for (const auto& [a, c] : {std::pair{AccumFormat::Fp32, ColorFormat::Fp32},
                             std::pair{AccumFormat::Fp32c, ColorFormat::Unorm8},
                             std::pair{AccumFormat::Fp16, ColorFormat::Unorm8}}) {
      RenderOptions o = options();
      o.accum.accum = a;
      o.accum.color = c;
      RenderOptions f = o;
      f.cull = false;
      const Image full = render(f);
      EXPECT_EQ(differing(render(o), full), 0u) << to_string(a) << " " << to_string(c);
      // The box-filtered frame against the T-buffer's: both the mean of 8
      // passes, within 8-bit rounding and the accumulation format.
      double worst = 0;
      for (std::size_t i = 0; i < full.pixels.size(); ++i)
        worst = std::max(worst, std::abs(double(full.pixels[i]) - double(want.pixels[i])));
      EXPECT_LT(worst, 4.5 / 255) << to_string(a) << " " << to_string(c);
    }
}

TEST_F(MeshRendererPaths, SamplesAutoConvergesToTheManyPassFrame) {
  RenderOptions a = options();
  a.accum.color = ColorFormat::Fp32;
  a.accum.accum = AccumFormat::Fp64;
  a.auto_samples = AutoSamples{1.0 / 256, 256};
  a.schedule.points = PointSet::Sobol;
  const Image got = render(a);
  RenderOptions many = options(256);
  many.accum.color = ColorFormat::Fp32;
  many.accum.accum = AccumFormat::Fp64;
  many.schedule.points = PointSet::Sobol;
  const Image want = render(many);
  double worst = 0;
  for (std::size_t i = 0; i < got.pixels.size(); ++i)
    worst = std::max(worst, std::abs(double(got.pixels[i]) - double(want.pixels[i])));
  EXPECT_LT(worst, 0.1);
}

TEST_F(MeshRendererPaths, ExactIntegrationIsRefusedOnMeshes) {
  RenderOptions o = options();
  o.integrate = Integrate::Exact;
  try {
    Renderer r(device(), mesh_scene(), o);
    FAIL() << "exact integration of a 3D scene was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "exact integration does not reach meshes yet; use --integrate passes");
  }
}

}  // namespace
}  // namespace accumcl
