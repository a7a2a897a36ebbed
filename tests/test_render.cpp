// The renderer: the spatial pattern, star/wheel/polygon/image against the
// plain C++ reference renderer, still scenes reproduce the comb image, and
// the fused kernel equals the multi-pass path.
#include "rolling_lean.hpp"
#include "scene_builder.hpp"
#include "accumcl/error.hpp"
#include "accumcl/reference_renderer.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/tbuffer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <set>
#include <vector>

namespace accumcl {
namespace {

using testing::DeviceTest;

Scene star_scene(double vx, int w = 48, int h = 40) {
  return testing::scene(w, h, {testing::star({w * 0.5 + 0.21, h * 0.5 - 0.13}, 17, 12, testing::velocity(vx, 0))});
}

Scene wheel_scene(double omega) {
  Motion m;
  m.angular_velocity = omega;
  SceneObject o = testing::wheel({20.3, 19.8}, 16, 6, 2.5, 3, 3, m);
  o.color = {1.0f, 0.9f, 0.5f};
  return testing::scene(40, 40, {o}, {0.2f, 0.2f, 0.2f});
}

Scene mixed_scene() {
  Scene s = star_scene(2.0, 40, 32);
  s.background = {0.0f, 0.1f, 0.3f};
  SceneObject fence = testing::fence(6, 0.3, {}, testing::velocity(1.5, 0.5));
  fence.angle = 0.1;
  fence.color = {0.6f, 0.6f, 0.6f};
  s.objects.insert(s.objects.begin(), fence);
  Motion pm = testing::velocity(1.0, 0.7);
  pm.angular_velocity = 0.03;
  SceneObject poly = testing::polygon({12, 10}, {{-6, -5}, {7, -4}, {1, 6}, {0, 0.5}}, pm);
  poly.color = {1.0f, 0.0f, 0.0f};
  s.objects.push_back(poly);
  Image image(5, 3, 4);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      image.at(x, y, 0) = 0.2f * x;
      image.at(x, y, 1) = 0.3f * y;
      image.at(x, y, 2) = 0.5f;
      image.at(x, y, 3) = (x + y) % 2 ? 1.0f : 0.5f;
    }
  SceneObject img = testing::sprite({28.5, 24.25}, image, testing::velocity(-1.0, 0));
  img.angle = 0.05;
  s.objects.push_back(img);
  s.channels = required_channels(s);
  return s;
}

RenderOptions opts(const std::string& filter, std::int64_t n, int spatial_samples,
                   PointSet points = PointSet::Grid, Weighting w = Weighting::Weighted) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.schedule.samples = n;
  o.schedule.points = points;
  o.schedule.weighting = w;
  o.schedule.seed = 3;
  o.spatial_samples = spatial_samples;
  return o;
}

struct Diff {
  double max = 0;
  double mean = 0;
  double over = 0;  // fraction of values off by more than 1e-4
};

Diff diff(const Image& a, const Image& b) {
  Diff d;
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  int over = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const double e = std::fabs(double(a.pixels[i]) - double(b.pixels[i]));
    d.max = std::max(d.max, e);
    d.mean += e;
    if (e > 1e-4) ++over;
  }
  d.mean /= double(a.pixels.size());
  d.over = double(over) / double(a.pixels.size());
  return d;
}

TEST(SpatialPattern, IsAStratifiedNetWithUnitWeight) {
  const auto g = parse_filter("gaussian:sigma=1");
  for (int s : {1, 4, 16, 256}) {
    const auto p = make_spatial_pattern(g.get(), s);
    ASSERT_EQ(p.size(), std::size_t(s));
    double sum = 0;
    std::set<double> xs, ys;
    for (const SpatialSample& q : p) {
      sum += q.weight;
      xs.insert(q.dx);
      ys.insert(q.dy);
      EXPECT_LE(std::fabs(q.dx), g->radius());
      EXPECT_LE(std::fabs(q.dy), g->radius());
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_EQ(xs.size(), std::size_t(s)) << "distinct x offsets, S=" << s;
    EXPECT_EQ(ys.size(), std::size_t(s)) << "distinct y offsets, S=" << s;
    // Each axis is stratified: the k-th smallest offset lies in the k-th
    // quantile interval of the filter.
    int k = 0;
    for (double x : xs) {
      const double u = g->abs_cdf(x);
      EXPECT_GE(u, double(k) / s - 1e-9);
      EXPECT_LE(u, double(k + 1) / s + 1e-9);
      ++k;
    }
  }
  // S = 1 with the box is point sampling at the pixel centre.
  const auto centre = make_spatial_pattern(parse_filter("box:width=1").get(), 1);
  ASSERT_EQ(centre.size(), 1u);
  EXPECT_EQ(centre[0].dx, 0.0);
  EXPECT_EQ(centre[0].dy, 0.0);
  EXPECT_EQ(centre[0].weight, 1.0);
  EXPECT_THROW(make_spatial_pattern(g.get(), 0), InputError);
}

class Render : public DeviceTest {};

void expect_matches_reference(const Device& device, const Scene& scene, const RenderOptions& o,
                              std::int64_t frame, const std::string& what) {
  Renderer r(device, scene, o);
  const Image got = r.render(frame);
  const Image want = reference_render(scene, r.schedule(frame), r.spatial_pattern(), frame,
                                      r.config(), std::nullopt, o.rolling_shutter);
  const Diff d = diff(got, want);
  // The kernels work in fp32 and the reference in double: a sample that lands
  // within fp32 resolution of an edge may fall on the other side (one sample
  // is worth w_i / S); everything else agrees to fp32 rounding.
  EXPECT_LE(d.mean, 2e-5) << what;
  EXPECT_LE(d.over, 0.01) << what;
  EXPECT_LE(d.max, 0.1) << what;
}

TEST_F(Render, StarMatchesReference) {
  for (const char* f : {"comb", "box:width=1", "triangle", "gaussian"})
    expect_matches_reference(device(), star_scene(4.0), opts(f, 12, 16), 2,
                             std::string("star ") + f);
}

TEST_F(Render, WheelMatchesReference) {
  for (const char* f : {"box:width=0.5", "gaussian"})
    expect_matches_reference(device(), wheel_scene(0.07), opts(f, 10, 4, PointSet::Jitter), 1,
                             std::string("wheel ") + f);
}

TEST_F(Render, FenceStarPolygonImageMatchReference) {
  expect_matches_reference(device(), mixed_scene(), opts("triangle", 8, 4), 1, "mixed");
  RenderOptions joint = opts("gaussian", 16, 1, PointSet::Sobol, Weighting::Importance);
  joint.schedule.joint = true;
  expect_matches_reference(device(), mixed_scene(), joint, 2, "mixed, joint");
}

// A rolling shutter (--rolling-shutter D): frame row y drawn at each pass's
// time plus D((y + 1/2)/H - 1/2). The kernels move each record from its pass
// time to the row's in fp32 (kernels/objects/NAME.cl, NAME_advance); the
// reference evaluates the motion at the row's time in double. Every object
// type with every kind of motion: the mixed scene (a turning polygon, a
// sliding fence at an angle, a star, an image sprite), a spinning wheel, an
// accelerating star and a fence that turns as it slides.
Scene turning_fence_scene() {
  Motion m = testing::velocity(3.0, -1.0);
  m.angular_velocity = 0.02;
  m.angular_acceleration = -0.01;
  SceneObject fence = testing::fence(9, 0.4, {30, 10}, m);
  fence.angle = 0.15;
  Motion sm = testing::velocity(5.0, 2.0);
  sm.acceleration = {-4.0, 3.0};
  SceneObject star = testing::star({24.5, 20.25}, 11, 5, sm);
  star.color = {0.3f, 0.2f, 0.1f};
  return testing::scene(48, 40, {fence, star});
}

// More objects than the kernel moves once per pixel (8): the rest are moved
// at each sample; every tile lists them all.
Scene crowd_scene() {
  std::vector<SceneObject> objects;
  SceneObject fence = testing::fence(7, 0.3, {2, 0}, testing::velocity(-2.0, 0.5));
  fence.color = {0.4f, 0.4f, 0.4f};
  objects.push_back(fence);
  for (int k = 0; k < 10; ++k) {
    Motion m = testing::velocity(1.5 * (k % 3) - 1.0, 0.7 * (k % 4) - 1.0);
    m.angular_velocity = 0.01 * k;
    SceneObject star = testing::star({20.0 + 1.1 * k, 18.0 + 0.6 * k}, 14 - 0.5 * k, 3 + k, m);
    star.color = {0.1f * float(k), 1.0f - 0.08f * float(k), 0.5f};
    objects.push_back(star);
  }
  return testing::scene(48, 40, objects);
}

TEST_F(Render, RollingShutterMatchesReference) {
  for (double D : {0.8, -1.5}) {
    const std::string d = " D = " + std::to_string(D);
    for (bool fused : {false, true}) {
      const std::string path = fused ? " fused" : " multi-pass";
      RenderOptions o = opts("triangle", 8, 4);
      o.rolling_shutter = D;
      o.fused = fused;
      expect_matches_reference(device(), mixed_scene(), o, 1, "mixed" + path + d);
      expect_matches_reference(device(), turning_fence_scene(), o, 2, "turning fence" + path + d);
      RenderOptions w = opts("gaussian", 10, 4, PointSet::Jitter);
      w.rolling_shutter = D;
      w.fused = fused;
      expect_matches_reference(device(), wheel_scene(0.07), w, 1, "wheel" + path + d);
      expect_matches_reference(device(), crowd_scene(), o, 1, "11 objects" + path + d);
      o.cull = false;
      expect_matches_reference(device(), mixed_scene(), o, 1, "mixed, --full" + path + d);
      expect_matches_reference(device(), crowd_scene(), o, 1, "11 objects, --full" + path + d);
    }
    // The readout changed the picture (so the comparisons above see it).
    RenderOptions o = opts("triangle", 8, 4);
    const Image global = Renderer(device(), mixed_scene(), o).render(1);
    o.rolling_shutter = D;
    EXPECT_GT(diff(Renderer(device(), mixed_scene(), o).render(1), global).mean, 0.01) << d;
  }
}

// A vertical slat sliding at v px/frame leans under a rolling shutter: each
// row's centroid sits where the slat is at the row's time, x0 + w/2 +
// v (frame + D((y + 1/2)/H - 1/2)) under a symmetric box shutter, and the
// lean over the image is v D. On the multi-pass, fused and T-buffer paths.
TEST_F(Render, RollingShutterFenceLeansByVTimesD) {
  constexpr double P = 256, duty = 1.0 / 16, x0 = 20, v = 10;  // one slat, 16 px wide
  const Scene s = testing::scene(96, 32, {testing::fence(P, duty, {x0, 0}, testing::velocity(v, 0))});
  const std::int64_t frame = 1;
  for (double D : {1.5, -0.75})
    for (int path = 0; path < 3; ++path) {
      RenderOptions o = path < 2 ? opts("box:width=0.5", 16, 16)
                                 : opts("box:width=0.5", 8, 16, PointSet::Grid, Weighting::Importance);
      o.schedule.spatial = parse_filter("box:width=1");
      if (path == 2) o.hardware = parse_hardware("tbuffer:8");
      o.fused = path == 1;
      o.rolling_shutter = D;
      SCOPED_TRACE("D = " + std::to_string(D) + (path == 0 ? " multi-pass" : path == 1 ? " fused" : " tbuffer:8"));
      const Image img = Renderer(device(), s, o).render(frame);
      const testing::Lean l = testing::measure_lean(
          s.width, s.height, [&](int x, int y) { return img.at(x, y, 0); }, x0 + 0.5 * duty * P, v,
          double(frame), D);
      // px: each row where geometry puts it. The samples of a row lie on a grid
      // of 1/16 px (16 box samples a pixel), so each edge is placed to within
      // half a step; the T-buffer also rounds each pass to 8 bits.
      EXPECT_LT(l.worst, path == 2 ? 0.1 : 1.0 / 32 + 1e-3);
      EXPECT_NEAR(l.lean, v * D, 0.01 * v * std::fabs(D));  // the lean: v D
    }
}

// Nothing moves: the readout changes nothing, bit for bit, on every path.
TEST_F(Render, RollingShutterLeavesAStillSceneAsItIs) {
  Scene still = mixed_scene();
  for (SceneObject& o : still.objects) o.motion = Motion{};
  for (int path = 0; path < 3; ++path) {
    RenderOptions o = path < 2 ? opts("catmull-rom", 8, 4)
                               : opts("gaussian", 4, 4, PointSet::Sobol, Weighting::Importance);
    if (path == 2) o.hardware = parse_hardware("tbuffer:4");
    o.fused = path == 1;
    const Image global = Renderer(device(), still, o).render(2);
    o.rolling_shutter = 2.5;
    EXPECT_EQ(Renderer(device(), still, o).render(2).pixels, global.pixels) << "path " << path;
  }
}

// The T-buffer with a rolling shutter against the C++ model, each pass's
// rows at their own times.
TEST_F(Render, RollingShutterTBufferMatchesReference) {
  const Scene scene = mixed_scene();
  RenderOptions o = opts("gaussian", 4, 4, PointSet::Sobol, Weighting::Importance);
  o.hardware = parse_hardware("tbuffer:4");
  o.rolling_shutter = 1.2;
  Renderer r(device(), scene, o);
  const Image got = r.render(1);
  std::vector<std::uint8_t> sub;
  for (const Pass& p : r.schedule(1).passes)
    for (double v : reference_pass(scene, r.spatial_pattern(), 1.0 + p.t, p.dx, p.dy, scene.channels,
                                   std::nullopt, o.rolling_shutter))
      sub.push_back(unorm8_from_float(static_cast<float>(v)));
  const std::size_t n = got.pixels.size();
  const std::vector<std::uint8_t> want = reference_tbuffer_scanout(sub, 4, n);
  int off = 0;
  for (std::size_t i = 0; i < n; ++i) off += std::fabs(got.pixels[i] - unorm8_to_float(want[i])) > 1e-6;
  EXPECT_LE(double(off) / double(n), 0.01);
}

// A still scene: every temporal filter and strategy returns the comb image
// (sum w = 1). Exact with an 8-bit colour buffer (RETURN rounds back to the
// comb's 8-bit value), within fp32 rounding of the weights otherwise.
//
// One test per buffer format (colour / accumulation), each rendering the
// whole schedule table against that format's comb image: a test per schedule
// as well would start a process, and open the device, for each of ~600 cases.
struct StillFormat {
  ColorFormat color;
  AccumFormat accum;
  double tolerance;  // the largest difference from the comb image (0: bit-identical)
};

// How gtest (and so ctest's test name) shows a format: "fp32/snorm16, max diff 0.000488".
void PrintTo(const StillFormat& f, std::ostream* os) {
  *os << to_string(f.color) << "/" << to_string(f.accum) << ", max diff " << f.tolerance;
}

// snorm16 truncates each of 16 ACCUMs by up to 1/32767.
constexpr double kSnorm16Truncation = 16.0 / 32767;

constexpr StillFormat kStillFormats[] = {
    {ColorFormat::Unorm8, AccumFormat::Fp32, 0.0},
    {ColorFormat::Unorm8, AccumFormat::Fp64, 0.0},
    {ColorFormat::Unorm8, AccumFormat::Fp32c, 0.0},
    {ColorFormat::Unorm8, AccumFormat::Snorm16, 0.0},
    {ColorFormat::Fp32, AccumFormat::Fp32, 2e-6},
    {ColorFormat::Fp32, AccumFormat::Fp64, 2e-6},
    {ColorFormat::Fp32, AccumFormat::Fp32c, 2e-6},
    {ColorFormat::Fp32, AccumFormat::Snorm16, kSnorm16Truncation},
};

// One row per schedule and path: every filter x weighting x point set, each
// multi-pass and fused.
struct StillSchedule {
  const char* filter;
  Weighting weighting;
  PointSet points;
  bool fused;
};

std::vector<StillSchedule> still_schedules() {
  std::vector<StillSchedule> rows;
  for (const char* f : {"box:width=0.5", "triangle", "gaussian", "catmull-rom", "lanczos"})
    for (Weighting w : {Weighting::Weighted, Weighting::Importance})
      for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
        for (bool fused : {false, true}) rows.push_back({f, w, p, fused});
  return rows;
}

class RenderStillScene : public DeviceTest, public ::testing::WithParamInterface<StillFormat> {};

TEST_P(RenderStillScene, EveryScheduleGivesTheCombImage) {
  const StillFormat& format = GetParam();
  const Scene still = star_scene(0.0);
  RenderOptions comb = opts("comb", 1, 16);
  comb.accum.color = format.color;
  comb.accum.accum = format.accum;
  const Image want = Renderer(device(), still, comb).render(0);
  for (const StillSchedule& row : still_schedules()) {
    // Weighted negative-lobe schedules run partial sums past 1 on white
    // pixels, which snorm16 wraps (as Mesa does): see docs/render.md.
    if (format.accum == AccumFormat::Snorm16 && row.weighting == Weighting::Weighted &&
        parse_filter(row.filter)->negative_area() > 0)
      continue;
    RenderOptions o = opts(row.filter, 16, 16, row.points, row.weighting);
    o.accum = comb.accum;
    o.fused = row.fused;
    const Image got = Renderer(device(), still, o).render(0);
    EXPECT_LE(diff(got, want).max, format.tolerance)
        << row.filter << " " << to_string(row.weighting) << " " << to_string(row.points)
        << (row.fused ? " fused" : " multi-pass");
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RenderStillScene, ::testing::ValuesIn(kStillFormats),
                         [](const ::testing::TestParamInfo<StillFormat>& info) {
                           // e.g. unorm8_snorm16: colour, then accumulation format
                           return to_string(info.param.color) + "_" + to_string(info.param.accum);
                         });

// --fused performs the same arithmetic: bit-exact for integer formats, within
// fp32 rounding otherwise.
TEST_F(Render, FusedEqualsMultiPass) {
  const Scene scenes[] = {star_scene(3.0), mixed_scene()};
  for (const Scene& scene : scenes)
    for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8})
      for (AccumFormat acc : {AccumFormat::Fp32, AccumFormat::Fp64, AccumFormat::Fp32c,
                              AccumFormat::Fp16, AccumFormat::Snorm16})
        for (const char* f : {"box:width=0.5", "catmull-rom"}) {
          RenderOptions o = opts(f, 12, 4, PointSet::Jitter);
          o.accum.color = color;
          o.accum.accum = acc;
          Renderer multi(device(), scene, o);
          o.fused = true;
          Renderer fused(device(), scene, o);
          const Image a = multi.render(1);
          const Image b = fused.render(1);
          const std::string what = std::string(f) + " " + to_string(color) + "/" + to_string(acc);
          const bool integer = color == ColorFormat::Unorm8 || acc == AccumFormat::Snorm16;
          if (integer) {
            EXPECT_EQ(a.pixels, b.pixels) << what;
          } else {
            EXPECT_LE(diff(a, b).max, 1e-6) << what;
          }
        }
}

// The reason for the exclusion above, shown: a weighted Catmull-Rom schedule
// on a white still pixel wraps the 16-bit buffer, and saturation clips it.
TEST_F(Render, Snorm16WrapsWithWeightedNegativeLobes) {
  RenderOptions o = opts("catmull-rom", 16, 16);
  o.accum.accum = AccumFormat::Snorm16;
  double max_sum = 0, sum = 0;
  for (const Pass& p : make_schedule(*o.filter, o.schedule, 0).passes)
    max_sum = std::max(max_sum, sum += p.weight);
  ASSERT_GT(max_sum, 1.0);  // a partial sum leaves the snorm16 range
  Renderer r(device(), star_scene(0.0), o);
  const Image img = r.render(0);
  EXPECT_LT(*std::min_element(img.pixels.begin(), img.pixels.end()), -0.5);  // wrapped
}

// The T-buffer: M passes of equal weight, each quantised to 8 bits, averaged
// at scan-out. Against the C++ model (reference passes, quantised, and
// reference_tbuffer_scanout); fused equals multi-pass bit for bit; weighted
// schedules are refused.
TEST_F(Render, TBuffer) {
  const Scene scene = star_scene(3.0);
  for (int m : {2, 4, 8}) {
    for (ColorFormat color : {ColorFormat::Unorm8, ColorFormat::Fp32}) {
      RenderOptions o = opts("gaussian", m, 4, PointSet::Sobol, Weighting::Importance);
      o.hardware = parse_hardware("tbuffer:" + std::to_string(m));
      o.accum.color = color;
      Renderer multi(device(), scene, o);
      const Image a = multi.render(1);
      o.fused = true;
      Renderer fused(device(), scene, o);
      EXPECT_EQ(a.pixels, fused.render(1).pixels) << "tbuffer:" << m;

      const Schedule s = multi.schedule(1);
      const std::size_t n = a.pixels.size();
      std::vector<std::uint8_t> sub;
      for (const Pass& p : s.passes)
        for (double v : reference_pass(scene, multi.spatial_pattern(), 1.0 + p.t, p.dx, p.dy, 1))
          sub.push_back(unorm8_from_float(static_cast<float>(v)));
      const std::vector<std::uint8_t> want = reference_tbuffer_scanout(sub, m, n);
      int off = 0;
      double mean = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double e = std::fabs(a.pixels[i] - unorm8_to_float(want[i]));
        mean += e / double(n);
        off += e > 1e-6;
      }
      EXPECT_LE(double(off) / double(n), 0.01) << "tbuffer:" << m;
      EXPECT_LE(mean, 1e-4) << "tbuffer:" << m;
    }
  }
  RenderOptions weighted = opts("gaussian", 4, 1);
  weighted.hardware = parse_hardware("tbuffer:4");
  Renderer r(device(), scene, weighted);
  EXPECT_THROW(r.render(0), InputError);
}

TEST_F(Render, OptionsAreChecked) {
  EXPECT_EQ(to_string(parse_hardware("tbuffer:4")), "tbuffer:4");
  EXPECT_EQ(to_string(parse_hardware("accum")), "accum");
  EXPECT_THROW(parse_hardware("tbuffer:3"), InputError);
  EXPECT_THROW(parse_hardware("tbuffer"), InputError);
  EXPECT_THROW(parse_hardware("gpu"), InputError);
  // Buffers that do not fit even in bands of one row (a row of 32768 RGBA
  // fp64 values needs 1 MiB). A frame beyond the device's own allocation is
  // rendered in tiles instead: tests/test_tiling.cpp.
  Scene huge = star_scene(0.0);
  huge.width = 32768;
  huge.height = 8192;
  RenderOptions o = opts("comb", 1, 1);
  o.accum.accum = AccumFormat::Fp64;
  o.accum.channels = 4;
  o.max_alloc_bytes = std::uint64_t(1) << 19;
  EXPECT_THROW(Renderer(device(), huge, o), InputError);
}

}  // namespace
}  // namespace accumcl
