// --samples auto[:TOL] (accumcl/adaptive.hpp): the tolerance's parser, the
// refinement levels, one pass per still tile, a tile's estimate equal to the
// fixed-N render of its passes, the result within TOL of exact integration
// on the fence and the star, passes that follow the motion, the cap, and the
// combinations refused; the command's options, message and --verbose image.
#include "scene_builder.hpp"
#include "accumcl/adaptive.hpp"
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/tile_bounds.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace accumcl {
namespace {

using testing::DeviceTest;
using testing::run_cli;
using testing::temp_dir;

TEST(AutoSamples, ParsesTheToleranceAndRefusesBadOnes) {
  EXPECT_TRUE(is_auto_samples("auto"));
  EXPECT_TRUE(is_auto_samples("auto:0.01"));
  EXPECT_FALSE(is_auto_samples("16"));
  EXPECT_EQ(parse_auto_samples("auto").tolerance, 1.0 / 512);
  EXPECT_EQ(parse_auto_samples("auto").max_samples, 4096);
  EXPECT_EQ(parse_auto_samples("auto:0.01").tolerance, 0.01);
  EXPECT_EQ(parse_auto_samples("auto:1/256").tolerance, 1.0 / 256);
  EXPECT_EQ(parse_auto_samples("auto:1").tolerance, 1.0);
  EXPECT_EQ(parse_auto_samples("auto:1e-3").tolerance, 1e-3);
  for (const char* bad : {"auto:0", "auto:-0.01", "auto:nan", "auto:inf", "auto:1.5", "auto:2", "auto:abc",
                          "auto:", "auto:0.1x", "auto: 0.1", "autox", "auto:1/0", "auto:0/4", "auto:1/-2"})
    EXPECT_THROW(parse_auto_samples(bad), InputError) << bad;
  EXPECT_NO_THROW(check_max_samples(2));
  EXPECT_NO_THROW(check_max_samples(kMaxAutoSamples));
  EXPECT_THROW(check_max_samples(1), InputError);
  EXPECT_THROW(check_max_samples(kMaxAutoSamples + 1), InputError);
}

TEST(AutoSamples, LevelsDoubleFromSixteenToTheCap) {
  EXPECT_EQ(refinement_levels(4096),
            (std::vector<std::int64_t>{16, 32, 64, 128, 256, 512, 1024, 2048, 4096}));
  EXPECT_EQ(refinement_levels(48), (std::vector<std::int64_t>{16, 32, 48}));
  EXPECT_EQ(refinement_levels(20), (std::vector<std::int64_t>{10, 20}));
  EXPECT_EQ(refinement_levels(2), (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(refinement_levels(1), (std::vector<std::int64_t>{1}));
}

// exact = false: every tile by passes (the pass refinement alone, as where
// exact integration does not apply).
RenderOptions auto_options(const char* filter, double tol, std::int64_t max, bool exact = false) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.schedule.points = PointSet::Sobol;
  o.schedule.weighting = Weighting::Importance;
  o.schedule.seed = 3;
  o.accum.accum = AccumFormat::Fp64;
  o.auto_samples = AutoSamples{tol, max, exact};
  return o;
}

// The largest |a - b| per pixel over channels.
std::vector<double> pixel_errors(const Image& a, const Image& b) {
  std::vector<double> d(static_cast<std::size_t>(a.width) * a.height, 0.0);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < a.channels; ++c)
        d[std::size_t(y) * a.width + x] =
            std::max(d[std::size_t(y) * a.width + x], double(std::fabs(a.at(x, y, c) - b.at(x, y, c))));
  return d;
}

double share_within(const std::vector<double>& d, double tol) {
  return double(std::count_if(d.begin(), d.end(), [&](double e) { return e <= tol; })) / double(d.size());
}

// The exact integral of the same scene, filter and spatial pattern.
Image exact_render(Device& device, const Scene& scene, const char* filter, std::int64_t frame,
                   double rolling_shutter = 0) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.integrate = Integrate::Exact;
  o.rolling_shutter = rolling_shutter;
  Renderer r(device, scene, o);
  return r.render(frame);
}

class SamplesAuto : public DeviceTest {};

// Nothing moves: every tile is still and takes one pass, and the frame is
// what one pass of the fixed schedule gives, bit for bit.
TEST_F(SamplesAuto, StillSceneTakesOnePassPerTile) {
  const Scene scene = testing::scene(
      80, 40, {testing::star({30, 20}, 16, 12), testing::polygon({60, 20}, {{-8, -8}, {9, -5}, {0, 10}})},
      {0.2f, 0.1f, 0.05f});
  Renderer r(device(), scene, auto_options("gaussian", kDefaultTolerance, 4096));
  const Image got = r.render(0);
  const TilePassStats t = r.integrator().last_stats().tiles;
  EXPECT_EQ(t.tiles, 5 * 3);
  EXPECT_EQ(t.min, 1);
  EXPECT_EQ(t.max, 1);
  EXPECT_EQ(t.mean, 1.0);
  EXPECT_EQ(t.capped_tiles, 0);
  EXPECT_EQ(r.integrator().last_stats().pixel_passes, 80 * 40);
  RenderOptions fixed;
  fixed.filter = parse_filter("gaussian");
  fixed.schedule.samples = 1;
  Renderer one(device(), scene, fixed);
  EXPECT_EQ(got.pixels, one.render(0).pixels);
  for (std::int64_t p : r.adaptive()->tile_passes()) EXPECT_EQ(p, 1);
}

// A tile's estimate after N passes is sum w_i c_i / sum w_i over the first N
// passes of the nested schedule: with a tolerance no tile meets, every moving
// tile stops at the cap, and there the frame equals --samples N --points
// sobol with fp64 accumulation (the same ACCUMs, in the same order; its
// weights already sum to 1).
TEST_F(SamplesAuto, CappedTilesEqualTheFixedScheduleOfTheirPasses) {
  const Scene scene = testing::scene(
      96, 48,
      {testing::star({24, 24}, 14, 9), testing::wheel({70, 24}, 18, 5, 3, 3, 4, [] {
         Motion m;
         m.angular_velocity = 0.07;
         m.velocity = {6, 1};
         return m;
       }())});
  const std::int64_t n = 64;
  Renderer r(device(), scene, auto_options("triangle", 1e-12, n));
  const Image got = r.render(2);
  RenderOptions fixed = auto_options("triangle", 0, 0);
  fixed.auto_samples.reset();
  fixed.schedule.samples = n;
  Renderer want(device(), scene, fixed);
  EXPECT_EQ(got.pixels, want.render(2).pixels);
  const TilePassStats t = r.integrator().last_stats().tiles;
  EXPECT_EQ(t.min, 1);  // the star's tiles and the corners: still
  EXPECT_EQ(t.max, n);
  EXPECT_GT(t.capped_tiles, 0);
  int moving = 0;
  for (std::int64_t p : r.adaptive()->tile_passes()) {
    EXPECT_TRUE(p == 1 || p == n) << p;
    moving += p == n;
  }
  EXPECT_EQ(t.capped_tiles, moving);
  EXPECT_EQ(t.capped_pixels, std::int64_t(moving) * kTileSize * kTileSize);
}

// Against the exact integral: at least 99% of the pixels within TOL.
// With a rolling shutter of readout time D, both renders read the rows out alike.
void expect_within_tolerance(Device& device, const Scene& scene, const char* filter, std::int64_t frame,
                             double tol, const char* what, double rolling_shutter = 0) {
  RenderOptions o = auto_options(filter, tol, 4096, /*exact*/ false);
  o.rolling_shutter = rolling_shutter;
  Renderer r(device, scene, o);
  const Image got = r.render(frame);
  const std::vector<double> d = pixel_errors(got, exact_render(device, scene, filter, frame, rolling_shutter));
  const TilePassStats t = r.integrator().last_stats().tiles;
  EXPECT_GE(share_within(d, tol), 0.99) << what << ": max error " << *std::max_element(d.begin(), d.end());
  EXPECT_EQ(t.capped_tiles, 0) << what;
  EXPECT_GT(t.max, kFirstPasses) << what;  // it did refine
  EXPECT_LT(t.max, 4096) << what;
}

// With exact integration at hand (what the command does by default).
TilePassStats expect_within_tolerance_choosing(Device& device, const Scene& scene, const char* filter,
                                               std::int64_t frame, double tol, const std::string& what,
                                               int spatial_samples = 4, double rolling_shutter = 0) {
  RenderOptions o = auto_options(filter, tol, 4096, /*exact*/ true);
  o.spatial_samples = spatial_samples;
  o.rolling_shutter = rolling_shutter;
  Renderer r(device, scene, o);
  const Image got = r.render(frame);
  RenderOptions e;
  e.filter = parse_filter(filter);
  e.integrate = Integrate::Exact;
  e.spatial_samples = spatial_samples;
  e.rolling_shutter = rolling_shutter;
  const std::vector<double> d = pixel_errors(got, Renderer(device, scene, e).render(frame));
  const TilePassStats t = r.integrator().last_stats().tiles;
  EXPECT_GE(share_within(d, tol), 0.99) << what << ": max error " << *std::max_element(d.begin(), d.end())
                                        << ", tiles exact " << t.exact_tiles << ", passes " << t.pass_tiles;
  EXPECT_EQ(t.exact_tiles + t.pass_tiles + t.still_tiles, t.tiles) << what;
  return t;
}

TEST_F(SamplesAuto, FenceWithinToleranceOfExact) {
  // The picket fence of examples/picket_fence.json at frame 3 (48 px/frame), cut to 128 x 16.
  Motion m;
  m.acceleration = {16, 0};
  Scene scene = testing::scene(128, 16, {testing::fence(16, 0.5, {0, 0}, m)}, {0.1f, 0.1f, 0.1f});
  expect_within_tolerance(device(), scene, "box", 3, kDefaultTolerance, "fence, box");
  expect_within_tolerance(device(), scene, "gaussian", 3, 1.0 / 256, "fence, gaussian, 1/256");
}

TEST_F(SamplesAuto, StarWithinToleranceOfExact) {
  // examples/star.json's star (36 spokes, 12 px/frame), radius 40 in 96 x 96.
  const Scene scene = testing::scene(96, 96, {testing::star({48, 48}, 40, 36, testing::velocity(12, 0))});
  expect_within_tolerance(device(), scene, "box", 0, kDefaultTolerance, "star, box");
}

TEST_F(SamplesAuto, RollingShutterWithinToleranceOfExact) {
  const Scene scene = testing::scene(96, 96, {testing::star({48, 48}, 40, 36, testing::velocity(12, 0))});
  expect_within_tolerance(device(), scene, "box", 0, kDefaultTolerance, "star, box, D = 1", 1.0);
  // The readout moved the picture well beyond the tolerance.
  const std::vector<double> moved = pixel_errors(exact_render(device(), scene, "box", 0, 1.0),
                                                 exact_render(device(), scene, "box", 0));
  EXPECT_LT(share_within(moved, kDefaultTolerance), 0.9);
}

// The scenes of the --samples auto benchmark (tests/bench/bench_samples_auto.cpp,
// at a quarter of its size) and the point-sampled fence at 3 slats per
// frame, with tiles choosing between exact integration and passes: at
// least 99% of the pixels within TOL of exact, at 1/64, 1/512 and 1/4096.
TEST_F(SamplesAuto, ChoosingTilesWithinToleranceOfExact) {
  Motion accel;
  accel.acceleration = {16, 0};
  SceneObject fence = testing::fence(16, 0.5, {0, 0}, accel);
  fence.color = {0.9f, 0.9f, 0.9f};
  Motion turn;
  turn.angular_velocity = 0.1125;
  SceneObject wheel = testing::wheel({32, 32}, 28, 8, 3, 3, 4, turn);
  struct Case {
    std::string name;
    Scene scene;
    std::int64_t frame;
    int spatial;
  };
  const std::vector<Case> cases = {
      {"fence", testing::scene(128, 16, {fence}, {0.1f, 0.1f, 0.1f}), 3, 4},
      {"star", testing::scene(64, 64, {testing::star({32, 32}, 30, 36, testing::velocity(12, 0))}), 0, 4},
      {"wheel", testing::scene(64, 64, {wheel}, {0.05f, 0.05f, 0.05f}), 5, 4},
      {"mixed", testing::scene(128, 64,
                               {testing::star({32, 32}, 20, 24, testing::velocity(2, 0)),
                                testing::star({95, 32}, 12, 24, testing::velocity(24, 0)),
                                testing::polygon({64.3, 10.2}, {{-10, -5}, {10, -4}, {0, 6}})},
                               {0.1f, 0.1f, 0.1f}),
       0, 4},
      // Point-sampled (one spatial sample), 3 slats per frame: 48 px/frame
      // over a period of 16 px.
      {"point-sampled fence", testing::scene(128, 16, {testing::fence(16, 0.5, {0, 0}, testing::velocity(48, 0))},
                                             {0.1f, 0.1f, 0.1f}),
       0, 1},
  };
  for (const Case& c : cases)
    for (double tol : {1.0 / 64, 1.0 / 512, 1.0 / 4096})
      expect_within_tolerance_choosing(device(), c.scene, "box", c.frame, tol,
                                       c.name + " at TOL " + std::to_string(tol), c.spatial);
}

// The tiles that choose exact integration hold --integrate exact's pixels
// bit for bit; a still tile still costs one pass; the choice is per tile.
TEST_F(SamplesAuto, ExactTilesEqualExactIntegrationAndStillTilesTakeOnePass) {
  const Scene scene = testing::scene(
      96, 48, {testing::star({24, 24}, 14, 9, testing::velocity(6, 0)), testing::polygon({80, 24}, {{-8, -8}, {9, -5}, {0, 10}})},
      {0.2f, 0.1f, 0.05f});
  Renderer r(device(), scene, auto_options("gaussian", kDefaultTolerance, 4096, true));
  const Image got = r.render(0);
  RenderOptions e;
  e.filter = parse_filter("gaussian");
  e.integrate = Integrate::Exact;
  const Image exact = Renderer(device(), scene, e).render(0);
  const AdaptiveIntegrator* a = r.adaptive();
  ASSERT_NE(a, nullptr);
  ASSERT_TRUE(a->has_exact());
  const std::vector<TileChoice>& choice = a->tile_choices();
  const int cols = 96 / kTileSize;
  int exact_tiles = 0, still_tiles = 0;
  for (std::size_t k = 0; k < choice.size(); ++k) {
    const int x0 = int(k) % cols * kTileSize, y0 = int(k) / cols * kTileSize;
    if (choice[k] == TileChoice::Exact) {
      ++exact_tiles;
      for (int y = y0; y < y0 + kTileSize; ++y)
        for (int x = x0; x < x0 + kTileSize; ++x)
          for (int c = 0; c < got.channels; ++c) ASSERT_EQ(got.at(x, y, c), exact.at(x, y, c)) << x << ", " << y;
    } else if (choice[k] == TileChoice::Still) {
      ++still_tiles;
      EXPECT_EQ(a->tile_passes()[k], 1);
    }
  }
  EXPECT_GT(exact_tiles, 0);
  EXPECT_GT(still_tiles, 0);  // the polygon's tiles and the far corner
  EXPECT_EQ(choice[5], TileChoice::Still);  // x 80..95, y 0..15: the still polygon only
  const TilePassStats t = r.integrator().last_stats().tiles;
  EXPECT_EQ(t.exact_tiles, exact_tiles);
  EXPECT_EQ(t.still_tiles, still_tiles);
  EXPECT_GT(r.integrator().last_stats().mean_events(), 0.0);
}

// Where integrating exactly costs more than passes (a fine fence sweeping
// many slats across each sample) at a loose tolerance, tiles take passes.
TEST_F(SamplesAuto, ManyEventsPerSampleTakePasses) {
  const Scene scene = testing::scene(64, 16, {testing::fence(4, 0.5, {0, 0}, testing::velocity(96, 0))},
                                     {0.1f, 0.1f, 0.1f});
  const TilePassStats t =
      expect_within_tolerance_choosing(device(), scene, "gaussian", 0, 1.0 / 16, "fine fence at 1/16");
  EXPECT_GT(t.pass_tiles, 0);
}

// Two stars, one at 2 px/frame and one at 24: the fast one's tiles take more
// passes; background tiles that neither reaches take one.
TEST_F(SamplesAuto, PassesFollowTheMotion) {
  const Scene scene = testing::scene(
      192, 64, {testing::star({32, 32}, 20, 24, testing::velocity(2, 0)),
                testing::star({140, 32}, 20, 24, testing::velocity(24, 0))});
  Renderer r(device(), scene, auto_options("box", kDefaultTolerance, 4096));
  r.render(0);
  const std::vector<std::int64_t>& p = r.adaptive()->tile_passes();
  const int cols = 192 / kTileSize;
  std::int64_t slow = 0, fast = 0;
  double slow_sum = 0, fast_sum = 0;
  int slow_n = 0, fast_n = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int col = int(k) % cols;
    if (col < 4) {  // x < 64: the slow star's tiles
      slow = std::max(slow, p[k]);
      slow_sum += double(p[k]);
      ++slow_n;
    } else if (col >= 6) {  // x >= 96: the fast star's
      fast = std::max(fast, p[k]);
      fast_sum += double(p[k]);
      ++fast_n;
    }
  }
  EXPECT_GT(fast, slow);
  EXPECT_GT(fast_sum / fast_n, 2 * slow_sum / slow_n);
  EXPECT_EQ(p[4], 1);  // tile (4, 0): x 64..79, y 0..15, out of both stars' reach
  EXPECT_EQ(r.integrator().last_stats().tiles.min, 1);
}

TEST_F(SamplesAuto, RefusesWhatMakesNoSense) {
  const Scene scene = testing::scene(32, 16, {testing::star({16, 8}, 6, 6, testing::velocity(3, 0))});
  auto refused = [&](RenderOptions o, const std::string& word) {
    try {
      Renderer r(device(), scene, o);
      ADD_FAILURE() << "accepted: " << word;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  RenderOptions o = auto_options("box", kDefaultTolerance, 4096);
  o.hardware = parse_hardware("tbuffer:4");
  refused(o, "--hardware");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.fused = true;
  refused(o, "--fused");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.cull = false;
  refused(o, "--full");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.integrate = Integrate::Exact;
  refused(o, "--integrate exact");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.accum.accum = AccumFormat::Snorm16;
  refused(o, "--accum");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.schedule.points = PointSet::Grid;
  refused(o, "--points");
  o = auto_options("box", kDefaultTolerance, 4096);
  o.schedule.normalize = Normalize::Exact;
  refused(o, "--normalize");
  o = auto_options("box", kDefaultTolerance, 1);
  refused(o, "--max-samples");
  Renderer r(device(), scene, auto_options("box", kDefaultTolerance, 4096));
  EXPECT_THROW(r.check_split(), InputError);
}

// The command.
const char* kMoving = R"({"width": 64, "height": 32, "frames": [0, 1], "background": [0.1, 0.1, 0.1],
  "objects": [{"type": "star", "center": [20, 16], "radius": 12, "spokes": 12, "motion": {"velocity": [8, 0]}}]})";

std::string write_scene(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/scene.json";
  std::ofstream(path) << text;
  return path;
}

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

TEST_F(SamplesAuto, CommandRefusesBadTolerancesWithOneLine) {
  const std::string dir = temp_dir("samples_auto_bad");
  const std::string scene = write_scene(dir, kMoving);
  for (const char* bad : {"auto:0", "auto:-1", "auto:nan", "auto:1.01", "auto:garbage", "auto:", "automatic"}) {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/f.####.exr' --samples " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--samples"), std::string::npos) << r.err;
  }
  for (const std::string& args :
       {std::string("--samples 16 --max-samples 64"), std::string("--samples auto --max-samples 1"),
        std::string("--samples auto --fused"), std::string("--samples auto --full"),
        std::string("--samples auto --integrate exact"), std::string("--samples auto --hardware tbuffer:4"),
        std::string("--samples auto --accum snorm16"), std::string("--samples auto --points grid")}) {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/f.####.exr' " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/f.0000.exr"));
}

TEST_F(SamplesAuto, CommandSaysWhereTheCapBindsAndWritesThePassImage) {
  const std::string dir = temp_dir("samples_auto_cli");
  const std::string scene = write_scene(dir, kMoving);
  // Unbound: no cap line; the summary gives the passes per tile.
  auto r = run_cli("render '" + scene + "' --out '" + dir + "/a.####.exr' --samples auto:1/64 --frames 0 "
                   "--integrate passes");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("--max-samples"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("0.0% exact"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("passes (1 min"), std::string::npos) << r.out;
  // Bound at 16 passes.
  r = run_cli("render '" + scene + "' --out '" + dir + "/f.####.exr' --samples auto --max-samples 16 --verbose "
              "--integrate passes");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--max-samples 16 binds in 2 of 2 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("within x 0-"), std::string::npos) << r.err;  // where: the star's tiles
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.out.find("of 8 tiles per frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("16 max)"), std::string::npos) << r.out;
  const Image passes = read_image(dir + "/f.0001.passes.exr");
  ASSERT_EQ(passes.width, 64);
  ASSERT_EQ(passes.height, 32);
  ASSERT_EQ(passes.channels, 1);
  EXPECT_EQ(passes.at(63, 0, 0), 1.0f);   // the top right corner: no star reaches it
  EXPECT_EQ(passes.at(20, 16, 0), 16.0f);  // the star's centre tile, capped
  for (float v : passes.pixels) EXPECT_TRUE(v == 1.0f || v == 16.0f) << v;
  // The choice map: 0 still, 1 passes (every moving tile here: --integrate passes).
  const Image choice = read_image(dir + "/f.0001.choice.exr");
  EXPECT_EQ(choice.at(63, 0, 0), 0.0f);
  EXPECT_EQ(choice.at(20, 16, 0), 1.0f);
}

// By default tiles choose: the star's tiles are integrated exactly (2 in
// the map), and the summary says how many took which.
TEST_F(SamplesAuto, CommandShowsTheChoicePerTile) {
  const std::string dir = temp_dir("samples_auto_choice");
  const std::string scene = write_scene(dir, kMoving);
  const auto r = run_cli("render '" + scene + "' --out '" + dir + "/f.####.exr' --samples auto --frames 0 --verbose");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("% exact ("), std::string::npos) << r.out;
  const Image choice = read_image(dir + "/f.0000.choice.exr");
  EXPECT_EQ(choice.at(63, 0, 0), 0.0f);
  EXPECT_EQ(choice.at(20, 16, 0), 2.0f);
  const Image passes = read_image(dir + "/f.0000.passes.exr");
  EXPECT_EQ(passes.at(20, 16, 0), 0.0f);  // no passes where exact
}

}  // namespace
}  // namespace accumcl
