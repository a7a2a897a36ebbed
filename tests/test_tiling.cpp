// Tiling (accumcl/bands.hpp): a frame whose buffers exceed the per-buffer
// limit (the device's largest allocation, or $ACCUMCL_MAX_ALLOC_BYTES) is
// rendered in bands of rows and assembled, bit for bit the untiled frame: for
// every colour and accumulation format, multi-pass and fused, the T-buffer,
// exact integration (with a rolling shutter), culled and --full, several
// spatial samples and --joint, --split passes; band heights that do not
// divide the frame, down to one row. The planning arithmetic against its
// definition, the culling bounds of a band in frame coordinates, the
// references over a region, and the command's refusals (a malformed
// variable, a limit below one row, a frame larger than the host's memory).
#include "render_options.hpp"
#include "scene_builder.hpp"
#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/reference_renderer.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/tile_bounds.hpp"
#include "accumcl/bands.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

namespace accumcl {
namespace {

using testing::DeviceTest;

// ---- planning ----------------------------------------------------------------

// The most rows r <= height whose buffers fit, counted up one by one.
int most_rows_by_count(int height, const std::vector<std::uint64_t>& row, const BufferLimits& l) {
  int r = 0;
  while (r < height) {
    const std::uint64_t n = std::uint64_t(r) + 1;
    std::uint64_t sum = 0;
    bool fits = true;
    for (std::uint64_t b : row) {
      sum += b * n;
      if (l.per_buffer && b * n > l.per_buffer) fits = false;
    }
    if (l.in_all && sum > l.in_all) fits = false;
    if (l.rows && n > l.rows) fits = false;
    if (!fits) break;
    ++r;
  }
  return r;
}

TEST(BandRows, FitTheLimitsInTheFewestBandsAndKeepTheGrid) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> height(1, 300);
  std::uniform_int_distribution<std::uint64_t> bytes(1, 5000);
  for (int trial = 0; trial < 3000; ++trial) {
    const int h = height(rng);
    std::vector<std::uint64_t> row(1 + rng() % 3);
    for (auto& b : row) b = bytes(rng);
    BufferLimits l;
    l.per_buffer = rng() % 4 ? bytes(rng) * (1 + rng() % 200) : 0;
    l.in_all = rng() % 3 ? bytes(rng) * (1 + rng() % 400) : 0;
    l.rows = rng() % 4 == 0 ? 1 + rng() % 100 : 0;
    const int most = most_rows_by_count(h, row, l);
    for (int align : {1, 16}) {
      const int r = band_rows(h, row, l, align);
      SCOPED_TRACE("trial " + std::to_string(trial) + " align " + std::to_string(align));
      if (most == 0) {
        EXPECT_EQ(r, 0);
        continue;
      }
      ASSERT_GE(r, 1);
      EXPECT_LE(r, most);  // fits
      if (most == h) {
        EXPECT_EQ(r, h);  // one band when the frame fits
      }
      const int bands = (h + r - 1) / r, fewest = (h + most - 1) / most;
      if (align == 1) {
        EXPECT_EQ(bands, fewest);  // as few bands as can be ...
        EXPECT_LE(bands * r - h, bands - 1);  // ... their rows shared out evenly
      } else if (most < h && most >= align) {
        EXPECT_EQ(r % align, 0);  // on the culling grid
      }
    }
  }
}

TEST(RowBands, CoverTheFrameOnceTopToBottom) {
  for (int h : {1, 7, 16, 53, 64})
    for (int rows : {1, 5, 16, 17, 64, 100}) {
      const std::vector<Rect> b = row_bands(61, h, rows);
      int y = 0;
      for (const Rect& r : b) {
        EXPECT_EQ(r.x, 0);
        EXPECT_EQ(r.width, 61);
        EXPECT_EQ(r.y, y);
        EXPECT_EQ(r.height, std::min(rows, h - y));
        y += r.height;
      }
      EXPECT_EQ(y, h);
      EXPECT_EQ(int(b.size()), (h + rows - 1) / rows);
    }
  EXPECT_TRUE(row_bands(4, 4, 0).empty());
}

// Sets or unsets the variable for one scope.
struct ScopedEnv {
  explicit ScopedEnv(const char* value) {
    if (value) ::setenv("ACCUMCL_MAX_ALLOC_BYTES", value, 1);
    else ::unsetenv("ACCUMCL_MAX_ALLOC_BYTES");
  }
  ~ScopedEnv() { ::unsetenv("ACCUMCL_MAX_ALLOC_BYTES"); }
};

TEST(MaxAllocEnvironment, TakesDecimalBytesAndRefusesTheRest) {
  {
    ScopedEnv e(nullptr);
    EXPECT_EQ(max_alloc_from_environment(), 0u);
  }
  {
    ScopedEnv e("");
    EXPECT_EQ(max_alloc_from_environment(), 0u);
  }
  for (const auto& [text, value] : std::vector<std::pair<const char*, std::uint64_t>>{
           {"1", 1}, {"4096", 4096}, {"0004096", 4096}, {"9223372036854775808", std::uint64_t(1) << 63}}) {
    ScopedEnv e(text);
    EXPECT_EQ(max_alloc_from_environment(), value) << text;
  }
  for (const char* bad : {"0", "-5", "+5", "abc", "1e6", "4k", "4 KiB", " 12", "12 ", "0x10", "1.5",
                          "9223372036854775809", "18446744073709551616", "99999999999999999999999"}) {
    ScopedEnv e(bad);
    try {
      max_alloc_from_environment();
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find("ACCUMCL_MAX_ALLOC_BYTES"), std::string::npos) << err.what();
    }
  }
}

// ---- culling bounds and references of a band, in frame coordinates ------------

// Moving, accelerating and turning objects over an angled moving fence, of
// a size that no band height divides.
Scene moving_scene() {
  SceneObject fence = testing::fence(7, 0.4, {1.5, 0}, testing::velocity(1.25, 0));
  fence.angle = 0.05;
  fence.color = {0.7f, 0.6f, 0.5f};
  Motion sm = testing::velocity(9, 2);
  sm.acceleration = {6, -4};
  sm.angular_velocity = 0.05;
  SceneObject star = testing::star({30.3, 26.2}, 11, 7, sm);
  star.color = {1.0f, 0.1f, 0.1f};
  Motion pm;
  pm.angular_velocity = 0.09;
  pm.angular_acceleration = 0.05;
  SceneObject spin = testing::polygon({44, 40}, {{-15, -3}, {12, -6}, {9, 9}}, pm);
  spin.color = {0.2f, 0.9f, 0.3f};
  Image img(9, 7, 4);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) {
      img.at(x, y, 0) = 0.1f * float(x % 7);
      img.at(x, y, 1) = 0.13f * float(y % 5);
      img.at(x, y, 2) = 0.6f;
      img.at(x, y, 3) = (x + y) % 3 ? 1.0f : 0.4f;
    }
  SceneObject sprite = testing::sprite({12.5, 45.5}, img, testing::velocity(-7, 3));
  sprite.angle = 0.02;
  SceneObject wheel = testing::wheel({52, 10}, 8, 5, 2, 2, 3);  // still
  wheel.color = {0.9f, 0.9f, 0.2f};
  return testing::scene(61, 53, {fence, star, spin, sprite, wheel}, {0.05f, 0.1f, 0.2f});
}

// A band on the frame's grid of culling tiles plans each of its tiles as the
// whole frame's plan does (the same objects, intervals and still flags): the
// bounds are computed in frame coordinates, from the band's corner.
TEST(TileBounds, ABandOnTheGridPlansTheFramesTiles) {
  Scene scene = moving_scene();
  scene.objects.erase(scene.objects.begin());  // the fence is in every tile
  scene.objects[0].motion.velocity = {1, 0};   // the star stays in its part of the frame
  std::vector<Pass> passes;
  for (int i = 0; i < 8; ++i) passes.push_back({-0.4 + 0.8 * (i + 0.5) / 8, 1.0 / 8, 0, 0});
  const TileBounds whole = plan_tile_bounds(scene, 2, passes, 1.5);
  ASSERT_FALSE(whole.culls_nothing);
  int differ = 0;
  for (int y0 : {16, 32, 48}) {
    const Rect band{0, y0, scene.width, std::min(16, scene.height - y0)};
    const TileBounds b = plan_tile_bounds(scene, 2, passes, 1.5, band);
    ASSERT_EQ(b.cols, whole.cols);
    ASSERT_EQ(b.rows, 1);
    for (int c = 0; c < b.cols; ++c) {
      const int k = (y0 / kTileSize) * whole.cols + c;
      ASSERT_EQ(b.first[c + 1] - b.first[c], whole.first[k + 1] - whole.first[k]) << y0 << " " << c;
      for (int j = 0; j < b.first[c + 1] - b.first[c]; ++j) {
        const TileEntry& e = b.entries[b.first[c] + j];
        const TileEntry& w = whole.entries[whole.first[k] + j];
        EXPECT_EQ(e.object, w.object);
        EXPECT_EQ(e.lo, w.lo);
        EXPECT_EQ(e.hi, w.hi);
      }
      EXPECT_EQ(b.still[c], whole.still[k]);
      EXPECT_EQ(b.pixels(c), whole.pixels(k));
      // The band's tile c is not the frame's tile c (row 0): a plan made from
      // the band's own corner would list other objects.
      differ += b.first[c + 1] - b.first[c] != whole.first[c + 1] - whole.first[c];
    }
  }
  EXPECT_GT(differ, 0);  // the test can tell frame from band coordinates
}

Image crop_rows(const Image& img, int y, int h) {
  Image out(img.width, h, img.channels);
  std::copy(img.pixels.begin() + std::ptrdiff_t(y) * img.width * img.channels,
            img.pixels.begin() + std::ptrdiff_t(y + h) * img.width * img.channels, out.pixels.begin());
  return out;
}

// The references over a region compute its pixels at their frame
// coordinates: the region of the whole frame's result, value for value.
TEST(Reference, ARegionIsThatPartOfTheFrame) {
  const Scene scene = moving_scene();
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=0.7").get(), 4);
  ScheduleOptions so;
  so.samples = 4;
  so.points = PointSet::Jitter;
  const Schedule s = make_schedule(*parse_filter("triangle"), so, 3);
  AccumConfig c{scene.width, scene.height, 3, ColorFormat::Unorm8, AccumFormat::Snorm16};
  const Image whole = reference_render(scene, s, pattern, 3, c);
  const std::vector<double> ideal = reference_render_ideal(scene, s, pattern, 3, 3);
  const std::vector<double> exact = reference_exact(scene, *parse_filter("triangle"), pattern,
                                                    {3, 0.0, 0.7}, 3);
  for (const Rect& r : {Rect{0, 0, 61, 1}, Rect{0, 17, 61, 5}, Rect{0, 48, 61, 5}}) {
    EXPECT_EQ(reference_render(scene, s, pattern, 3, c, r).pixels, crop_rows(whole, r.y, r.height).pixels);
    const std::vector<double> part = reference_render_ideal(scene, s, pattern, 3, 3, r);
    EXPECT_TRUE(std::equal(part.begin(), part.end(), ideal.begin() + std::ptrdiff_t(r.y) * 61 * 3));
    const std::vector<double> ex =
        reference_exact(scene, *parse_filter("triangle"), pattern, {3, 0.0, 0.7}, 3, nullptr, r);
    EXPECT_TRUE(std::equal(ex.begin(), ex.end(), exact.begin() + std::ptrdiff_t(r.y) * 61 * 3));
  }
  // A 2-D region too: columns 10..29 of rows 20..24.
  const Rect r{10, 20, 20, 5};
  const std::vector<double> part = reference_render_ideal(scene, s, pattern, 3, 3, r);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(part[(std::size_t(y) * r.width + x) * 3 + k],
                  ideal[(std::size_t(r.y + y) * 61 + r.x + x) * 3 + k]);
}

// ---- tiled == untiled on the device ------------------------------------------

RenderOptions options(const char* filter, int n, Weighting w = Weighting::Importance,
                      PointSet p = PointSet::Jitter) {
  return testing::pass_options(filter, n, w, p);
}

// The bytes one row of the largest buffer takes, so that a limit of k rows of
// it gives bands of k rows (or fewer, evenly shared).
std::uint64_t largest_row(const Renderer& r) {
  const AccumConfig& c = r.config();
  const std::uint64_t row = std::uint64_t(c.width) * c.channels;
  const RenderOptions& o = r.options();
  if (o.integrate == Integrate::Exact) return row * 8;
  const std::uint64_t color = row * (c.color == ColorFormat::Unorm8 ? 1 : 4);
  const std::uint64_t other = o.hardware.kind == Hardware::Kind::TBuffer
                                  ? row * std::uint64_t(o.hardware.buffers)
                                  : row * accum_bytes_per_element(c.accum);
  return std::max(color, other);
}

// Renders `frame` untiled and with a limit of each of `rows` rows of the
// largest buffer (bands of 1, 5, 11, 16 and 16 rows of 53 by default: the
// split is even where it can be, on the 16-row culling grid where 16 rows
// fit); every tiled frame must equal the untiled one bit for bit, and its
// pixel-passes the untiled one's where bands keep the culling grid (or
// nothing is culled).
void expect_tiled_equals_untiled(Device& device, const Scene& scene, RenderOptions o,
                                 std::int64_t frame, const std::string& what,
                                 std::vector<int> rows = {1, 5, 12, 16, 22}) {
  Renderer whole(device, scene, o);
  ASSERT_EQ(whole.bands().size(), 1u) << what;
  const Image want = whole.render(frame);
  const RenderStats ws = whole.integrator().last_stats();
  for (int k : rows) {
    o.max_alloc_bytes = largest_row(whole) * std::uint64_t(k);
    Renderer tiled(device, scene, o);
    const std::string w = what + ", bands of " + std::to_string(k) + " rows";
    ASSERT_GT(tiled.bands().size(), 1u) << w;
    EXPECT_LE(tiled.bands().front().height, k) << w;
    const Image got = tiled.render(frame);
    ASSERT_EQ(got.width, want.width) << w;
    ASSERT_EQ(got.height, want.height) << w;
    EXPECT_EQ(got.pixels, want.pixels) << w;
    const RenderStats ts = tiled.integrator().last_stats();
    EXPECT_EQ(ts.passes, ws.passes) << w;
    if (!o.cull || k % kTileSize == 0) {
      EXPECT_EQ(ts.pixel_passes, ws.pixel_passes) << w;
    }
    EXPECT_EQ(ts.max_events, ws.max_events) << w;
    EXPECT_NEAR(ts.mean_events(), ws.mean_events(), 1e-9 * std::max(1.0, ws.mean_events())) << w;
    // A second frame through the same renderer: nothing left from the first.
    EXPECT_EQ(tiled.render(frame + 1).pixels, whole.render(frame + 1).pixels) << w;
  }
}

class Tiling : public DeviceTest {};

TEST_F(Tiling, EqualsUntiledForEveryFormatAndPath) {
  const Scene scene = moving_scene();
  for (bool fused : {false, true})
    for (bool cull : {true, false})
      for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8})
        for (AccumFormat acc : {AccumFormat::Fp32, AccumFormat::Fp64, AccumFormat::Fp32c,
                                AccumFormat::Fp16, AccumFormat::Snorm16}) {
          RenderOptions o = options("catmull-rom", 8, Weighting::Weighted);
          o.accum.color = color;
          o.accum.accum = acc;
          o.fused = fused;
          o.cull = cull;
          expect_tiled_equals_untiled(device(), scene, o, 1,
                                      to_string(color) + "/" + to_string(acc) + (fused ? " fused" : "") +
                                          (cull ? "" : " --full"));
        }
}

TEST_F(Tiling, EqualsUntiledOnTheTBufferWithJointAndSpatialSamples) {
  const Scene scene = moving_scene();
  for (bool fused : {false, true})
    for (bool cull : {true, false}) {
      const std::string how = std::string(fused ? " fused" : "") + (cull ? "" : " --full");
      for (int m : {2, 8}) {
        RenderOptions o = options("gaussian", m, Weighting::Importance, PointSet::Sobol);
        o.hardware = parse_hardware("tbuffer:" + std::to_string(m));
        o.fused = fused;
        o.cull = cull;
        for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8}) {
          o.accum.color = color;
          expect_tiled_equals_untiled(device(), scene, o, 2, "tbuffer:" + std::to_string(m) + how);
        }
      }
      RenderOptions j = options("box", 8, Weighting::Importance, PointSet::Random);
      j.schedule.joint = true;
      j.spatial_samples = 1;
      j.fused = fused;
      j.cull = cull;
      expect_tiled_equals_untiled(device(), scene, j, 1, "joint" + how);
      RenderOptions s = options("triangle", 4, Weighting::Weighted, PointSet::Grid);
      s.spatial_samples = 16;
      s.fused = fused;
      s.cull = cull;
      s.accum.accum = AccumFormat::Snorm16;
      expect_tiled_equals_untiled(device(), scene, s, 0, "16 spatial samples" + how, {3, 16});
    }
}

// A rolling shutter on the pass paths: each band's rows keep their frame
// rows' times (the kernels index the row shifts by frame row).
TEST_F(Tiling, EqualsUntiledWithARollingShutter) {
  const Scene scene = moving_scene();
  for (bool fused : {false, true})
    for (bool cull : {true, false}) {
      const std::string how = std::string(fused ? " fused" : "") + (cull ? "" : " --full");
      RenderOptions o = options("catmull-rom", 8, Weighting::Weighted);
      o.accum.color = ColorFormat::Unorm8;
      o.accum.accum = AccumFormat::Snorm16;
      o.fused = fused;
      o.cull = cull;
      o.rolling_shutter = -1.1;
      expect_tiled_equals_untiled(device(), scene, o, 1, "rolling shutter" + how);
      RenderOptions t = options("gaussian", 4, Weighting::Importance, PointSet::Sobol);
      t.hardware = parse_hardware("tbuffer:4");
      t.fused = fused;
      t.cull = cull;
      t.rolling_shutter = 0.7;
      expect_tiled_equals_untiled(device(), scene, t, 2, "rolling shutter, tbuffer:4" + how);
    }
}

TEST_F(Tiling, EqualsUntiledWithExactIntegration) {
  const Scene scene = moving_scene();
  for (double rolling : {0.0, 0.8}) {
    RenderOptions o = options("triangle", 1);
    o.integrate = Integrate::Exact;
    o.rolling_shutter = rolling;
    o.spatial_samples = 1;  // exact integration is slow on PoCL: about 0.3 s a frame here
    expect_tiled_equals_untiled(device(), scene, o, 3,
                                "exact, rolling shutter " + std::to_string(rolling), {7, 16});
  }
}

// --split passes: the blocks of a frame in bands add up to the untiled frame's
// bits (snorm16 wrap: any split gives render()'s).
TEST_F(Tiling, SplitPassesOfATiledFrame) {
  const Scene scene = moving_scene();
  RenderOptions o = options("catmull-rom", 12, Weighting::Weighted);
  o.accum.accum = AccumFormat::Snorm16;
  o.accum.color = ColorFormat::Unorm8;
  Renderer whole(device(), scene, o);
  const Image want = whole.render(2);
  o.max_alloc_bytes = largest_row(whole) * 9;
  Renderer tiled(device(), scene, o);
  ASSERT_EQ(tiled.bands().size(), 6u);
  std::vector<std::vector<std::uint8_t>> parts;
  for (int p = 0; p < 3; ++p) parts.push_back(tiled.accumulate_part(2, p, 3));
  for (int p = 0; p < 3; ++p) EXPECT_EQ(parts[p], whole.accumulate_part(2, p, 3)) << "part " << p;
  EXPECT_EQ(tiled.return_parts(parts).pixels, want.pixels);
  EXPECT_EQ(tiled.render(2).pixels, want.pixels);  // and a whole frame after the parts
}

// A band of the device render against the C++ reference over the same
// region (the tolerance of test_render.cpp's reference comparison).
TEST_F(Tiling, ABandMatchesTheReferenceOverItsRegion) {
  const Scene scene = moving_scene();
  RenderOptions o = options("gaussian", 6, Weighting::Importance, PointSet::Sobol);
  o.accum.accum = AccumFormat::Fp64;
  Renderer whole(device(), scene, o);
  o.max_alloc_bytes = largest_row(whole) * 20;
  Renderer tiled(device(), scene, o);
  ASSERT_EQ(tiled.bands().size(), 4u);  // 16, 16, 16 and 5 rows
  const Image got = tiled.render(1);
  for (const Rect& b : tiled.bands()) {
    const Image want = reference_render(scene, tiled.schedule(1), tiled.spatial_pattern(), 1, tiled.config(), b);
    const Image part = crop_rows(got, b.y, b.height);
    double mean = 0, most = 0;
    for (std::size_t i = 0; i < want.pixels.size(); ++i) {
      const double e = std::fabs(double(part.pixels[i]) - want.pixels[i]);
      mean += e, most = std::max(most, e);
    }
    EXPECT_LE(mean / double(want.pixels.size()), 2e-5) << "band at row " << b.y;
    EXPECT_LE(most, 0.1) << "band at row " << b.y;
  }
}

// Pass progress counts the passes of every band, in order.
TEST_F(Tiling, PassProgressCountsEveryBand) {
  const Scene scene = testing::scene(8, 20, {testing::star({4, 10}, 5, 3, testing::velocity(2, 0))});
  RenderOptions o = options("box", kPassChunk + 3);
  o.spatial_samples = 1;
  o.cull = false;
  Renderer whole(device(), scene, o);
  o.max_alloc_bytes = largest_row(whole) * 10;
  Renderer tiled(device(), scene, o);
  ASSERT_EQ(tiled.bands().size(), 2u);
  std::vector<std::int64_t> done, total;
  tiled.set_pass_progress([&](std::int64_t d, std::int64_t n) {
    done.push_back(d);
    total.push_back(n);
  });
  EXPECT_EQ(tiled.render(0).pixels, whole.render(0).pixels);
  const std::int64_t n = kPassChunk + 3;
  EXPECT_EQ(done, (std::vector<std::int64_t>{0, kPassChunk, n, n + kPassChunk}));
  EXPECT_EQ(total, std::vector<std::int64_t>(4, 2 * n));
}

TEST_F(Tiling, ALimitBelowOneRowIsRefused) {
  const Scene scene = moving_scene();
  RenderOptions o = options("box", 4);
  Renderer whole(device(), scene, o);
  o.max_alloc_bytes = largest_row(whole) - 1;
  try {
    Renderer r(device(), scene, o);
    ADD_FAILURE() << "a limit below one row was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("even in bands of one row"), std::string::npos) << e.what();
  }
  o.max_alloc_bytes = largest_row(whole);  // exactly one row
  EXPECT_EQ(Renderer(device(), scene, o).bands().size(), std::size_t(scene.height));
}

// ---- the command ---------------------------------------------------------------

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

const char* kCliScene = R"({"width": 45, "height": 37, "frames": [0, 2], "background": [0.1, 0.2, 0.3],
  "objects": [
    {"type": "fence", "period": 6, "duty": 0.5, "color": [0.8, 0.7, 0.6], "motion": {"velocity": [1.5, 0]}},
    {"type": "star", "center": [20, 18], "radius": 9, "spokes": 5, "color": [1, 0.2, 0.1],
     "motion": {"velocity": [5, 1], "acceleration": [3, -2], "angular_velocity": 0.04}}]})";

std::string write_scene(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/s.json";
  std::ofstream(path) << text;
  return path;
}

// ACCUMCL_MAX_ALLOC_BYTES forces tiles: the same frames as untiled, with a note.
TEST_F(Tiling, RenderCommandTilesUnderTheVariable) {
  const std::string dir = testing::temp_dir("tiling_cli");
  const std::string scene = write_scene(dir, kCliScene);
  const std::string common = "render '" + scene + "' --spatial-samples 4 --quiet ";
  for (const std::string& opts : {std::string("--samples 6"), std::string("--samples 6 --fused --accum snorm16 --color unorm8"),
                                  std::string("--integrate exact --filter triangle")}) {
    const auto whole = testing::run_cli(common + opts + " --out '" + dir + "/w.####.exr'");
    ASSERT_EQ(whole.status, 0) << whole.err;
    EXPECT_EQ(whole.err.find("tiles"), std::string::npos) << whole.err;
    // 45 RGB floats (fp32 colour: 540 bytes a row; exact: 1080) : bands of 3 or 1 rows.
    const auto tiled =
        testing::run_cli(common + opts + " --out '" + dir + "/t.####.exr'", "ACCUMCL_MAX_ALLOC_BYTES=1700");
    ASSERT_EQ(tiled.status, 0) << tiled.err;
    EXPECT_NE(tiled.err.find("bands of"), std::string::npos) << tiled.err;
    EXPECT_EQ(count_lines(tiled.err), 1) << tiled.err;
    for (int k = 0; k <= 2; ++k)
      EXPECT_EQ(read_image(frame_path(dir + "/t.####.exr", k)).pixels,
                read_image(frame_path(dir + "/w.####.exr", k)).pixels)
          << opts << " frame " << k;
  }
}

TEST_F(Tiling, RenderCommandRefusesBadLimitsWithOneLine) {
  const std::string dir = testing::temp_dir("tiling_cli_bad");
  const std::string scene = write_scene(dir, kCliScene);
  for (const std::string v : {"abc", "-1", "0", "1e9", "4k", "0x100", "99999999999999999999"}) {
    const auto r = testing::run_cli("render '" + scene + "' --out '" + dir + "/x.####.png'",
                                    "ACCUMCL_MAX_ALLOC_BYTES='" + v + "'");
    EXPECT_EQ(r.status, 2) << v << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << v << ": " << r.err;
    EXPECT_NE(r.err.find("ACCUMCL_MAX_ALLOC_BYTES"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(v), std::string::npos) << r.err;  // repeats the value
  }
  // Below one row: 45 RGB floats take 540 bytes.
  const auto r = testing::run_cli("render '" + scene + "' --out '" + dir + "/x.####.png'",
                                  "ACCUMCL_MAX_ALLOC_BYTES=539");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("even in bands of one row"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "s.json") << "left " << e.path();
}

// A frame whose image does not fit the host's memory is refused (tiles make
// the device's buffers smaller, not the frame): under `ulimit -d` 512 MiB a
// 16384 x 8192 grey frame needs 640 MiB as floats and bytes, with 256 MiB
// kept for the process. Under 1 GiB the same frame fits, but its device
// buffers on a CPU device do not beside it: it is rendered in tiles.
TEST_F(Tiling, AFrameBeyondTheHostsMemoryIsRefused) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "an AddressSanitizer build cannot start under ulimit -d: ASan's shadow memory, a reservation of "
                  "terabytes of address space, counts against the data limit (ReserveShadowMemoryRange fails)";
#endif
  const std::string dir = testing::temp_dir("tiling_host");
  const std::string scene = dir + "/big.json";
  std::ofstream(scene) << R"({"width": 16384, "height": 8192, "objects": []})";
  const auto r = testing::run_cli("render '" + scene + "' --out '" + dir + "/big.exr'", "ulimit -d 524288;");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("too large for this machine"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "big.json") << "left " << e.path();
}

}  // namespace
}  // namespace accumcl
