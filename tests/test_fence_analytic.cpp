// The picket fence against analysis.
//
// A fence of period P and duty d moving at constant speed v px/frame, filtered
// continuously by an even spatial filter h_s (on x) and an even temporal
// filter h_t, has the closed form (c(k): the centre of a slat at frame k)
//   F(x, k) = d + sum_{n>=1} 2 sin(pi n d)/(pi n) H_s(n/P) H_t(n v/P) cos(2 pi n (x - c(k))/P).
// 1. Renders with many passes and spatial samples approach it (RMSE <= 2e-3
//    at N = 256, S = 256) for several speeds, filters, weightings and point
//    sets, and the error falls as N grows for every point set.
// 2. Each render equals, within fp32 rounding, the direct double-precision sum
//    over its own passes and spatial samples of the ideal square wave.
#include "scene_builder.hpp"
#include "accumcl/renderer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace accumcl {
namespace {

using testing::DeviceTest;

constexpr double kPi = std::numbers::pi;
// Not a whole number of pixels: pixel centres then meet the slat edges at
// many different phases (with P = 8 they would meet them at 4 only).
constexpr double kPeriod = 7.3;
constexpr double kDuty = 0.5;
constexpr double kX0 = 0.3;  // a slat's left edge at t = 0
constexpr std::int64_t kFrame = 3;

Scene fence_scene(double v, int width = 64, int height = 2) {
  return testing::scene(width, height, {testing::fence(kPeriod, kDuty, {kX0, 0.0}, testing::velocity(v, 0.0))});
}

// The closed form's coefficients a_n = 2 sin(pi n d)/(pi n) H_s(n/P) H_t(n v/P), n >= 1.
// With a spatial filter (the Gaussian truncated at 3 sigma, whose H_s falls
// as about 1.4e-3/f), terms past n = 400 add less than 3e-5 in all; without
// one the temporal box's sinc must carry the series (20000 terms, < 1e-4).
std::vector<double> coefficients(double v, const Filter* spatial, const Filter& temporal) {
  const int max_n = spatial ? 400 : 20000;
  std::vector<double> a{0.0};
  for (int n = 1; n <= max_n; ++n) {
    const double f = n / kPeriod;
    const double hs = spatial ? spatial->frequency_response(f) : 1.0;
    const double ht = temporal.is_comb() ? 1.0 : temporal.frequency_response(f * v);
    a.push_back(2.0 * std::sin(kPi * n * kDuty) / (kPi * n) * hs * ht);
    if (spatial && std::fabs(hs) < 1e-15) break;
  }
  return a;
}

// The closed form at pixel centre x of frame kFrame.
double closed_form(double x, double v, const std::vector<double>& a) {
  const double c = kX0 + v * static_cast<double>(kFrame) + 0.5 * kDuty * kPeriod;
  double sum = kDuty;
  for (std::size_t n = 1; n < a.size(); ++n)
    sum += a[n] * std::cos(2.0 * kPi * double(n) * (x - c) / kPeriod);
  return sum;
}

// The ideal square wave: 1 on a slat, 0 between.
double square_wave(double x, double t, double v) {
  const double s = x - (kX0 + v * t);
  const double m = s / kPeriod - std::floor(s / kPeriod);
  return m < kDuty ? 1.0 : 0.0;
}

struct Case {
  std::string filter;
  double slats_per_frame;
  Weighting weighting;
  PointSet points;
};

std::string name_of(const Case& c) {
  return c.filter + " @" + std::to_string(c.slats_per_frame) + " slats/frame, " +
         to_string(c.weighting) + ", " + to_string(c.points);
}

RenderOptions options_for(const Case& c, std::int64_t n, int s, const std::string& spatial,
                          std::uint64_t seed = 7) {
  RenderOptions o;
  o.filter = parse_filter(c.filter);
  o.schedule.samples = n;
  o.schedule.weighting = c.weighting;
  o.schedule.points = c.points;
  o.schedule.seed = seed;
  o.schedule.spatial = parse_filter(spatial);
  o.spatial_samples = s;
  o.accum.channels = 1;
  return o;
}

double rmse_vs_closed_form(const Image& img, double v, const Filter* spatial, const Filter& t) {
  const std::vector<double> a = coefficients(v, spatial, t);
  double e2 = 0;
  int count = 0;
  for (int j = 0; j < img.height; ++j)
    for (int i = 0; i < img.width; ++i) {
      const double d = img.at(i, j, 0) - closed_form(i + 0.5, v, a);
      e2 += d * d;
      ++count;
    }
  return std::sqrt(e2 / count);
}

class FenceAnalytic : public DeviceTest {};

TEST_F(FenceAnalytic, ConvergesToClosedFormAtN256) {
  const std::vector<Case> cases = {
      {"box:width=0.5", 0, Weighting::Weighted, PointSet::Grid},
      {"box:width=0.5", 1, Weighting::Weighted, PointSet::Grid},
      {"box:width=0.5", 2, Weighting::Importance, PointSet::Jitter},
      {"box:width=0.5", 3, Weighting::Importance, PointSet::Sobol},
      {"box:width=0.5", 5, Weighting::Weighted, PointSet::Sobol},
      {"box:width=1", 0.37, Weighting::Importance, PointSet::Grid},
      {"triangle", 0.61, Weighting::Weighted, PointSet::Jitter},
      {"gaussian", 0.8, Weighting::Importance, PointSet::Sobol},
      {"gaussian", 3, Weighting::Importance, PointSet::Grid},
      {"gaussian", 0.45, Weighting::Weighted, PointSet::Grid},
      {"catmull-rom", 0.45, Weighting::Weighted, PointSet::Grid},
      {"catmull-rom", 0.45, Weighting::Importance, PointSet::Grid},
      {"lanczos", 0.3, Weighting::Weighted, PointSet::Sobol},
  };
  const auto spatial = parse_filter("gaussian:sigma=1");
  for (const Case& c : cases) {
    const double v = c.slats_per_frame * kPeriod;
    Renderer r(device(), fence_scene(v), options_for(c, 256, 256, "gaussian:sigma=1"));
    const Image img = r.render(kFrame);
    const double e = rmse_vs_closed_form(img, v, spatial.get(), *parse_filter(c.filter));
    EXPECT_LE(e, 2e-3) << name_of(c);
    std::printf("  RMSE %.2e  %s\n", e, name_of(c).c_str());
  }
}

// Point sampling (one spatial sample at the pixel centre, H_s = 1): the only
// error left is the temporal one, which must fall as N grows, for every point
// set. The randomised point sets are judged by their RMS error over 4 seeds.
TEST_F(FenceAnalytic, ErrorFallsWithNForEveryPointSet) {
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol}) {
    for (Weighting w : {Weighting::Weighted, Weighting::Importance}) {
      const Case c{"box:width=1", 0.37, w, p};
      const double v = c.slats_per_frame * kPeriod;
      const auto temporal = parse_filter(c.filter);
      const int seeds = p == PointSet::Grid ? 1 : 4;
      double previous = 1e9;
      for (std::int64_t n : {4, 32, 256}) {
        double e2 = 0;
        for (int seed = 0; seed < seeds; ++seed) {
          Renderer r(device(), fence_scene(v), options_for(c, n, 1, "box:width=1", 100 + seed));
          const double e = rmse_vs_closed_form(r.render(kFrame), v, nullptr, *temporal);
          e2 += e * e / seeds;
        }
        const double e = std::sqrt(e2);
        EXPECT_LT(e, previous) << name_of(c) << " N=" << n;
        std::printf("  RMSE %.2e  N=%d %s\n", e, int(n), name_of(c).c_str());
        previous = e;
      }
      // The random point set converges as N^-1/2: about 0.4/16 at N = 256.
      EXPECT_LE(previous, p == PointSet::Random ? 0.05 : 2e-3) << name_of(c) << " N=256";
    }
  }
}

// The definition, evaluated independently of the kernels: the render's own
// passes (make_schedule) and spatial samples (make_spatial_pattern) applied to
// the ideal square wave, summed in double.
TEST_F(FenceAnalytic, EqualsDirectSumOverOwnSamples) {
  const std::vector<Case> cases = {
      {"box:width=0.5", 3, Weighting::Weighted, PointSet::Grid},
      {"gaussian", 1.3, Weighting::Importance, PointSet::Sobol},
      {"catmull-rom", 0.7, Weighting::Weighted, PointSet::Jitter},
      {"triangle", 2.2, Weighting::Importance, PointSet::Random},
  };
  for (const Case& c : cases) {
    for (int s : {1, 16, 64}) {
      const double v = c.slats_per_frame * kPeriod;
      Renderer r(device(), fence_scene(v), options_for(c, 64, s, "gaussian:sigma=1"));
      const Image img = r.render(kFrame);
      const Schedule sched = make_schedule(*parse_filter(c.filter), r.options().schedule, kFrame);
      const auto pattern = make_spatial_pattern(parse_filter("gaussian:sigma=1").get(), s);
      ASSERT_EQ(r.spatial_pattern().size(), pattern.size());
      double max_err = 0;
      for (int i = 0; i < img.width; ++i) {
        double sum = 0;
        for (const Pass& p : sched.passes) {
          double px = 0;
          for (const SpatialSample& q : pattern)
            px += q.weight * square_wave(i + 0.5 + p.dx + q.dx, kFrame + p.t, v);
          sum += p.weight * px;
        }
        for (int j = 0; j < img.height; ++j)
          max_err = std::max(max_err, std::fabs(img.at(i, j, 0) - sum));
      }
      // fp32 rounding of the weights and of 64 sums of 64 terms, and a sample
      // that falls within fp32 resolution of an edge (1/(64 s) each).
      EXPECT_LE(max_err, 1e-4) << name_of(c) << " S=" << s;
    }
  }
}

}  // namespace
}  // namespace accumcl
