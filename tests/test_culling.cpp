// Tile culling and still tiles (accumcl/tile_bounds.hpp): the swept boxes and
// the per-tile time bounds are conservative (against the double-precision
// coverage of each object type), and the culled render equals the full one
// (--full) bit for bit on scenes mixing still, moving, overlapping,
// accelerating and rotating objects, for both paths, every accumulation
// format, weighting and point set, the T-buffer and --joint.
#include "render_options.hpp"
#include "scene_builder.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/tile_bounds.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <variant>

namespace accumcl {
namespace {

using testing::DeviceTest;

Image checker(int w, int h) {
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      img.at(x, y, 0) = 0.1f * float(x % 7);
      img.at(x, y, 1) = 0.13f * float(y % 5);
      img.at(x, y, 2) = 0.6f;
      img.at(x, y, 3) = (x + y) % 3 ? 1.0f : 0.4f;
    }
  return img;
}

// A random object of a bounded type, with a random motion of every kind.
SceneObject random_object(std::mt19937_64& rng, int width, int height) {
  std::uniform_real_distribution<double> u(0, 1);
  const Vec2 c{u(rng) * width, u(rng) * height};
  SceneObject o;
  switch (rng() % 4) {
    case 0: o = testing::star(c, 3 + 20 * u(rng), 1 + int(rng() % 12)); break;
    case 1: o = testing::wheel(c, 4 + 20 * u(rng), 1 + int(rng() % 8), 2, 2, 2); break;
    case 2: {
      std::vector<Vec2> pts;
      for (int i = 0; i < 3 + int(rng() % 4); ++i)
        pts.push_back({(u(rng) - 0.3) * 30, (u(rng) - 0.6) * 25});  // off-centre
      o = testing::polygon(c, pts);
      break;
    }
    default: o = testing::sprite(c, checker(2 + int(rng() % 30), 2 + int(rng() % 20))); break;
  }
  o.angle = u(rng);
  // Each kind of motion on its own half of the time, so that still ones occur too.
  if (u(rng) < 0.7) o.motion.velocity = {(u(rng) - 0.5) * 40, (u(rng) - 0.5) * 20};
  if (u(rng) < 0.5) o.motion.acceleration = {(u(rng) - 0.5) * 60, (u(rng) - 0.5) * 60};
  if (u(rng) < 0.4) o.motion.angular_velocity = (u(rng) - 0.5) * 0.6;
  if (u(rng) < 0.3) o.motion.angular_acceleration = (u(rng) - 0.5) * 0.8;
  return o;
}

Coverage cover_at(const SceneObject& o, double x, double y, double t) {
  const ObjectPose p = o.pose_at(t);
  return std::visit([&](const auto& s) { return s.cover(x - p.position.x, y - p.position.y, p.angle); },
                    o.shape);
}

// Every point an object covers at a time in [t0, t1] lies in its swept box.
TEST(TileBounds, SweptBoxHoldsTheObjectAtEveryTime) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int covered = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const SceneObject o = random_object(rng, 64, 48);
    const double t0 = 5 + (u(rng) - 0.5) * 2, t1 = t0 + u(rng) * 1.5;
    const Box b = swept_bounds(o, t0, t1);
    ASSERT_FALSE(b.unbounded);
    for (int i = 0; i < 40; ++i) {
      const double t = t0 + (t1 - t0) * u(rng);
      const Vec2 p = o.position_at(t);
      for (int j = 0; j < 60; ++j) {
        const double x = p.x + (u(rng) - 0.5) * 80, y = p.y + (u(rng) - 0.5) * 80;
        if (!cover_at(o, x, y, t).covers) continue;
        ++covered;
        ASSERT_TRUE(x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1)
            << "trial " << trial << " t " << t << " (" << x << ", " << y << ")";
      }
    }
  }
  EXPECT_GT(covered, 10000);  // the test saw the objects
  EXPECT_TRUE(swept_bounds(testing::fence(8, 0.5), 0, 1).unbounded);
}

// The property of the issue: over random objects, motions and schedules, no
// pass at which an object covers a sample of a tile outside the tile's
// interval for it (or where the tile does not list it at all). With a
// rolling shutter of readout time D, row y's samples are taken at the pass's
// time plus D((y + 1/2)/H - 1/2), and the interval is still one of pass times.
void expect_no_pass_outside_its_interval(double D, std::uint64_t seed) {
  SCOPED_TRACE("rolling shutter D = " + std::to_string(D));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const int w = 72, h = 40;
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=0.7").get(), 4);
  double reach = 0;
  for (const SpatialSample& s : pattern) reach = std::max({reach, std::fabs(s.dx), std::fabs(s.dy)});
  std::int64_t checked = 0, inside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<SceneObject> objects;
    for (int i = 0; i < 3; ++i) objects.push_back(random_object(rng, w, h));
    const Scene scene = testing::scene(w, h, objects);
    std::vector<Pass> passes;
    const bool joint = trial % 4 == 3;
    for (int i = 0; i < 6; ++i)
      passes.push_back({(u(rng) - 0.5) * 1.6, 1.0 / 6, joint ? (u(rng) - 0.5) * 3 : 0,
                        joint ? (u(rng) - 0.5) * 3 : 0});
    const std::int64_t frame = trial % 3;
    const TileBounds b = plan_tile_bounds(scene, frame, passes, reach, {0, 0, w, h}, D);
    ASSERT_EQ(b.cols, 5);
    ASSERT_EQ(b.rows, 3);
    for (int k = 0; k < b.tiles(); ++k) {
      const int x0 = (k % b.cols) * b.tile_size, y0 = (k / b.cols) * b.tile_size;
      for (std::size_t i = 0; i < objects.size(); ++i) {
        // The object's interval in tile k, if listed.
        double lo = 1, hi = 0;
        for (int j = b.first[k]; j < b.first[k + 1]; ++j)
          if (b.entries[j].object == int(i)) lo = b.entries[j].lo, hi = b.entries[j].hi;
        for (const Pass& p : passes) {
          const bool listed = p.t >= lo && p.t <= hi;
          for (int y = y0; y < std::min(y0 + b.tile_size, h); ++y)
            for (int x = x0; x < std::min(x0 + b.tile_size, w); ++x)
              for (const SpatialSample& s : pattern) {
                const double t = double(frame) + p.t + D * ((y + 0.5) / h - 0.5);
                const bool c =
                    cover_at(objects[i], x + 0.5 + p.dx + s.dx, y + 0.5 + p.dy + s.dy, t).covers;
                ++checked;
                inside += c;
                ASSERT_FALSE(c && !listed) << "trial " << trial << " tile " << k << " object " << i
                                           << " t " << p.t << " pixel " << x << "," << y;
              }
        }
      }
    }
  }
  EXPECT_GT(inside, 10000) << "of " << checked;  // objects did cover samples
}

TEST(TileBounds, NoPassCoversATileOutsideItsInterval) { expect_no_pass_outside_its_interval(0, 5); }

TEST(TileBounds, NoPassCoversATileOutsideItsIntervalWithARollingShutter) {
  expect_no_pass_outside_its_interval(1.3, 6);
  expect_no_pass_outside_its_interval(-0.6, 7);
}

// Entries are in painter's order, still tiles have no moving object, and the
// tiles split into the still and the active lists.
TEST(TileBounds, StillAndActiveTiles) {
  const Scene scene = testing::scene(
      128, 64,
      {testing::fence(8, 0.5), testing::star({20, 20}, 8, 6, testing::velocity(16, 0)),
       testing::polygon({100, 40}, {{-5, -5}, {5, -5}, {0, 5}})});
  std::vector<Pass> passes;
  for (int i = 0; i < 8; ++i) passes.push_back({-0.25 + 0.5 * (i + 0.5) / 8, 1.0 / 8, 0, 0});
  const TileBounds b = plan_tile_bounds(scene, 0, passes, 1.5);
  EXPECT_FALSE(b.culls_nothing);
  EXPECT_EQ(b.still_tiles.size() + b.active_tiles.size(), std::size_t(b.tiles()));
  for (int k = 0; k < b.tiles(); ++k) {
    bool moving = false;
    int last = -1;
    for (int j = b.first[k]; j < b.first[k + 1]; ++j) {
      EXPECT_GT(b.entries[j].object, last);
      last = b.entries[j].object;
      moving = moving || last == 1;
    }
    EXPECT_EQ(b.entries[b.first[k]].object, 0);  // the fence everywhere
    EXPECT_EQ(b.still[k], moving ? 0 : 1) << "tile " << k;
  }
  // The star moves 8 px about x = 20 in a 16 px row band: a few tiles.
  EXPECT_LE(b.active_tiles.size(), 9u);
  EXPECT_GE(b.active_tiles.size(), 2u);
  // A moving fence reaches every tile at every pass: nothing to cull.
  const Scene fence = testing::scene(64, 32, {testing::fence(8, 0.5, {}, testing::velocity(3, 0))});
  EXPECT_TRUE(plan_tile_bounds(fence, 0, passes, 1.5).culls_nothing);
}

// ---- culled == full -----------------------------------------------------------

// A still fence under a moving sprite that crosses tile boundaries during the
// shutter, an accelerating star moving under a still polygon, a polygon
// turning about an off-centre point (its swept box covers many tiles), a
// still wheel over everything, and plain background.
Scene mixed_still_scene() {
  SceneObject fence = testing::fence(7, 0.4, {1.5, 0});
  fence.angle = 0.05;
  fence.color = {0.7f, 0.6f, 0.5f};
  Motion sm = testing::velocity(9, 2);
  sm.acceleration = {6, -4};
  SceneObject star = testing::star({40.3, 30.2}, 9, 7, sm);
  star.color = {1.0f, 0.1f, 0.1f};
  SceneObject cover = testing::polygon({44, 30}, {{-4, -6}, {6, -5}, {5, 7}, {-5, 4}});
  cover.color = {0.1f, 0.3f, 1.0f};
  Motion pm;
  pm.angular_velocity = 0.09;
  pm.angular_acceleration = 0.05;
  SceneObject spin = testing::polygon({96, 50}, {{-20, -3}, {14, -6}, {10, 9}}, pm);
  spin.color = {0.2f, 0.9f, 0.3f};
  SceneObject sprite = testing::sprite({15.5, 47.5}, checker(9, 7), testing::velocity(11, 0));
  sprite.angle = 0.02;
  SceneObject wheel = testing::wheel({118, 14}, 10, 5, 2, 2, 3);
  wheel.color = {0.9f, 0.9f, 0.2f};
  return testing::scene(144, 72, {fence, star, cover, spin, sprite, wheel}, {0.05f, 0.1f, 0.2f});
}

// Nothing moves: one rasterization per frame.
Scene still_scene() {
  Scene s = mixed_still_scene();
  for (SceneObject& o : s.objects) o.motion = {};
  return s;
}

RenderOptions options(const char* filter, int n, Weighting w = Weighting::Importance,
                      PointSet p = PointSet::Jitter) {
  return testing::pass_options(filter, n, w, p);
}

// Renders `frame` culled and full; they must be equal bit for bit (the culled
// kernels run the same operations on the same values: docs/render.md). Returns
// the culled render's pixel-passes.
std::int64_t expect_culled_equals_full(Device& device, const Scene& scene, RenderOptions o,
                                       std::int64_t frame, const std::string& what) {
  o.cull = false;
  Renderer full(device, scene, o);
  const Image want = full.render(frame);
  o.cull = true;
  Renderer culled(device, scene, o);
  const Image got = culled.render(frame);
  EXPECT_EQ(got.pixels, want.pixels) << what;
  EXPECT_EQ(full.integrator().last_stats().pixel_passes,
            std::int64_t(scene.width) * scene.height * full.last_passes());
  return culled.integrator().last_stats().pixel_passes;
}

class Culling : public DeviceTest {};

TEST_F(Culling, EqualsFullForEveryFormatAndPath) {
  const Scene scene = mixed_still_scene();
  const std::int64_t all = std::int64_t(scene.width) * scene.height * 8;
  for (bool fused : {false, true})
    for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8})
      for (AccumFormat acc : {AccumFormat::Fp32, AccumFormat::Fp64, AccumFormat::Fp32c,
                              AccumFormat::Fp16, AccumFormat::Snorm16}) {
        RenderOptions o = options("catmull-rom", 8, Weighting::Weighted, PointSet::Jitter);
        o.accum.color = color;
        o.accum.accum = acc;
        o.fused = fused;
        const std::string what = to_string(color) + "/" + to_string(acc) + (fused ? " fused" : "");
        const std::int64_t drawn = expect_culled_equals_full(device(), scene, o, 1, what);
        // Catmull-Rom spans 4 frames: the moving objects sweep a quarter of it.
        EXPECT_LT(drawn, all * 4 / 5) << what;
      }
}

TEST_F(Culling, EqualsFullForEveryWeightingAndPointSet) {
  const Scene scene = mixed_still_scene();
  for (bool fused : {false, true})
    for (Weighting w : {Weighting::Weighted, Weighting::Importance})
      for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
        for (const char* f : {"box:width=1", "gaussian"}) {
          RenderOptions o = options(f, 8, w, p);
          o.fused = fused;
          o.accum.color = ColorFormat::Unorm8;
          o.accum.accum = AccumFormat::Snorm16;
          expect_culled_equals_full(device(), scene, o, 2,
                                    std::string(f) + " " + to_string(w) + " " + to_string(p) +
                                        (fused ? " fused" : ""));
        }
}

TEST_F(Culling, EqualsFullOnTheTBufferAndWithJoint) {
  const Scene scene = mixed_still_scene();
  for (bool fused : {false, true}) {
    for (int m : {2, 8}) {
      RenderOptions o = options("gaussian", m, Weighting::Importance, PointSet::Sobol);
      o.hardware = parse_hardware("tbuffer:" + std::to_string(m));
      o.fused = fused;
      for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8}) {
        o.accum.color = color;
        expect_culled_equals_full(device(), scene, o, 1, "tbuffer:" + std::to_string(m));
      }
    }
    // --joint: every pass has its own offset, so only empty tiles are still.
    RenderOptions j = options("box", 8, Weighting::Importance, PointSet::Random);
    j.schedule.joint = true;
    j.spatial_samples = 1;
    j.fused = fused;
    expect_culled_equals_full(device(), scene, j, 1, fused ? "joint fused" : "joint");
  }
}

// A rolling shutter: each row drawn at its own time on every path, the
// bounds swept over the rows' times; still tiles stay still.
TEST_F(Culling, EqualsFullWithARollingShutter) {
  const Scene scene = mixed_still_scene();
  const std::int64_t all = std::int64_t(scene.width) * scene.height * 8;
  for (double D : {0.9, -2.0})
    for (bool fused : {false, true}) {
      const std::string what = "D = " + std::to_string(D) + (fused ? " fused" : "");
      RenderOptions o = options("box:width=0.5", 8, Weighting::Weighted, PointSet::Jitter);
      o.rolling_shutter = D;
      o.fused = fused;
      o.accum.color = ColorFormat::Unorm8;
      o.accum.accum = AccumFormat::Snorm16;
      EXPECT_LT(expect_culled_equals_full(device(), scene, o, 1, what), all * 4 / 5) << what;
      RenderOptions t = options("gaussian", 4, Weighting::Importance, PointSet::Sobol);
      t.hardware = parse_hardware("tbuffer:4");
      t.rolling_shutter = D;
      t.fused = fused;
      expect_culled_equals_full(device(), scene, t, 1, "tbuffer:4 " + what);
    }
}

TEST_F(Culling, AStillSceneCostsOneRasterization) {
  const Scene scene = still_scene();
  for (bool fused : {false, true}) {
    RenderOptions o = options("gaussian", 16, Weighting::Weighted, PointSet::Sobol);
    o.fused = fused;
    o.accum.accum = AccumFormat::Snorm16;
    EXPECT_EQ(expect_culled_equals_full(device(), scene, o, 0, "still"),
              std::int64_t(scene.width) * scene.height);
  }
}

// `accumcl render` culls by default and --full does not; same frames, and the
// summary says how much was rasterized.
TEST_F(Culling, RenderCommandCullsUnlessFull) {
  const std::string dir = testing::temp_dir("culling_cli");
  const std::string scene = dir + "/s.json";
  std::ofstream(scene) << R"({"width": 96, "height": 48, "frames": [0, 1], "objects": [
      {"type": "fence", "period": 8, "color": [0.5, 0.5, 0.5]},
      {"type": "star", "center": [20, 24], "radius": 8, "spokes": 6,
       "motion": {"velocity": [4, 0]}}]})";
  const std::string common = "render '" + scene + "' --samples 8 --spatial-samples 4 --out '" + dir;
  const auto culled = testing::run_cli(common + "/c.####.exr'");
  ASSERT_EQ(culled.status, 0) << culled.err;
  const auto full = testing::run_cli(common + "/f.####.exr' --full");
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_NE(full.out.find("(100% of all)"), std::string::npos) << full.out;
  EXPECT_EQ(culled.out.find("(100% of all)"), std::string::npos) << culled.out;
  EXPECT_NE(culled.out.find("rasterized"), std::string::npos) << culled.out;
  for (int k = 0; k <= 1; ++k)
    EXPECT_EQ(read_image(frame_path(dir + "/c.####.exr", k)).pixels,
              read_image(frame_path(dir + "/f.####.exr", k)).pixels);
}

}  // namespace
}  // namespace accumcl
