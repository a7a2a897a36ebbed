// Exact temporal integration (--integrate exact): against the fence's closed
// form, against high-N pass renders of every example scene, the kernel
// against the C++ reference, and the crossing search against dense sampling.
#include "cli_runner.hpp"
#include "device_fixture.hpp"
#include "rolling_lean.hpp"
#include "scene_builder.hpp"

#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/reference_renderer.hpp"
#include "accumcl/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <random>
#include <ostream>
#include <sstream>
#include <string>

namespace accumcl {
namespace {

using testing::DeviceTest;

const std::vector<std::string> kFilters = {"comb",     "box:width=0.5", "triangle",
                                           "gaussian", "bspline",       "catmull-rom",
                                           "mitchell", "lanczos",       "curve:points=0/0;0.25/1;1/0",
                                           "trapezoid:open=0.1,close=0.3,width=1.5"};

// 16-point Gauss-Legendre on [a, b] of the filter (independent of Filter::cdf).
double integrate_h(const Filter& h, double a, double b) {
  static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                              0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                              0.9445750230732326, 0.9894009349916499};
  static const double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                              0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                              0.0622535239386479, 0.0271524594117541};
  // Split at the filter's pieces so each part is smooth.
  std::vector<double> cuts{a, b};
  for (double k : h.breakpoints())
    if (k > a && k < b) cuts.push_back(k);
  std::sort(cuts.begin(), cuts.end());
  double sum = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    // 8 sub-panels each: the Gaussian and Lanczos are smooth but not polynomial.
    const int panels = 8;
    for (int p = 0; p < panels; ++p) {
      const double lo = cuts[i] + (cuts[i + 1] - cuts[i]) * p / panels;
      const double hi = cuts[i] + (cuts[i + 1] - cuts[i]) * (p + 1) / panels;
      const double c = 0.5 * (lo + hi), r = 0.5 * (hi - lo);
      for (int k = 0; k < 8; ++k)
        sum += w[k] * r * (h.evaluate(c - r * x[k]) + h.evaluate(c + r * x[k]));
    }
  }
  return sum;
}

// The fence's closed form at point x: slats [m P, m P + d P) in s(t) = x - x0
// - v t - a t^2 / 2; the times s crosses a slat edge are roots of a quadratic.
double fence_exact(const Filter& h, double x, double x0, double v, double acc, double P, double d,
                   double centre, int* turned = nullptr) {
  if (h.is_comb()) {
    const double s = (x - x0 - v * centre - 0.5 * acc * centre * centre) / P;
    return s - std::floor(s) < d ? 1.0 : 0.0;
  }
  const double t0 = centre + h.support_begin(), t1 = centre + h.support_end();
  auto s_of = [&](double t) { return x - x0 - v * t - 0.5 * acc * t * t; };
  std::vector<double> times{t0, t1};
  const double s0 = s_of(t0), s1 = s_of(t1);
  double lo = std::min(s0, s1), hi = std::max(s0, s1);
  if (acc != 0) {
    const double tv = -v / acc;  // the turning point
    if (tv > t0 && tv < t1) {
      lo = std::min(lo, s_of(tv)), hi = std::max(hi, s_of(tv));
      if (turned) ++*turned;
    }
  }
  for (double m = std::floor(lo / P) - 1; m * P <= hi + P; ++m)
    for (double level : {m * P, m * P + d * P}) {
      // x - x0 - level - v t - acc t^2 / 2 = 0
      const double c = x - x0 - level;
      if (acc == 0) {
        if (v != 0) times.push_back(c / v);
        continue;
      }
      double disc = v * v + 2 * acc * c;
      // within rounding of 0: a tangency at the turning point, one root (its
      // two would bound an interval of rounding's width, ~1e-7 frame)
      if (std::fabs(disc) <= 1e-12 * (v * v + std::fabs(2 * acc * c))) disc = 0;
      if (disc < 0) continue;
      times.push_back((-v + std::sqrt(disc)) / acc);
      times.push_back((-v - std::sqrt(disc)) / acc);
    }
  std::sort(times.begin(), times.end());
  double sum = 0;
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    const double a = std::max(times[i], t0), b = std::min(times[i + 1], t1);
    if (!(b > a)) continue;
    const double s = s_of(0.5 * (a + b)) / P;
    if (s - std::floor(s) < d) sum += integrate_h(h, a - centre, b - centre);
  }
  return sum;
}

// One test per filter (each ctest test is a process of its own); inside it,
// every speed, with and without acceleration and a shutter offset.
class ExactFence : public ::testing::TestWithParam<std::string> {};

TEST_P(ExactFence, EqualsTheClosedFormWithPointSampling) {
  const auto h = parse_filter(GetParam());
  constexpr double P = 8, d = 0.5, x0 = 0.3;
  const std::int64_t frame = 2;
  int turned = 0;
  for (double speed : {0.0, 0.3, 1.0, 2.0, 3.0, 5.0, 7.5})
    for (int accelerating : {0, 1, 2}) {
      // 2: decelerating so that the velocity reverses 0.1 frame after the
      // window's centre, inside every filter's support but the comb's
      const double offset = accelerating ? 0.25 : 0.0;
      const double v = speed * P;
      const double acc = accelerating == 1 ? 0.7 * P
                         : accelerating == 2 ? -v / (frame + offset + 0.1) : 0.0;
      SCOPED_TRACE(std::to_string(speed) + " slats/frame" +
                   (accelerating == 1   ? ", accelerating, shutter offset 0.25"
                    : accelerating == 2 ? ", reversing, shutter offset 0.25"
                                        : ""));
      Motion m = testing::velocity(v, 0);
      m.acceleration = {acc, 0};
      const Scene s = testing::scene(24, 1, {testing::fence(P, d, {x0, 0}, m)});
      const std::vector<double> got = reference_exact(s, *h, {{0, 0, 1}}, {frame, offset}, 1);
      for (int i = 0; i < s.width; ++i) {
        const double want = fence_exact(*h, i + 0.5, x0, v, acc, P, d, frame + offset, &turned);
        // Where the fence turns exactly at a slat edge, the sample is touched
        // from rest: a double root, which double precision places only to
        // about 1e-7 frame (docs/render.md, "Exact integration": where
        // rounding decides the side), so the sliver between its two rounded
        // roots may take either colour.
        double tol = 1e-9;
        if (accelerating == 2) {
          const double tv = -v / acc, sv = (i + 0.5 - x0 - v * tv - 0.5 * acc * tv * tv) / (d * P);
          if (std::fabs(sv - std::round(sv)) < 1e-9) tol = 1e-6 * std::max(1.0, h->evaluate(0));
        }
        EXPECT_NEAR(got[static_cast<std::size_t>(i)], want, tol) << "pixel " << i;
      }
    }
  // the closed form's turning point ran: 6 speeds x 24 pixels reverse inside the window
  if (!h->is_comb()) {
    EXPECT_EQ(turned, 6 * 24);
  }
}

INSTANTIATE_TEST_SUITE_P(Filters, ExactFence, ::testing::ValuesIn(kFilters),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// Scenes for the comparisons: every example (cut to a window that holds its
// moving parts) and the mixed scene of every object type.
Scene windowed(const std::string& file, int x, int y, int w, int h) {
  Scene s = load_scene(std::string(ACCUMCL_SOURCE_DIR) + "/" + file);
  for (SceneObject& o : s.objects) o.position.x -= x, o.position.y -= y;
  s.width = w;
  s.height = h;
  return s;
}

struct SceneCase {
  std::string name;
  Scene scene;
  std::int64_t frame;
  std::string filter;
};

void PrintTo(const SceneCase& c, std::ostream* os) { *os << c.name << ", " << c.filter; }

std::vector<SceneCase> scene_cases() {
  return {
      {"picket_fence", windowed("examples/picket_fence.json", 100, 0, 24, 4), 2, "gaussian"},
      {"star", windowed("examples/star.json", 118, 30, 20, 12), 0, "box:width=0.5"},
      {"wagon_wheel", windowed("examples/wagon_wheel.json", 150, 60, 16, 16), 3, "catmull-rom"},
      {"mixed", windowed("tests/golden/mixed.json", 24, 16, 24, 16), 1, "triangle"},
  };
}

class ExactScenes : public DeviceTest, public ::testing::WithParamInterface<SceneCase> {};

// Pass renders in fp64 with a weighted grid approach exact as N grows.
TEST_P(ExactScenes, PassRendersConvergeToIt) {
  const SceneCase& c = GetParam();
  const auto h = parse_filter(c.filter);
  RenderOptions o;
  o.filter = h;
  o.schedule.spatial = parse_filter("gaussian:sigma=1");
  o.spatial_samples = 4;
  o.integrate = Integrate::Exact;
  Renderer exact(device(), c.scene, o);
  const Image e = exact.render(c.frame);
  std::vector<double> rms;
  double worst = 0;
  for (std::int64_t n : {1024, 4096, 16384, 65536}) {
    RenderOptions p = o;
    p.integrate = Integrate::Passes;
    p.fused = true;
    p.accum.accum = AccumFormat::Fp64;
    p.schedule.samples = n;
    Renderer passes(device(), c.scene, p);
    const Image r = passes.render(c.frame);
    double sq = 0;
    worst = 0;
    for (std::size_t i = 0; i < e.pixels.size(); ++i) {
      const double dlt = double(r.pixels[i]) - double(e.pixels[i]);
      sq += dlt * dlt;
      worst = std::max(worst, std::fabs(dlt));
    }
    rms.push_back(std::sqrt(sq / double(e.pixels.size())));
  }
  EXPECT_LT(worst, 2e-3) << c.name;
  EXPECT_LT(rms.back(), 2e-4) << c.name;
  EXPECT_LT(rms.back(), rms.front() / 4) << c.name << ": " << rms.front() << " -> " << rms.back();
}

// The kernel and the C++ reference run the same arithmetic.
TEST_P(ExactScenes, KernelEqualsTheReference) {
  const SceneCase& c = GetParam();
  const auto h = parse_filter(c.filter);
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 4);
  const int channels = c.scene.channels;
  ExactIntegrator k(device(), c.scene, h, pattern, 0.0, channels);
  k.enqueue(c.frame);
  const std::vector<double> got = k.download_exact();
  ExactStats stats;
  const std::vector<double> want = reference_exact(c.scene, *h, pattern, {c.frame, 0.0}, channels, &stats);
  ASSERT_EQ(got.size(), want.size());
  double worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(got[i] - want[i]));
  EXPECT_LT(worst, 1e-12) << c.name;
  EXPECT_GT(stats.mean_events, 1.0) << c.name << ": the window should hold moving edges";
  EXPECT_EQ(k.exact_stats().max_events, stats.max_events) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Examples, ExactScenes, ::testing::ValuesIn(scene_cases()),
                         [](const auto& i) { return i.param.name; });

// A still scene: the filter integrates to 1 over one segment, so exact
// integration is the comb, here the double-precision reference pass (the
// float pass path may differ at a sample that lies within float rounding of
// an edge).
TEST_F(DeviceTest, ExactOfAStillSceneIsTheCombRender) {
  Scene s = load_scene(std::string(ACCUMCL_SOURCE_DIR) + "/tests/golden/mixed.json");
  for (SceneObject& o : s.objects) o.motion = Motion{};
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 4);
  for (const char* f : {"lanczos", "box", "catmull-rom"}) {
    ExactIntegrator k(device(), s, parse_filter(f), pattern, 0.0, s.channels);
    k.enqueue(3);
    const std::vector<double> e = k.download_exact();
    const std::vector<double> c = reference_pass(s, pattern, 3.0, 0, 0, s.channels);
    ASSERT_EQ(e.size(), c.size());
    double worst = 0;
    for (std::size_t i = 0; i < e.size(); ++i) worst = std::max(worst, std::fabs(e[i] - c[i]));
    EXPECT_LT(worst, 1e-12) << f;
    EXPECT_EQ(k.exact_stats().max_events, 1) << f << ": nothing moves, one segment";
  }
}

// Dense samples inside each segment between successive events `ev` (the
// first from t0), away from its ends by 1e-9 (segments narrower than
// `narrow`, events a rounding apart, weigh nothing): the reference renderer's
// colour is the same at all of them, so no change of colour lies between
// events.
::testing::AssertionResult constant_between_events(const Scene& s, double x, double y, double t0,
                                                   const std::vector<double>& ev, int* segments,
                                                   double narrow = 1e-8) {
  double a = t0;
  for (double b : ev) {
    ++*segments;
    double first = 0;
    for (int k = 1; k < 16 && b - a > narrow; ++k) {
      // off the segment's midpoint and its simple fractions, where a touch
      // (an instant on an edge, no change of colour) is likeliest
      const double t = a + 1e-9 + (b - a - 2e-9) * (k - 0.1180339887498949) / 16.0;
      const double got = reference_shade(s, x, y, t)[0];
      if (k == 1) first = got;
      if (got != first)
        return ::testing::AssertionFailure() << "point (" << x << ", " << y << ") segment [" << a
                                             << ", " << b << "] t " << t << ": " << got
                                             << " where t "
                                             << a + 1e-9 + (b - a - 2e-9) * 0.8819660112501051 / 16.0
                                             << " has " << first;
    }
    a = b;
  }
  return ::testing::AssertionSuccess();
}

// The crossing search on random polygons and motions: between successive
// events the reference renderer's colour does not change (dense sampling),
// and the midpoint's colour is what exact integration paints.
TEST(ExactEvents, NoColourChangeIsMissedOnRandomPolygonsAndMotions) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cases = 0, segments = 0, changed = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Vec2> pts;
    const int n = 3 + trial % 6;
    for (int i = 0; i < n; ++i) pts.push_back({6 * u(rng), 6 * u(rng)});
    Motion m;
    m.velocity = {3 * u(rng), 3 * u(rng)};
    m.acceleration = trial % 2 ? Vec2{2 * u(rng), 2 * u(rng)} : Vec2{};
    m.angular_velocity = trial % 3 ? 0.2 * u(rng) : 0.0;
    m.angular_acceleration = trial % 4 == 1 ? 0.1 * u(rng) : 0.0;
    SceneObject p = testing::polygon({8 + 2 * u(rng), 8 + 2 * u(rng)}, pts, m);
    p.angle = u(rng);
    const Scene s = testing::scene(16, 16, {p});
    for (int q = 0; q < 50; ++q, ++cases) {
      const double x = 8 + 7 * u(rng), y = 8 + 7 * u(rng);
      const double t0 = -1.5 + 0.1 * u(rng), t1 = 1.5 + 0.1 * u(rng);
      const std::vector<double> ev = reference_exact_events(s, x, y, t0, t1);
      ASSERT_FALSE(ev.empty());
      EXPECT_EQ(ev.back(), t1);
      ASSERT_TRUE(constant_between_events(s, x, y, t0, ev, &segments)) << "trial " << trial;
      if (reference_shade(s, x, y, t0)[0] != reference_shade(s, x, y, t1)[0]) {
        ++changed;  // a colour change: at least one event before t1
        ASSERT_GE(ev.size(), 2u) << "trial " << trial;
      }
    }
  }
  // a good part of the samples see the polygon's colour change (the
  // reference renderer's colours at t0 and t1, not the search's)
  EXPECT_GT(changed, cases / 10);
  RecordProperty("segments", segments);
}

// The same for every other object type, moving or at rest and turning (the
// closed-form paths of each type's edges included).
TEST(ExactEvents, NoColourChangeIsMissedForEveryObjectType) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Image img(5, 4, 2);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 7) / 7.0f;
  int segments = 0;
  int changed[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 1000; ++trial) {
    // the type from trial % 4, the motion from trial / 4: each type gets
    // each combination of velocity, acceleration, angular velocity and
    // angular acceleration (16, none included: at rest)
    Motion m;
    const int kind = (trial / 4) % 16;
    if (kind & 1) m.velocity = {4 * u(rng), 4 * u(rng)};
    if (kind & 2) m.acceleration = {3 * u(rng), 3 * u(rng)};
    if (kind & 4) m.angular_velocity = 0.3 * u(rng);
    if (kind & 8) m.angular_acceleration = 0.2 * u(rng);
    const Vec2 c{8 + 2 * u(rng), 8 + 2 * u(rng)};
    SceneObject o;
    switch (trial % 4) {
      case 0: o = testing::wheel(c, 7, 1 + trial % 7, 1 + std::fabs(2 * u(rng)), 1.5, 1.2, m); break;
      case 1: o = testing::star(c, 7, 3 + trial % 9, m); break;
      case 2: o = testing::fence(3 + std::fabs(3 * u(rng)), 0.5 + 0.4 * u(rng), c, m); break;
      default: o = testing::sprite(c, img, m); break;
    }
    o.angle = u(rng);
    const Scene s = testing::scene(16, 16, {o});
    for (int q = 0; q < 20; ++q) {
      const double x = 8 + 7 * u(rng), y = 8 + 7 * u(rng);
      const std::vector<double> ev = reference_exact_events(s, x, y, -1.5, 1.5);
      ASSERT_TRUE(constant_between_events(s, x, y, -1.5, ev, &segments))
          << o.type_name() << " trial " << trial;
      if (reference_shade(s, x, y, -1.5)[0] != reference_shade(s, x, y, 1.5)[0]) {
        ++changed[trial % 4];  // a colour change: at least one event before t1
        EXPECT_GE(ev.size(), 2u) << o.type_name() << " trial " << trial;
      }
    }
  }
  RecordProperty("segments", segments);
  // the scenes move: each type's colour changes over the window at some of
  // its 5000 samples (the reference renderer's colours, not the search's)
  for (int k = 0; k < 4; ++k) EXPECT_GT(changed[k], 250) << "type " << k;
}

// A star at constant velocity sweeps its rays itself (star_edge_sweep): the
// same check on random stars, points on either side of the centre's line of
// motion (the angle turns either way) and close to it (where it turns fast).
TEST(ExactEvents, NoColourChangeIsMissedByAStarsOwnSweep) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int segments = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Motion m;
    m.velocity = {8 * u(rng), 8 * u(rng)};
    SceneObject o = testing::star({8 + 2 * u(rng), 8 + 2 * u(rng)}, 7, 1 + trial % 40, m);
    o.angle = u(rng);
    const Scene s = testing::scene(16, 16, {o});
    for (int q = 0; q < 25; ++q) {
      double x = 8 + 7 * u(rng), y = 8 + 7 * u(rng);
      if (q % 5 == 0) {  // within 0.05 px of the line the centre moves along
        const double len = std::hypot(m.velocity.x, m.velocity.y), off = 0.05 * u(rng);
        x = o.position.x + 4 * u(rng) * m.velocity.x / len - off * m.velocity.y / len;
        y = o.position.y + 4 * u(rng) * m.velocity.y / len + off * m.velocity.x / len;
      }
      const std::vector<double> ev = reference_exact_events(s, x, y, -1.5, 1.5);
      ASSERT_TRUE(constant_between_events(s, x, y, -1.5, ev, &segments))
          << "trial " << trial << " spokes " << 1 + trial % 40;
    }
  }
  RecordProperty("segments", segments);
}

// A slat edge lies on the sample exactly as the window opens: the sweep
// passes that level (its root is the window's start) and follows the next
// ones, rather than taking the edge for one that crosses nothing more.
TEST(ExactEvents, AnEdgeOnTheSampleAsTheWindowOpensIsPassedNotFollowedToTheEnd) {
  // local x = 0.5 - (2 + 3t): 0 at t = -1/2, then the slats' edges -2 at
  // t = 1/6 and -4 at t = 5/6
  const Scene s = testing::scene(1, 1, {testing::fence(4, 0.5, {2, 0}, testing::velocity(3, 0))});
  std::vector<double> ev;
  for (double t : reference_exact_events(s, 0.5, 0.5, -0.5, 1.0))
    if (t > -0.5 + 1e-9) ev.push_back(t);  // a crossing a rounding after the start weighs nothing
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_NEAR(ev[0], 1.0 / 6, 1e-12);
  EXPECT_NEAR(ev[1], 5.0 / 6, 1e-12);
  EXPECT_EQ(ev[2], 1.0);
}

// The box filter's average of the scene's colour (channel 0) at (x, y) over
// [t0, t1] by brute force: the colour at the midpoints of n equal cells
// (reference_shade, no event search). A change of colour moves the average
// by at most 1/n in the cell that holds it, and each change between
// successive midpoints lies in one of their two cells, so with colours in
// [0, 1] the value is within 2 (changes + 1) / n of the truth (the + 1 for
// a change and its return hidden inside one cell); *changes is that count.
double dense_box(const Scene& s, double x, double y, double t0, double t1, int n, int* changes) {
  double sum = 0, prev = 0;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    const double c = reference_shade(s, x, y, t0 + (t1 - t0) * (i + 0.5) / n)[0];
    if (i > 0 && c != prev) ++k;
    prev = c;
    sum += c;
  }
  *changes = k;
  return sum / n;
}

// Pixel-centre sampling (one spatial sample, --spatial box:width=1
// --spatial-samples 1) of frame 0 under the box of width 1: every pixel's
// exact value against dense_box with n cells, within 2 (changes + 1)/n.
::testing::AssertionResult exact_equals_dense(const Scene& s, int n, int* checked = nullptr) {
  const auto h = parse_filter("box");
  const std::vector<double> got = reference_exact(s, *h, {{0, 0, 1}}, {0, 0.0}, 1);
  for (int py = 0; py < s.height; ++py)
    for (int px = 0; px < s.width; ++px) {
      int changes = 0;
      const double want = dense_box(s, px + 0.5, py + 0.5, -0.5, 0.5, n, &changes);
      const double e = got[static_cast<std::size_t>(py) * s.width + px];
      if (checked) ++*checked;
      if (!(std::fabs(e - want) <= 2.0 * (changes + 1.0) / n))
        return ::testing::AssertionFailure() << "pixel (" << px << ", " << py << "): exact " << e
                                             << ", dense " << want << " within "
                                             << 2.0 * (changes + 1.0) / n;
    }
  return ::testing::AssertionSuccess();
}

// A side through the centre a polygon turns about moves across a sample at
// exactly the largest rate its bound allows; the bracket around that crossing
// must not be dropped (it was, by a margin absolute where the side's length
// scales g: pixel (39, 37) came out 1.0).
TEST(ExactDegenerate, ACrossingAtTheBoundsLargestSlopeIsFound) {
  const Scene tri = parse_scene(
      R"({"width":64,"height":64,"objects":[{"type":"polygon","points":[[32,32],[60,36],[56,50]],)"
      R"("center":[32,32],"motion":{"angular_velocity":0.1}}]})");
  const auto box = parse_filter("box");
  const double got = reference_exact(tri, *box, {{0, 0, 1}}, {0, 0.0}, 1,
                                     nullptr, Rect{39, 37, 1, 1})[0];
  // Closed form: the sample (7.5, 5.5) from the vertex the triangle turns
  // about is inside once its polar angle, less 0.2 pi t, is below the side
  // from (0, 0) to (24, 18) (the side to (28, 4) and the far side stay clear).
  const double t_in = (std::atan2(5.5, 7.5) - std::atan2(18.0, 24.0)) / (2 * M_PI * 0.1);
  EXPECT_NEAR(got, 0.5 - t_in, 1e-9);
  EXPECT_NEAR(0.5 - t_in, 0.517, 1e-3);
  EXPECT_TRUE(exact_equals_dense(tri, 4000));
  // A bow-tie turning about its crossing: two sides through the centre.
  const Scene bow = parse_scene(
      R"({"width":24,"height":24,"objects":[{"type":"polygon","points":[[2,5],[22,19],[22,5],[2,19]],)"
      R"("center":[12,12],"motion":{"angular_velocity":0.1}}]})");
  EXPECT_TRUE(exact_equals_dense(bow, 4000));
}

// A sample on a ray of an accelerating star only at t = 0 (its velocity is
// zero then, so it touches the ray and turns back): the segment's colour is
// its interior's, not the touch's (pixel (12, 12) came out 0 for 1).
TEST(ExactDegenerate, ATouchAtOneInstantTakesTheInteriorsColour) {
  const Scene s = parse_scene(
      R"({"width":64,"height":64,"objects":[{"type":"star","center":[32,32],"radius":28,)"
      R"("spokes":12,"motion":{"acceleration":[3,1]}}]})");
  const auto box = parse_filter("box");
  const double got = reference_exact(s, *box, {{0, 0, 1}}, {0, 0.0}, 1, nullptr,
                                     Rect{12, 12, 1, 1})[0];
  int changes = 0;
  EXPECT_NEAR(got, dense_box(s, 12.5, 12.5, -0.5, 0.5, 100000, &changes), 1e-9);
  EXPECT_EQ(changes, 0);  // the brute force sees one colour throughout
  EXPECT_EQ(got, 1.0);
  EXPECT_TRUE(exact_equals_dense(s, 2000));
}

// A star's centre passing exactly through a sample: its polar angle jumps
// by half a turn then (pixel (16, 16) came out 0 for 0.5), and with an
// acceleration the distance to its rim touches a sample flatly (refused as
// crossing too often).
TEST(ExactDegenerate, AStarsCentreThroughASample) {
  const std::string head =
      R"({"width":32,"height":32,"objects":[{"type":"star","center":[16.5,16.5],"radius":8,)"
      R"("spokes":7,"angle":13,"motion":)";
  const Scene v = parse_scene(head + R"({"velocity":[3,4]}}]})");
  const auto box = parse_filter("box");
  const double got = reference_exact(v, *box, {{0, 0, 1}}, {0, 0.0}, 1, nullptr,
                                     Rect{16, 16, 1, 1})[0];
  EXPECT_NEAR(got, 0.5, 1e-12);  // half the window on each side of the centre
  EXPECT_TRUE(exact_equals_dense(v, 2000));
  for (const char* m : {R"({"acceleration":[0,2]}}]})", R"({"velocity":[3,4],"acceleration":[0,2]}}]})"}) {
    const Scene a = parse_scene(head + m);
    EXPECT_TRUE(exact_equals_dense(a, 2000)) << m;
  }
}

// The kernel runs the same arithmetic on the scenes above (pixel centres).
TEST_F(DeviceTest, ExactKernelEqualsTheReferenceOnDegenerateScenes) {
  const char* scenes[] = {
      R"({"width":64,"height":64,"objects":[{"type":"polygon","points":[[32,32],[60,36],[56,50]],)"
      R"("center":[32,32],"motion":{"angular_velocity":0.1}}]})",
      R"({"width":64,"height":64,"objects":[{"type":"star","center":[32,32],"radius":28,)"
      R"("spokes":12,"motion":{"acceleration":[3,1]}}]})",
      R"({"width":32,"height":32,"objects":[{"type":"star","center":[16.5,16.5],"radius":8,)"
      R"("spokes":7,"angle":13,"motion":{"velocity":[3,4],"acceleration":[0,2]}}]})"};
  const auto box = parse_filter("box");
  for (const char* text : scenes) {
    const Scene s = parse_scene(text);
    ExactIntegrator k(device(), s, box, {{0, 0, 1}}, 0.0, 1);
    k.enqueue(0);
    const std::vector<double> got = k.download_exact();
    const std::vector<double> want = reference_exact(s, *box, {{0, 0, 1}}, {0, 0.0}, 1);
    ASSERT_EQ(got.size(), want.size());
    double worst = 0;
    for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(got[i] - want[i]));
    EXPECT_LT(worst, 1e-12) << text;
  }
}

// An object's placement and motion, for messages.
std::string describe(const SceneObject& o) {
  std::ostringstream m;
  m.precision(17);
  m << "position (" << o.position.x << ", " << o.position.y << "), angle " << o.angle
    << " turns, velocity (" << o.motion.velocity.x << ", " << o.motion.velocity.y
    << "), acceleration (" << o.motion.acceleration.x << ", " << o.motion.acceleration.y
    << "), angular velocity " << o.motion.angular_velocity << ", angular acceleration "
    << o.motion.angular_acceleration;
  if (const auto* f = std::get_if<Fence>(&o.shape)) m << ", period " << f->period << ", duty " << f->duty;
  if (const auto* st = std::get_if<Star>(&o.shape)) m << ", spokes " << st->spokes;
  if (const auto* w = std::get_if<Wheel>(&o.shape))
    m << ", spokes " << w->spokes << ", spoke width " << w->spoke_width;
  if (const auto* p = std::get_if<Polygon>(&o.shape)) {
    m << ", points";
    m.precision(6);
    for (const Vec2& v : p->points) m << " (" << v.x << ", " << v.y << ")";
  }
  return m.str();
}

// Random scenes built to be degenerate, for every object type under every
// motion: samples placed on a feature of the object (a vertex, the centre it
// turns about, a ray, a spoke's side, a rim, a slat's edge, a texel corner
// or side, an edge's midpoint) at a time in the window (t = 0, the window's
// start, a dyadic time or a random one), polygons with sides through their
// centre and vertices on pixel centres, paths along a side (a velocity
// parallel to it) or tangent to a rim or a side (acceleration from rest on
// it), and pixel centres near the object. Each sample's exact value (box of
// width 1, frame 0) against dense_box's brute force over time, within
// 2 (changes + 1) / 128, and its events against dense sampling between them.
TEST(ExactDegenerate, RandomDegenerateScenesAgreeWithDenseTime) {
  std::mt19937_64 rng(2929);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };
  Image img(5, 4, 2);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 7) / 7.0f;
  const auto box = parse_filter("box");
  const int n = 128;
  int samples = 0, segments = 0, moved = 0;
  int per_type[5] = {0, 0, 0, 0, 0}, moved_type[5] = {0, 0, 0, 0, 0};
  for (int trial = 0; trial < 2700; ++trial) {
    const int type = trial % 5, motion = (trial / 5) % 6;
    // a path tangent to the features: velocity along local y (tangent to a
    // star's or wheel's circles at (r, 0)) or acceleration from rest across
    // an edge (it touches the edge at t = 0 and turns back)
    const bool tangent = pick(2) == 0;
    const Vec2 c{8.5 + pick(3), 8.5 + pick(3)};  // on a pixel centre
    SceneObject o;
    std::vector<Vec2> feats;  // in the object's frame
    Vec2 across{0, 1};        // the tangent motion's direction, in the object's frame
    switch (type) {
      case 0: {
        const double P = 2 + pick(4), duty = 0.25 * (1 + pick(3));
        o = testing::fence(P, duty, c);
        for (int m = -2; m <= 2; ++m)
          feats.push_back({m * P, 0.5 * pick(9)}), feats.push_back({m * P + duty * P, 0.0});
        across = {1, 0};
        break;
      }
      case 1: {
        // odd under a tangent motion, so that no ray lies along the y axis
        // (a path through the centre along a ray would stay on it)
        const int spokes = tangent ? 1 + 2 * pick(6) : 1 + pick(12);
        o = testing::star(c, 6, spokes);
        feats.push_back({0, 0});
        for (int k = 0; k < 2 * spokes; k += 1 + pick(3)) {
          const double r = k % 3 == 0 ? 6.0 : 0.5 * (1 + pick(11));
          feats.push_back({r * std::cos(M_PI * k / spokes), r * std::sin(M_PI * k / spokes)});
        }
        feats.push_back({6, 0});
        break;
      }
      case 2: {
        // under a tangent motion none along the y axis (a path along a
        // spoke's side would stay on it)
        const int all[7] = {1, 2, 3, 4, 5, 6, 7}, free[6] = {1, 2, 3, 5, 6, 7};
        const int spokes = tangent ? free[pick(6)] : all[pick(7)];
        const double w = 0.5 * (1 + pick(4));
        o = testing::wheel(c, 7, spokes, w, 1.5, 1.2);
        feats.push_back({0, 0});
        for (double r : {1.2, 5.5, 7.0, 3.0}) feats.push_back({r, 0}), feats.push_back({0, -r});
        for (int k = 0; k < spokes; ++k) {
          const double a = 2 * M_PI * k / spokes, r = 1 + pick(6);
          feats.push_back({r * std::cos(a) - 0.5 * w * std::sin(a), r * std::sin(a) + 0.5 * w * std::cos(a)});
        }
        break;
      }
      case 3: {
        std::vector<Vec2> pts;
        if (pick(2)) {  // a bow-tie: two sides through the centre it turns about
          const double a = 2 + pick(5), b = 1 + pick(static_cast<int>(a) - 1);  // b < a: not square
          pts = {{-a, -b}, {a, b}, {a, -b}, {-a, b}};
        } else {  // a vertex on the centre, the others on whole coordinates
          pts.push_back({0, 0});
          const int k = 2 + pick(4);
          for (int i = 0; i < k; ++i)
            pts.push_back({std::round(6 * std::cos(2 * M_PI * i / (k + 1) + 0.3)),
                           std::round(6 * std::sin(2 * M_PI * i / (k + 1) + 0.3))});
        }
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const Vec2 p = pts[i], q = pts[(i + 1) % pts.size()];
          feats.push_back(p);
          feats.push_back({0.5 * (p.x + q.x), 0.5 * (p.y + q.y)});
        }
        feats.push_back({0, 0});
        const double ex = pts[1].x - pts[0].x, ey = pts[1].y - pts[0].y, len = std::hypot(ex, ey);
        across = {-ey / len, ex / len};  // the normal of the first side
        o = testing::polygon(c, pts);
        break;
      }
      default: {
        o = testing::sprite(c, img);
        for (int i = 0; i <= 5; ++i)
          for (int j = 0; j <= 4; j += 2) feats.push_back({i - 2.5, j - 2.0});
        feats.push_back({0.5, -2.0});
        across = {0.6, 0.8};  // a grid corner touched, no grid line followed
        break;
      }
    }
    o.angle = pick(3) == 0 ? 0.25 * u(rng) : 0.0;
    const double ca = std::cos(2 * M_PI * o.angle), sa = std::sin(2 * M_PI * o.angle);
    const Vec2 dir{across.x * ca - across.y * sa, across.x * sa + across.y * ca};  // in the frame
    Motion& m = o.motion;
    const double sp = 1 + 3 * std::fabs(u(rng));
    switch (motion) {
      case 0:
        m.velocity = tangent && (type == 1 || type == 2) ? Vec2{sp * dir.x, sp * dir.y}
                                                         : Vec2{4 * u(rng), 4 * u(rng)};
        break;
      case 1: m.acceleration = tangent ? Vec2{sp * dir.x, sp * dir.y} : Vec2{3 * u(rng), 3 * u(rng)}; break;
      case 2: m.angular_velocity = 0.05 * (1 + pick(4)) * (pick(2) ? 1 : -1); break;
      case 3: m.angular_acceleration = 0.1 * (1 + pick(3)) * (pick(2) ? 1 : -1); break;
      case 4: m.velocity = {3 * u(rng), 3 * u(rng)}, m.angular_velocity = 0.1 * u(rng); break;
      default: m.acceleration = {3 * u(rng), 3 * u(rng)}, m.angular_acceleration = 0.2 * u(rng); break;
    }
    const Scene s = testing::scene(18, 18, {o});
    for (int q = 0; q < 40; ++q) {
      double x, y;
      if (q % 8 == 7) {  // a pixel centre near the object
        x = c.x - 5 + pick(11), y = c.y - 5 + pick(11);
      } else {  // a feature at time td
        const double times[4] = {0.0, -0.5, 0.125 * (pick(9) - 4), 0.5 * u(rng)};
        const double td = times[pick(4)];
        const Vec2 f = feats[static_cast<std::size_t>(pick(static_cast<int>(feats.size())))];
        // turning in place, a sample on a circle about the centre (a star's
        // rim, a wheel's rims) would stay on it: its side is rounding's
        const double r = std::hypot(f.x, f.y);
        if ((motion == 2 || motion == 3) && (type == 1 || type == 2) &&
            (std::fabs(r - 6.0) < 1e-9 || std::fabs(r - 1.2) < 1e-9 || std::fabs(r - 5.5) < 1e-9 ||
             std::fabs(r - 7.0) < 1e-9))
          continue;
        const Vec2 p = o.position_at(td);
        const double a = 2 * M_PI * o.angle_at(td);
        x = p.x + f.x * std::cos(a) - f.y * std::sin(a);
        y = p.y + f.x * std::sin(a) + f.y * std::cos(a);
      }
      double got = 0;
      try {
        got = reference_exact(s, *box, {{x - 0.5, y - 0.5, 1}}, {0, 0.0}, 1, nullptr,
                              Rect{0, 0, 1, 1})[0];
      } catch (const InputError& e) {
        FAIL() << o.type_name() << " trial " << trial << " motion " << motion << " at (" << x
               << ", " << y << "): " << e.what() << "; " << describe(o);
      }
      int changes = 0;
      const double want = dense_box(s, x, y, -0.5, 0.5, n, &changes);
      moved += changes > 0;
      moved_type[type] += changes > 0;
      ASSERT_LE(std::fabs(got - want), 2.0 * (changes + 1) / n)
          << o.type_name() << " trial " << trial << " motion " << motion << " at (" << x << ", "
          << y << "): exact " << got << ", dense " << want << "; " << describe(o);
      const std::vector<double> ev = reference_exact_events(s, x, y, -0.5, 0.5);
      // a touch is decided only where the sample is farther from the edge
      // than rounding (~1e-14 px): from rest a sample stays that close for
      // about 1e-7 frame, and a flat touch (on a slat's edge, on its normal
      // through the centre, as the fence starts turning: 1.4 t^4 px) for
      // 1e-4, where the reference renderer's colour flickers too: segments
      // narrower than 1e-3 are not checked
      ASSERT_TRUE(constant_between_events(s, x, y, -0.5, ev, &segments, 1e-3))
          << o.type_name() << " trial " << trial << " motion " << motion << ": " << describe(o);
      ++per_type[type];
      ++samples;
    }
  }
  RecordProperty("samples", samples);
  RecordProperty("segments", segments);
  // the scenes move: a good part of each type's samples see its colour change
  for (int k = 0; k < 5; ++k) EXPECT_GT(moved_type[k], per_type[k] / 4) << "type " << k;
  EXPECT_GE(samples, 100000);
}

// Inside the bound the events are enumerated (a fence at 500 slats per frame
// under the Gaussian crosses a sample about 3000 times); past it the render
// stops with InputError naming the object, never a wrong image.
TEST_F(DeviceTest, ExactEnumeratesThousandsOfEventsAndRefusesBeyondItsBound) {
  RenderOptions o;
  o.filter = parse_filter("gaussian");
  o.schedule.spatial = parse_filter("box:width=1");
  o.spatial_samples = 1;
  o.integrate = Integrate::Exact;
  Renderer fast(device(), testing::scene(2, 1, {testing::fence(16, 0.5, {}, testing::velocity(8000, 0))}), o);
  const Image img = fast.render(0);
  EXPECT_EQ(fast.integrator().last_stats().max_events, 3001);
  EXPECT_NEAR(img.pixels[0], 0.5, 1e-6);  // 500 slats per frame average to half
  Motion m = testing::velocity(200000, 0);
  m.angular_velocity = 0.001;  // turning: the bracketing search, about 100 visits per event
  Renderer slow(device(), testing::scene(1, 1, {testing::fence(16, 0.5, {}, m)}), o);
  try {
    slow.render(0);
    ADD_FAILURE() << "no error past the bound";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0] (fence)"), std::string::npos) << e.what();
  }
}

TEST_F(DeviceTest, ExactRefusesTheTBufferAndFused) {
  const Scene s = testing::scene(4, 4, {testing::fence(4, 0.5)});
  RenderOptions o;
  o.filter = parse_filter("box");
  o.integrate = Integrate::Exact;
  RenderOptions t = o;
  t.hardware = parse_hardware("tbuffer:4");
  EXPECT_THROW(Renderer r(device(), s, t), InputError);
  RenderOptions f = o;
  f.fused = true;
  EXPECT_THROW(Renderer r(device(), s, f), InputError);
}

// Shutter curves in exact mode: the kernel takes the curve's closed-form
// CDF (piecewise quadratic) as the reference does, and a curve that is the
// box gives the box's image bit for bit, with or without a shutter offset.
TEST_F(DeviceTest, ExactWithShutterCurves) {
  const Scene s = windowed("examples/wagon_wheel.json", 150, 60, 16, 16);
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 4);
  for (const char* spec : {"curve:points=0/0;0.25/1;1/0", "trapezoid:open=0.1,close=0.3,width=1.5"}) {
    const auto h = parse_filter(spec);
    ExactIntegrator k(device(), s, h, pattern, 0.25, s.channels);
    k.enqueue(3);
    const std::vector<double> got = k.download_exact();
    ExactStats stats;
    const std::vector<double> want = reference_exact(s, *h, pattern, {3, 0.25}, s.channels, &stats);
    ASSERT_EQ(got.size(), want.size());
    double worst = 0;
    for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(got[i] - want[i]));
    EXPECT_LT(worst, 1e-12) << spec;
    EXPECT_GT(stats.mean_events, 1.0) << spec;
  }
  for (double offset : {0.0, 0.5}) {
    RenderOptions o;
    o.schedule.spatial = parse_filter("gaussian:sigma=1");
    o.spatial_samples = 4;
    o.integrate = Integrate::Exact;
    o.schedule.shutter_offset = offset;
    o.filter = parse_filter("box");
    const Image box = Renderer(device(), s, o).render(3);
    o.filter = parse_filter("curve:points=-0.5/1;0.5/1");
    const Image curve = Renderer(device(), s, o).render(3);
    EXPECT_EQ(curve.pixels, box.pixels) << "offset " << offset;
  }
}

// Rolling shutter (--rolling-shutter D): row y is exposed D((y + 1/2)/H - 1/2)
// frames late. A vertical slat sliding at v px/frame then leans: each row's
// centroid of the blurred slat sits where the slat is at that row's time,
// x0 + w/2 + v (frame + D((y + 1/2)/H - 1/2)) under a symmetric box shutter.
TEST(ExactRollingShutter, AFenceLeansByVTimesD) {
  constexpr double P = 256, duty = 1.0 / 16, x0 = 20, v = 10;  // one slat, 16 px wide
  const Scene s = testing::scene(96, 32, {testing::fence(P, duty, {x0, 0}, testing::velocity(v, 0))});
  const auto h = parse_filter("box:width=0.5");
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 16);
  const std::int64_t frame = 1;
  for (double D : {0.0, 1.5, -0.75}) {
    SCOPED_TRACE("D = " + std::to_string(D));
    const std::vector<double> img = reference_exact(s, *h, pattern, {frame, 0.0, D}, 1);
    const testing::Lean l = testing::measure_lean(
        s.width, s.height, [&](int x, int y) { return img[static_cast<std::size_t>(y) * s.width + x]; },
        x0 + 0.5 * duty * P, v, double(frame), D);
    EXPECT_LT(l.worst, 0.02);                      // px, each row where geometry puts it
    EXPECT_NEAR(l.lean, v * D, 0.01 * v + 1e-9);  // the lean over the image: v D
  }
  // D = 0 is the global shutter bit for bit.
  EXPECT_EQ(reference_exact(s, *h, pattern, {frame, 0.0, 0.0}, 1), reference_exact(s, *h, pattern, {frame, 0.0}, 1));
}

// A still scene looks the same through any readout time (each row's window
// holds one constant colour, weighted by the whole filter).
TEST(ExactRollingShutter, AStillSceneIsUnchanged) {
  Scene s = load_scene(std::string(ACCUMCL_SOURCE_DIR) + "/tests/golden/mixed.json");
  for (SceneObject& o : s.objects) o.motion = Motion{};
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 4);
  const auto h = parse_filter("catmull-rom");
  const std::vector<double> global = reference_exact(s, *h, pattern, {2, 0.0}, s.channels);
  const std::vector<double> rolling = reference_exact(s, *h, pattern, {2, 0.0, 2.5}, s.channels);
  ASSERT_EQ(global.size(), rolling.size());
  double worst = 0;
  for (std::size_t i = 0; i < global.size(); ++i) worst = std::max(worst, std::fabs(global[i] - rolling[i]));
  EXPECT_LT(worst, 1e-12);
}

// The kernel shifts each row's window with the reference's arithmetic; with
// D = 0 the renderer's frames are those without the option, bit for bit.
TEST_F(DeviceTest, ExactRollingShutterKernelEqualsTheReference) {
  const Scene s = windowed("examples/wagon_wheel.json", 150, 60, 16, 16);
  const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), 4);
  const auto h = parse_filter("curve:points=0/0;0.25/1;1/0");
  ExactIntegrator k(device(), s, h, pattern, 0.25, s.channels, 0.8);
  k.enqueue(3);
  const std::vector<double> got = k.download_exact();
  const std::vector<double> want = reference_exact(s, *h, pattern, {3, 0.25, 0.8}, s.channels);
  const std::vector<double> global = reference_exact(s, *h, pattern, {3, 0.25}, s.channels);
  ASSERT_EQ(got.size(), want.size());
  double worst = 0, moved = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    worst = std::max(worst, std::fabs(got[i] - want[i]));
    moved = std::max(moved, std::fabs(want[i] - global[i]));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(moved, 0.05);  // the readout changed the picture
  RenderOptions o;
  o.filter = h;
  o.schedule.spatial = parse_filter("gaussian:sigma=1");
  o.spatial_samples = 4;
  o.integrate = Integrate::Exact;
  const Image plain = Renderer(device(), s, o).render(3);
  o.rolling_shutter = 0.0;
  EXPECT_EQ(Renderer(device(), s, o).render(3).pixels, plain.pixels);
  // NaN, infinity and readouts beyond the bound are refused, on every path.
  for (double bad : {std::nan(""), HUGE_VAL, 1e4}) {
    o.rolling_shutter = bad;
    EXPECT_THROW(Renderer(device(), s, o), InputError) << bad;
    o.integrate = Integrate::Passes;
    EXPECT_THROW(Renderer(device(), s, o), InputError) << bad;
    o.integrate = Integrate::Exact;
  }
}

// Two independent computations of a rolling shutter: the pass kernels (each
// record moved to its row's time in fp32) converge to exact integration (each
// row's window shifted, in double) as N grows, on the example scene.
TEST_F(DeviceTest, RollingShutterPassRendersConvergeToExact) {
  const Scene s = windowed("examples/rolling_shutter.json", 96, 20, 40, 48);
  RenderOptions o;
  o.filter = parse_filter("box:width=0.5");
  o.schedule.spatial = parse_filter("gaussian:sigma=1");
  o.spatial_samples = 4;
  o.integrate = Integrate::Exact;
  o.rolling_shutter = 1.0;
  const Image e = Renderer(device(), s, o).render(1);
  auto rms = [&](const Image& a) {
    double sq = 0, worst = 0;
    for (std::size_t i = 0; i < e.pixels.size(); ++i) {
      const double d = double(a.pixels[i]) - double(e.pixels[i]);
      sq += d * d;
      worst = std::max(worst, std::fabs(d));
    }
    return std::pair{std::sqrt(sq / double(e.pixels.size())), worst};
  };
  RenderOptions g = o;
  g.rolling_shutter = 0.0;
  EXPECT_GT(rms(Renderer(device(), s, g).render(1)).first, 0.02);  // the readout matters here
  std::vector<double> errors;
  double worst = 0;
  for (std::int64_t n : {256, 4096}) {
    RenderOptions p = o;
    p.integrate = Integrate::Passes;
    p.fused = true;
    p.accum.accum = AccumFormat::Fp64;
    p.schedule.samples = n;
    const auto [r, w] = rms(Renderer(device(), s, p).render(1));
    errors.push_back(r);
    worst = w;
  }
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(errors.back(), 2e-4);
  EXPECT_LT(errors.back(), errors.front() / 4) << errors.front() << " -> " << errors.back();
}

// The command: exact mode renders, reports events, notes what it ignores,
// and refuses what it cannot honour with exit 2 and one line.
TEST(ExactCli, RendersNotesAndRefuses) {
  const std::string dir = testing::temp_dir("exact_cli");
  const std::string scene = std::string(ACCUMCL_SOURCE_DIR) + "/examples/star.json";
  const std::string base = "render '" + scene + "' --spatial-samples 1 --integrate exact ";
  const auto ok = testing::run_cli(base + "--filter gaussian --samples 64 --accum snorm16 --out '" +
                                   dir + "/star.exr'");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("exact,"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("events per sample"), std::string::npos) << ok.out;
  EXPECT_NE(ok.err.find("ignores --samples, --accum"), std::string::npos) << ok.err;
  EXPECT_EQ(std::count(ok.err.begin(), ok.err.end(), '\n'), 1) << ok.err;
  EXPECT_EQ(read_image(dir + "/star.exr").width, 256);
  // --joint belongs to the pass paths: exact mode keeps the per-pixel pattern.
  const auto joint = testing::run_cli("render '" + scene + "' --integrate exact --joint --out '" +
                                      dir + "/joint.exr'");
  ASSERT_EQ(joint.status, 0) << joint.err;
  EXPECT_NE(joint.out.find("16 spatial samples per pixel"), std::string::npos) << joint.out;
  EXPECT_NE(joint.err.find("ignores --joint"), std::string::npos) << joint.err;
  for (const std::string& bad : {std::string("--fused"), std::string("--hardware tbuffer:4"),
                                 std::string("--integrate sideways")}) {
    const auto r = testing::run_cli(base + bad + " --out '" + dir + "/bad.exr'");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--integrate"), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.exr")) << bad;
  }
  // --rolling-shutter: finite and bounded, on the exact and the pass paths.
  const auto rolled = testing::run_cli(base + "--rolling-shutter 1 --out '" + dir + "/rolled.exr'");
  ASSERT_EQ(rolled.status, 0) << rolled.err;
  const auto passes = testing::run_cli("render '" + scene + "' --samples 4 --fused --rolling-shutter 1 --out '" +
                                       dir + "/passes.exr'");
  ASSERT_EQ(passes.status, 0) << passes.err;
  EXPECT_EQ(read_image(dir + "/passes.exr").width, 256);
  for (const std::string& bad : {std::string("--rolling-shutter nan"), std::string("--rolling-shutter inf"),
                                 std::string("--rolling-shutter 1e9"), std::string("--rolling-shutter x"),
                                 std::string("--rolling-shutter nan --integrate passes")}) {
    const auto r = testing::run_cli("render '" + scene + "' " + bad + " --out '" + dir + "/bad.exr'");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--rolling-shutter"), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.exr")) << bad;
  }
}

}  // namespace
}  // namespace accumcl
