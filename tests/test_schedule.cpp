// Sample schedules against their definitions (docs/schedules.md).
// Reference values come from the formulas written here: the filters' h(t) and
// a numerical CDF of |h| inverted by bisection, independent of the library's
// filters.
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/random.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/sobol.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <sstream>

namespace accumcl {
namespace {

using testing::run_cli;

// An analytic triangle of radius R, (1 - |t|/R)/R, with its exact CDF and
// inverse: a filter the tests control completely.
class Triangle final : public Filter {
 public:
  explicit Triangle(double r) : r_(r) {}
  std::string name() const override { return "test-triangle"; }
  std::string spec() const override { return "test-triangle:radius=" + std::to_string(r_); }
  double radius() const override { return r_; }
  double evaluate(double t) const override {
    return std::fabs(t) <= r_ ? (1 - std::fabs(t) / r_) / r_ : 0.0;
  }
  double integral() const override { return 1; }
  double abs_integral() const override { return 1; }
  double abs_cdf(double t) const override {
    if (t <= -r_) return 0;
    if (t >= r_) return 1;
    const double x = t / r_;
    return x < 0 ? 0.5 * (1 + x) * (1 + x) : 1 - 0.5 * (1 - x) * (1 - x);
  }
  double inverse_abs_cdf(double u) const override {
    return u < 0.5 ? r_ * (std::sqrt(2 * u) - 1) : r_ * (1 - std::sqrt(2 * (1 - u)));
  }
  double frequency_response(double) const override { return 0; }

 private:
  double r_;
};

// h = 3/2 on |t| < 1/2 and -1/2 on 1/2 <= |t| <= 1: integral 1, integral of |h| 2.
class Lobed final : public Filter {
 public:
  std::string name() const override { return "test-lobed"; }
  std::string spec() const override { return "test-lobed"; }
  double radius() const override { return 1; }
  double evaluate(double t) const override {
    const double a = std::fabs(t);
    return a < 0.5 ? 1.5 : (a <= 1 ? -0.5 : 0.0);
  }
  double integral() const override { return 1; }
  double abs_integral() const override { return 2; }
  double abs_cdf(double t) const override {
    if (t <= -1) return 0;
    if (t < -0.5) return 0.25 * (t + 1);
    if (t < 0.5) return 0.125 + 0.75 * (t + 0.5);
    if (t < 1) return 0.875 + 0.25 * (t - 0.5);
    return 1;
  }
  double inverse_abs_cdf(double u) const override {
    if (u < 0.125) return -1 + 4 * u;
    if (u < 0.875) return -0.5 + (u - 0.125) / 0.75;
    return 0.5 + 4 * (u - 0.875);
  }
  double frequency_response(double) const override { return 0; }
};

// A numerical CDF of |h| (composite Simpson with a break at each kink) and its
// inverse by bisection: the quantiles the importance grid must hit.
class Quantiles {
 public:
  Quantiles(std::function<double(double)> h, double r, std::vector<double> kinks)
      : h_(std::move(h)), r_(r), kinks_(std::move(kinks)) {
    total_ = integral(r_);
  }
  double cdf(double t) const { return integral(t) / total_; }
  double quantile(double u) const {
    double lo = -r_, hi = r_;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * r_; ++i) {
      const double mid = 0.5 * (lo + hi);
      (cdf(mid) < u ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

 private:
  double simpson(double a, double b) const {
    const int n = 400;
    const double step = (b - a) / n;
    // The ends are taken just inside, so a jump of h at a break is seen from the right side.
    double s = std::fabs(h_(std::nextafter(a, b))) + std::fabs(h_(std::nextafter(b, a)));
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * std::fabs(h_(a + i * step));
    return s * step / 3;
  }
  double integral(double t) const {
    double a = -r_, s = 0;
    for (double k : kinks_)
      if (k < t && k > a) s += simpson(a, k), a = k;
    return s + (t > a ? simpson(a, t) : 0.0);
  }
  std::function<double(double)> h_;
  double r_;
  std::vector<double> kinks_;
  double total_;
};

double triangle_h(double t, double r) { return std::fabs(t) <= r ? (1 - std::fabs(t) / r) / r : 0; }

// Sum of the weights in long double, compensated.
double weight_sum(const Schedule& s) {
  long double sum = 0, c = 0;
  for (const Pass& p : s.passes) {
    const long double y = p.weight - c, t = sum + y;
    c = (t - sum) - y;
    sum = t;
  }
  return static_cast<double>(sum);
}

ScheduleOptions opts(std::int64_t n, Weighting w, PointSet p) {
  ScheduleOptions o;
  o.samples = n;
  o.weighting = w;
  o.points = p;
  return o;
}

bool same(const Schedule& a, const Schedule& b) {
  if (a.passes.size() != b.passes.size()) return false;
  for (std::size_t i = 0; i < a.passes.size(); ++i) {
    const Pass &x = a.passes[i], &y = b.passes[i];
    if (std::memcmp(&x.t, &y.t, sizeof(double)) || std::memcmp(&x.weight, &y.weight, sizeof(double)) ||
        std::memcmp(&x.dx, &y.dx, sizeof(double)) || std::memcmp(&x.dy, &y.dy, sizeof(double)))
      return false;
  }
  return true;
}

// --- definitions --------------------------------------------------------

TEST(Schedule, WeightedGridIsTheMidpointRule) {
  for (double r : {0.5, 1.0, 3.0}) {
    const Triangle tri(r);
    for (std::int64_t n : {1, 2, 7, 64}) {
      const Schedule s = make_schedule(tri, opts(n, Weighting::Weighted, PointSet::Grid), 0);
      ASSERT_EQ(s.passes.size(), static_cast<std::size_t>(n));
      double hsum = 0;
      for (std::int64_t i = 0; i < n; ++i) hsum += triangle_h(-r + 2 * r * (i + 0.5) / n, r);
      for (std::int64_t i = 0; i < n; ++i) {
        const double t = -r + 2 * r * (i + 0.5) / n;
        EXPECT_NEAR(s.passes[i].t, t, 1e-15 * r) << "n " << n << " i " << i;
        EXPECT_NEAR(s.passes[i].weight, triangle_h(t, r) / hsum, 1e-15);
        EXPECT_EQ(s.passes[i].dx, 0.0);
        EXPECT_EQ(s.passes[i].dy, 0.0);
      }
      EXPECT_NEAR(weight_sum(s), 1.0, 1e-15);
    }
  }
}

TEST(Schedule, ImportanceGridTimesAreTheQuantilesOfAbsH) {
  const double r = 2;
  const Triangle tri(r);
  const Quantiles q([r](double t) { return triangle_h(t, r); }, r, {0.0});
  for (std::int64_t n : {1, 4, 33}) {
    const Schedule s = make_schedule(tri, opts(n, Weighting::Importance, PointSet::Grid), 0);
    ASSERT_EQ(s.passes.size(), static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) {
      EXPECT_NEAR(s.passes[i].t, q.quantile((i + 0.5) / n), 1e-12) << "n " << n << " i " << i;
      EXPECT_EQ(s.passes[i].weight, 1.0 / n);  // a non-negative filter: every w = 1/N
    }
  }
}

TEST(Schedule, ImportanceWeightsCarryTheSignOfH) {
  const Lobed lobed;
  const auto h = [](double t) { const double a = std::fabs(t); return a < 0.5 ? 1.5 : (a <= 1 ? -0.5 : 0.0); };
  const Quantiles q(h, 1, {-0.5, 0.5});
  const std::int64_t n = 16;
  ScheduleOptions o = opts(n, Weighting::Importance, PointSet::Grid);
  const Schedule sum = make_schedule(lobed, o, 0);
  o.normalize = Normalize::Exact;
  const Schedule exact = make_schedule(lobed, o, 0);
  double ssum = 0;
  std::vector<double> sign(n);
  for (std::int64_t i = 0; i < n; ++i) {
    const double t = q.quantile((i + 0.5) / n);
    EXPECT_NEAR(sum.passes[i].t, t, 1e-12);
    sign[i] = h(t) < 0 ? -1 : 1;
    ssum += sign[i];
  }
  EXPECT_EQ(ssum, 8.0);  // 2 of 16 quantiles in each outer lobe (mass 1/8 each): 12 - 4
  for (std::int64_t i = 0; i < n; ++i) {
    EXPECT_DOUBLE_EQ(sum.passes[i].weight, sign[i] / ssum);
    EXPECT_DOUBLE_EQ(exact.passes[i].weight, sign[i] * 2.0 / n);  // s_i * integral|h| / N
  }
  EXPECT_NEAR(weight_sum(sum), 1.0, 1e-15);
}

TEST(Schedule, ExactWeightedWeightsAreTheMonteCarloEstimator) {
  const double r = 1.5;
  const Triangle tri(r);
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol}) {
    ScheduleOptions o = opts(40, Weighting::Weighted, p);
    o.normalize = Normalize::Exact;
    o.seed = 99;
    const Schedule s = make_schedule(tri, o, 3);
    for (const Pass& pass : s.passes) {
      EXPECT_GE(pass.t, -r);
      EXPECT_LE(pass.t, r);
      EXPECT_NEAR(pass.weight, 2 * r * triangle_h(pass.t, r) / 40, 1e-15) << to_string(p);
    }
  }
}

TEST(Schedule, ExactWeightsAreUnbiased) {
  // E[sum_i w_i g(t_i)] = integral of h g for the randomised point sets. With
  // g = cos(pi t): the triangle (R = 1) gives (sin(pi/2)/(pi/2))^2 = 4/pi^2 and
  // the lobed filter 1.5 * 2/pi - 0.5 * 2 * (-1/pi) = 4/pi. Jointly, with the
  // lobed filter in x and y, the expectation is the product.
  const Triangle tri(1);
  const Lobed lobed;
  const auto g = [](double t) { return std::cos(std::numbers::pi * t); };
  struct Case {
    const Filter* f;
    double expected;
  };
  for (const Case& c : {Case{&tri, 4 / (std::numbers::pi * std::numbers::pi)}, Case{&lobed, 4 / std::numbers::pi}})
    for (Weighting w : {Weighting::Weighted, Weighting::Importance})
      for (PointSet p : {PointSet::Jitter, PointSet::Random, PointSet::Sobol})
        for (bool joint : {false, true}) {
          ScheduleOptions o = opts(8, w, p);
          o.normalize = Normalize::Exact;
          o.joint = joint;
          o.spatial = std::make_shared<Lobed>();
          o.seed = 2024;
          const int frames = 3000;
          double mean = 0, m2 = 0;
          for (int k = 0; k < frames; ++k) {
            double est = 0;
            for (const Pass& pass : make_schedule(*c.f, o, k).passes)
              est += pass.weight * g(pass.t) * (joint ? g(pass.dx) * g(pass.dy) : 1.0);
            const double d = est - mean;
            mean += d / (k + 1);
            m2 += d * (est - mean);
          }
          const double se = std::sqrt(m2 / (frames - 1) / frames);
          const double expected = c.expected * (joint ? 16 / (std::numbers::pi * std::numbers::pi) : 1.0);
          EXPECT_NEAR(mean, expected, 5 * se + 1e-12)
              << c.f->name() << " " << to_string(w) << " " << to_string(p) << (joint ? " joint" : "");
        }
}

TEST(Schedule, JitterPutsOneTimeInEachStratum) {
  const double r = 1;
  const Triangle tri(r);
  const std::int64_t n = 50;
  const Schedule s = make_schedule(tri, opts(n, Weighting::Weighted, PointSet::Jitter), 0);
  for (std::int64_t i = 0; i < n; ++i) {
    const double u = (s.passes[i].t + r) / (2 * r);
    EXPECT_GE(u, i / double(n) - 1e-15);
    EXPECT_LE(u, (i + 1) / double(n) + 1e-15);
  }
}

TEST(Schedule, SobolTimesAreStratifiedForPowersOfTwo) {
  const double r = 1;
  const Triangle tri(r);
  for (Scramble sc : {Scramble::Owen, Scramble::DigitalShift})
    for (int k : {0, 3, 6, 10}) {
      const std::int64_t n = std::int64_t{1} << k;
      ScheduleOptions o = opts(n, Weighting::Weighted, PointSet::Sobol);
      o.scramble = sc;
      o.seed = 5;
      const Schedule s = make_schedule(tri, o, 2);
      std::vector<double> u;
      for (const Pass& p : s.passes) u.push_back((p.t + r) / (2 * r));
      std::sort(u.begin(), u.end());
      for (std::int64_t i = 0; i < n; ++i) {
        EXPECT_GE(u[i], i / double(n) - 1e-15) << to_string(sc) << " k " << k;
        EXPECT_LE(u[i], (i + 1) / double(n) + 1e-15) << to_string(sc) << " k " << k;
      }
    }
}

TEST(Schedule, JointDrawsSpatialOffsetsThroughTheSpatialInverseCdf) {
  const Triangle tri(1);
  const auto spatial = std::make_shared<Triangle>(1.5);
  const std::int64_t n = 64;
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol}) {
    ScheduleOptions o = opts(n, Weighting::Importance, p);
    o.joint = true;
    o.spatial = spatial;
    o.seed = 11;
    const Schedule s = make_schedule(tri, o, 0);
    ASSERT_EQ(s.passes.size(), static_cast<std::size_t>(n));
    std::vector<double> fx, fy;
    for (const Pass& pass : s.passes) {
      EXPECT_LE(std::fabs(pass.dx), 1.5);
      EXPECT_LE(std::fabs(pass.dy), 1.5);
      EXPECT_EQ(pass.weight, 1.0 / n);
      fx.push_back(spatial->abs_cdf(pass.dx) * n);
      fy.push_back(spatial->abs_cdf(pass.dy) * n);
    }
    // x and y are drawn from different dimensions, not the same numbers.
    EXPECT_NE(fx, fy) << to_string(p);
    if (p == PointSet::Random) continue;
    // grid, jitter and sobol put one offset in each of n strata per axis (the
    // grid at the stratum's midpoint; a Latin hypercube for jitter; a
    // (0,1)-sequence for sobol with n = 2^6).
    std::sort(fx.begin(), fx.end());
    std::sort(fy.begin(), fy.end());
    for (std::int64_t i = 0; i < n; ++i) {
      if (p == PointSet::Grid) {
        EXPECT_NEAR(fx[i], i + 0.5, 1e-9);
        EXPECT_NEAR(fy[i], i + 0.5, 1e-9);
        continue;
      }
      EXPECT_GE(fx[i], i - 1e-9) << to_string(p);
      EXPECT_LE(fx[i], i + 1 + 1e-9) << to_string(p);
      EXPECT_GE(fy[i], i - 1e-9) << to_string(p);
      EXPECT_LE(fy[i], i + 1 + 1e-9) << to_string(p);
    }
  }
}

TEST(Schedule, JointWeightsIncludeTheSpatialSignAndArea) {
  const Triangle tri(1);
  ScheduleOptions o = opts(32, Weighting::Weighted, PointSet::Random);
  o.joint = true;
  o.spatial = std::make_shared<Lobed>();
  o.normalize = Normalize::Exact;
  const Schedule s = make_schedule(tri, o, 0);
  const auto h = [](double t) { const double a = std::fabs(t); return a < 0.5 ? 1.5 : (a <= 1 ? -0.5 : 0.0); };
  int negative = 0;
  for (const Pass& p : s.passes) {
    const double sx = h(p.dx) < 0 ? -1 : 1, sy = h(p.dy) < 0 ? -1 : 1;
    negative += sx * sy < 0;
    EXPECT_NEAR(p.weight, 2 * triangle_h(p.t, 1) * 2 * 2 * sx * sy / 32, 1e-15);
  }
  EXPECT_GT(negative, 0);
}

TEST(Schedule, ShutterOffsetShiftsEveryTime) {
  const Triangle tri(0.5);
  ScheduleOptions o = opts(8, Weighting::Importance, PointSet::Grid);
  const Schedule centred = make_schedule(tri, o, 0);
  o.shutter_offset = 0.5;
  const Schedule shifted = make_schedule(tri, o, 0);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(shifted.passes[i].t, centred.passes[i].t + 0.5);
    EXPECT_EQ(shifted.passes[i].weight, centred.passes[i].weight);
  }
}

// --- reproducibility ------------------------------------------------------

TEST(Schedule, ReplayingOneFrameGivesTheSameSchedule) {
  const Triangle tri(1);
  const auto spatial = std::make_shared<Triangle>(1.5);
  for (PointSet p : {PointSet::Jitter, PointSet::Random, PointSet::Sobol})
    for (Scramble sc : {Scramble::Owen, Scramble::DigitalShift})
      for (bool joint : {false, true}) {
        if (p != PointSet::Sobol && sc == Scramble::DigitalShift) continue;
        ScheduleOptions o = opts(24, Weighting::Weighted, p);
        o.scramble = sc;
        o.joint = joint;
        o.spatial = spatial;
        o.seed = 0xfeedull;
        std::vector<Schedule> in_order;
        for (std::int64_t k = 0; k <= 6; ++k) in_order.push_back(make_schedule(tri, o, k));
        const std::string what = to_string(p) + (joint ? " joint " : " ") + std::to_string(int(sc));
        EXPECT_TRUE(same(make_schedule(tri, o, 6), in_order[6])) << what;
        EXPECT_TRUE(same(make_schedule(tri, o, 3), in_order[3])) << what;
        // Frames differ from each other, and seeds change them.
        EXPECT_FALSE(same(in_order[5], in_order[6])) << what;
        ScheduleOptions other = o;
        other.seed = 0xfeefull;
        EXPECT_FALSE(same(make_schedule(tri, other, 6), in_order[6])) << what;
      }
}

TEST(Schedule, GridIsTheSameEveryFrame) {
  const Triangle tri(1);
  const ScheduleOptions o = opts(9, Weighting::Importance, PointSet::Grid);
  EXPECT_TRUE(same(make_schedule(tri, o, 0), make_schedule(tri, o, 17)));
}

// --- edges ------------------------------------------------------------------

TEST(Schedule, OneSample) {
  const Triangle tri(1);
  for (Weighting w : {Weighting::Weighted, Weighting::Importance}) {
    const Schedule s = make_schedule(tri, opts(1, w, PointSet::Grid), 0);
    ASSERT_EQ(s.passes.size(), 1u);
    EXPECT_NEAR(s.passes[0].t, 0.0, 1e-15);  // the midpoint and the median
    EXPECT_EQ(s.passes[0].weight, 1.0);
  }
  const Schedule r = make_schedule(tri, opts(1, Weighting::Weighted, PointSet::Random), 4);
  ASSERT_EQ(r.passes.size(), 1u);
  EXPECT_EQ(r.passes[0].weight, 1.0);
}

TEST(Schedule, AMillionSamplesInBoundedTimeAndMemory) {
  const Triangle tri(1);
  const std::int64_t n = 1'000'000;
  const auto spatial = std::make_shared<Triangle>(1.5);
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
    for (Weighting w : {Weighting::Weighted, Weighting::Importance}) {
      ScheduleOptions o = opts(n, w, p);
      o.joint = p == PointSet::Sobol || p == PointSet::Jitter;
      o.spatial = spatial;
      const auto start = std::chrono::steady_clock::now();
      const Schedule s = make_schedule(tri, o, 1);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ASSERT_EQ(s.passes.size(), static_cast<std::size_t>(n));
      EXPECT_EQ(s.passes.capacity(), static_cast<std::size_t>(n));  // O(N) memory
      EXPECT_NEAR(weight_sum(s), 1.0, 1e-12) << to_string(p) << " " << to_string(w);
      // Linear time: under 0.5 s each on an idle 2-core machine; the bound is
      // loose for a loaded one and still catches anything quadratic.
      EXPECT_LT(seconds, 10.0) << to_string(p) << " " << to_string(w);
    }
}

TEST(Schedule, RejectsBadOptions) {
  const Triangle tri(1);
  EXPECT_THROW(make_schedule(tri, opts(0, Weighting::Weighted, PointSet::Grid), 0), InputError);
  EXPECT_THROW(make_schedule(tri, opts(-3, Weighting::Weighted, PointSet::Grid), 0), InputError);
  EXPECT_THROW(make_schedule(tri, opts(kMaxSamples + 1, Weighting::Weighted, PointSet::Grid), 0), InputError);
  ScheduleOptions o = opts(4, Weighting::Weighted, PointSet::Grid);
  o.shutter_offset = std::nan("");
  EXPECT_THROW(make_schedule(tri, o, 0), InputError);
  o.shutter_offset = 0;
  o.joint = true;  // no spatial filter
  EXPECT_THROW(make_schedule(tri, o, 0), InputError);
}

TEST(Schedule, WeightsThatCancelAreRefusedUnderSum) {
  // Weighted grid N = 2 on the lobed filter: t = +-0.5, h = -0.5 each, sum -1:
  // a negative sum is still normalised (Σw = 1).
  const Lobed lobed;
  const Schedule s = make_schedule(lobed, opts(2, Weighting::Weighted, PointSet::Grid), 0);
  EXPECT_NEAR(weight_sum(s), 1.0, 1e-15);
  // h = 1 on |t| < 1/2, -1 outside: the grid N = 4 (t = +-0.25, +-0.75) sums
  // to exactly 0, which "sum" cannot normalise; "exact" can.
  class Cancel final : public Filter {
   public:
    std::string name() const override { return "cancel"; }
    std::string spec() const override { return "cancel"; }
    double radius() const override { return 1; }
    double evaluate(double t) const override { return std::fabs(t) < 0.5 ? 1.0 : -1.0; }
    double integral() const override { return 0; }
    double abs_integral() const override { return 2; }
    double abs_cdf(double t) const override { return (t + 1) / 2; }
    double inverse_abs_cdf(double u) const override { return 2 * u - 1; }
    double frequency_response(double) const override { return 0; }
  } cancel;
  EXPECT_THROW(make_schedule(cancel, opts(4, Weighting::Weighted, PointSet::Grid), 0), InputError);
  ScheduleOptions o = opts(4, Weighting::Weighted, PointSet::Grid);
  o.normalize = Normalize::Exact;
  const Schedule e = make_schedule(cancel, o, 0);
  EXPECT_EQ(e.passes[0].weight, -2.0 / 4);  // 2R h(t) / N
  EXPECT_EQ(e.passes[1].weight, 2.0 / 4);
}

TEST(Schedule, ParsersAcceptTheirWordsAndNameBadOnes) {
  EXPECT_EQ(parse_weighting("weighted"), Weighting::Weighted);
  EXPECT_EQ(parse_weighting("importance"), Weighting::Importance);
  EXPECT_EQ(parse_points("grid"), PointSet::Grid);
  EXPECT_EQ(parse_points("jitter"), PointSet::Jitter);
  EXPECT_EQ(parse_points("random"), PointSet::Random);
  EXPECT_EQ(parse_points("sobol"), PointSet::Sobol);
  EXPECT_EQ(parse_normalize("sum"), Normalize::Sum);
  EXPECT_EQ(parse_normalize("exact"), Normalize::Exact);
  EXPECT_EQ(parse_scramble("owen"), Scramble::Owen);
  EXPECT_EQ(parse_scramble("shift"), Scramble::DigitalShift);
  for (Weighting w : {Weighting::Weighted, Weighting::Importance}) EXPECT_EQ(parse_weighting(to_string(w)), w);
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
    EXPECT_EQ(parse_points(to_string(p)), p);
  try {
    parse_points("halton");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("halton"), std::string::npos);
  }
  EXPECT_THROW(parse_weighting("Weighted "), InputError);
  EXPECT_THROW(parse_normalize(""), InputError);
  EXPECT_THROW(parse_scramble("xor"), InputError);
}

// --- with the library's filters ----------------------------------------------

TEST(ScheduleWithFilters, GaussianImportanceGridHitsTheQuantiles) {
  const auto g = parse_filter("gaussian:sigma=0.5");
  const double sigma = 0.5, r = 1.5;
  const Quantiles q([&](double t) { return std::fabs(t) <= r ? std::exp(-t * t / (2 * sigma * sigma)) : 0.0; }, r, {});
  const std::int64_t n = 32;
  const Schedule s = make_schedule(*g, opts(n, Weighting::Importance, PointSet::Grid), 0);
  for (std::int64_t i = 0; i < n; ++i) {
    EXPECT_NEAR(s.passes[i].t, q.quantile((i + 0.5) / n), 1e-6) << i;  // docs/schedules.md: 1e-6 in t
    EXPECT_EQ(s.passes[i].weight, 1.0 / n);
  }
}

// A shutter curve that describes a box or a triangle gives that filter's
// schedule bit for bit, for every weighting, point set and offset (its
// arithmetic is the same where the weights are 1; docs/filters.md).
TEST(ScheduleWithFilters, ShutterCurvesEqualBoxAndTriangle) {
  const std::pair<const char*, const char*> cases[] = {{"curve:points=-0.5/1;0.5/1", "box"},
                                                       {"curve:points=-0.15/1;0.15/1", "box:width=0.3"},
                                                       {"trapezoid:width=0.3", "box:width=0.3"},
                                                       {"curve:points=-1/0;0/1;1/0", "triangle"},
                                                       {"trapezoid:open=0.5,close=0.5,width=2", "triangle"}};
  for (const auto& [curve, filter] : cases)
    for (Weighting w : {Weighting::Weighted, Weighting::Importance})
      for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Sobol})
        for (double offset : {0.0, 0.5, -0.25}) {
          SCOPED_TRACE(std::string(curve) + " vs " + filter + ", offset " + std::to_string(offset));
          ScheduleOptions o = opts(33, w, p);
          o.shutter_offset = offset;
          EXPECT_TRUE(same(make_schedule(*parse_filter(curve), o, 7), make_schedule(*parse_filter(filter), o, 7)));
        }
}

// An asymmetric curve (a shutter opening at the frame, ramping up for a
// quarter frame and closing over three quarters): the weighted grid spreads
// over its support [0, 1], the importance grid hits its quantiles.
TEST(ScheduleWithFilters, AsymmetricCurveSamplesItsSupport) {
  const auto c = parse_filter("curve:points=0/0;0.25/1;1/0");
  auto h = [](double t) { return t < 0 || t > 1 ? 0.0 : (t < 0.25 ? 8 * t : 2 * (1 - t) / 0.75); };
  const std::int64_t n = 16;
  const Schedule weighted = make_schedule(*c, opts(n, Weighting::Weighted, PointSet::Grid), 0);
  double total = 0;
  for (std::int64_t i = 0; i < n; ++i) total += h((i + 0.5) / n);
  for (std::int64_t i = 0; i < n; ++i) {
    EXPECT_NEAR(weighted.passes[i].t, (i + 0.5) / n, 1e-15) << i;
    EXPECT_NEAR(weighted.passes[i].weight, h((i + 0.5) / n) / total, 1e-15) << i;
  }
  const Quantiles q(h, 1.0, {0.0, 0.25});
  ScheduleOptions o = opts(n, Weighting::Importance, PointSet::Grid);
  o.shutter_offset = -0.5;  // centred on the frame instead: every time 1/2 earlier
  const Schedule importance = make_schedule(*c, o, 0);
  for (std::int64_t i = 0; i < n; ++i) {
    EXPECT_NEAR(importance.passes[i].t, q.quantile((i + 0.5) / n) - 0.5, 1e-9) << i;
    EXPECT_EQ(importance.passes[i].weight, 1.0 / n);
  }
}

TEST(ScheduleWithFilters, TinySigmaIsTheComb) {
  std::string note;
  const auto g = parse_filter("gaussian:sigma=1e-9", &note);
  const Schedule s = make_schedule(*g, opts(16, Weighting::Importance, PointSet::Sobol), 0);
  ASSERT_EQ(s.passes.size(), 1u);
  EXPECT_EQ(s.passes[0].t, 0.0);
  EXPECT_EQ(s.passes[0].weight, 1.0);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NE(s.notes[0].find("--samples 16 ignored"), std::string::npos);
}

TEST(ScheduleWithFilters, RadiusOfAThousandFrames) {
  const double r = 1000;
  const auto f = parse_filter("triangle:radius=1000");
  const std::int64_t n = 100;
  const Schedule w = make_schedule(*f, opts(n, Weighting::Weighted, PointSet::Grid), 0);
  double hsum = 0;
  for (std::int64_t i = 0; i < n; ++i) hsum += triangle_h(-r + 2 * r * (i + 0.5) / n, r);
  for (std::int64_t i = 0; i < n; ++i) {
    const double t = -r + 2 * r * (i + 0.5) / n;
    EXPECT_NEAR(w.passes[i].t, t, 1e-12 * r);
    EXPECT_NEAR(w.passes[i].weight, triangle_h(t, r) / hsum, 1e-14);
  }
  const Quantiles q([r](double t) { return triangle_h(t, r); }, r, {0.0});
  const Schedule imp = make_schedule(*f, opts(n, Weighting::Importance, PointSet::Grid), 0);
  for (std::int64_t i = 0; i < n; ++i) EXPECT_NEAR(imp.passes[i].t, q.quantile((i + 0.5) / n), 1e-6 * r);
  const auto g = parse_filter("gaussian:sigma=300,radius=1000");
  const Schedule gs = make_schedule(*g, opts(n, Weighting::Importance, PointSet::Sobol), 0);
  for (const Pass& p : gs.passes) EXPECT_LE(std::fabs(p.t), r);
  EXPECT_NEAR(weight_sum(gs), 1.0, 1e-14);
}

TEST(ScheduleWithFilters, AMillionGaussianImportanceSamples) {
  const auto g = parse_filter("gaussian:sigma=0.5");
  const ScheduleOptions o = opts(1'000'000, Weighting::Importance, PointSet::Sobol);
  const auto start = std::chrono::steady_clock::now();
  const Schedule s = make_schedule(*g, o, 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NEAR(weight_sum(s), 1.0, 1e-12);
  for (const Pass& p : s.passes) ASSERT_LE(std::fabs(p.t), 1.5);
  EXPECT_LT(seconds, 10.0);  // linear; see AMillionSamplesInBoundedTimeAndMemory
}

// --- the lens (3D scenes whose camera has an aperture) -----------------------

constexpr double kPi = std::numbers::pi;

// The concentric map's inverse, from its definition (accumcl/schedule.hpp):
// the radius is the square's max(|a|, |b|), and within each octant of the
// disk the angle is linear in b/a (or a/b). Returns (u, v).
std::array<double, 2> square_of_disk(double x, double y) {
  const double rho = std::hypot(x, y);
  if (rho == 0) return {0.5, 0.5};
  double theta = std::atan2(y, x);
  if (theta < -kPi / 4) theta += 2 * kPi;  // into [-pi/4, 7pi/4)
  double a, b;
  if (theta < kPi / 4) {  // r = a > 0, phi = theta
    a = rho;
    b = a * theta / (kPi / 4);
  } else if (theta < 3 * kPi / 4) {  // r = b > 0, phi = theta
    b = rho;
    a = b * (kPi / 2 - theta) / (kPi / 4);
  } else if (theta < 5 * kPi / 4) {  // r = a < 0, phi = theta - pi
    a = -rho;
    b = a * (theta - kPi) / (kPi / 4);
  } else {  // r = b < 0, phi = theta - pi
    b = -rho;
    a = b * (kPi / 2 - (theta - kPi)) / (kPi / 4);
  }
  return {(a + 1) / 2, (b + 1) / 2};
}

// The ranks of the radical inverses phi_b(0 .. n-1), by brute force.
std::vector<std::uint32_t> radical_ranks(std::uint32_t n, unsigned base) {
  std::vector<double> phi(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    double f = 1.0 / base, r = 0;
    for (std::uint32_t k = i; k > 0; k /= base, f /= base) r += (k % base) * f;
    phi[i] = r;
  }
  std::vector<std::uint32_t> rank(n);
  for (std::uint32_t i = 0; i < n; ++i)
    rank[i] = static_cast<std::uint32_t>(std::count_if(phi.begin(), phi.end(), [&](double p) { return p < phi[i]; }));
  return rank;
}

ScheduleOptions lens_opts(std::int64_t n, Weighting w, PointSet p, bool joint) {
  ScheduleOptions o = opts(n, w, p);
  o.seed = 11;
  o.joint = joint;
  o.spatial = parse_filter("gaussian:sigma=0.7");
  o.lens = true;
  return o;
}

TEST(ScheduleLens, TheMapTakesSquareRingsOntoDiskRingsAndEdgesOntoTheCircle) {
  // Its fixed points of the definition: centre, edge midpoints, corners.
  const auto c = concentric_disk(0.5, 0.5);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  const double cases[][4] = {{1, 0.5, 1, 0}, {0.5, 1, 0, 1}, {0, 0.5, -1, 0}, {0.5, 0, 0, -1},
                             {1, 1, std::sqrt(0.5), std::sqrt(0.5)}, {0, 0, -std::sqrt(0.5), -std::sqrt(0.5)}};
  for (const auto& k : cases) {
    const auto p = concentric_disk(k[0], k[1]);
    EXPECT_NEAR(p[0], k[2], 1e-15) << k[0] << "," << k[1];
    EXPECT_NEAR(p[1], k[3], 1e-15) << k[0] << "," << k[1];
  }
  // Everywhere: radius max(|a|, |b|), and the inverse of the definition gives (u, v) back.
  for (int i = 0; i < 1000; ++i) {
    const double u = std::fmod(0.1234567 + i * 0.6180339887498949, 1.0);
    const double v = std::fmod(0.7654321 + i * 0.7548776662466927, 1.0);
    const auto p = concentric_disk(u, v);
    EXPECT_NEAR(std::hypot(p[0], p[1]), std::max(std::fabs(2 * u - 1), std::fabs(2 * v - 1)), 1e-15);
    const auto back = square_of_disk(p[0], p[1]);
    EXPECT_NEAR(back[0], u, 1e-13);
    EXPECT_NEAR(back[1], v, 1e-13);
  }
}

// Area preservation: the centres of a 256 x 256 grid of the square, mapped,
// fill rings of radii j/4 and 8 sectors (offset by pi/8 so that no centre
// lies on a sector's edge) in exact proportion to their areas: the ring of
// radii j/4 and (j+1)/4 is the image of a square ring of the grid's cells.
TEST(ScheduleLens, TheMapOfAStratifiedGridIsAreaPreserving) {
  const int k = 256, rings = 4, sectors = 8;
  std::vector<std::int64_t> exact(rings * sectors), equal(8 * sectors);
  auto sector = [&](double x, double y) {
    double th = std::atan2(y, x) - kPi / 8;
    if (th < 0) th += 2 * kPi;
    return std::min(sectors - 1, static_cast<int>(th / (2 * kPi / sectors)));
  };
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const auto p = concentric_disk((i + 0.5) / k, (j + 0.5) / k);
      const double r = std::hypot(p[0], p[1]);
      ASSERT_LE(r, 1.0);
      ++exact[std::min(rings - 1, static_cast<int>(r * rings)) * sectors + sector(p[0], p[1])];
      ++equal[std::min(7, static_cast<int>(r * r * 8)) * sectors + sector(p[0], p[1])];
    }
  for (int ring = 0; ring < rings; ++ring)
    for (int s = 0; s < sectors; ++s) {
      // (area of the ring / pi) / sectors of the k^2 points.
      const std::int64_t want = std::int64_t{k} * k * ((ring + 1) * (ring + 1) - ring * ring) / (rings * rings * sectors);
      EXPECT_EQ(exact[ring * sectors + s], want) << "ring " << ring << " sector " << s;
    }
  // Eight rings of equal area: equal counts, k^2/64 = 1024 each, up to the
  // grid's cells that the two circles of a ring cut in its sector (a circle of
  // radius rho is the square ring of half-side rho, which crosses rho k / 2
  // cells in each eighth): the discretisation, not the map.
  for (int ring = 0; ring < 8; ++ring) {
    const double bound = (std::sqrt(ring / 8.0) + std::sqrt((ring + 1) / 8.0)) * k / 2;
    for (int s = 0; s < sectors; ++s) {
      EXPECT_LE(std::abs(equal[ring * sectors + s] - 1024), bound) << "ring " << ring << " sector " << s;
      EXPECT_LE(std::abs(equal[ring * sectors + s] - equal[ring * sectors]), 1) << "ring " << ring;  // 8-fold symmetry
    }
  }
}

TEST(ScheduleLens, LensPointsLieInTheUnitDisk) {
  const Triangle tri(1);
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
    for (bool joint : {false, true})
      for (Weighting w : {Weighting::Weighted, Weighting::Importance}) {
        const Schedule s = make_schedule(tri, lens_opts(333, w, p, joint), 4);
        double most = 0;
        bool off_centre = false;
        for (const Pass& q : s.passes) {
          most = std::max(most, q.lu * q.lu + q.lv * q.lv);
          off_centre = off_centre || q.lu != 0 || q.lv != 0;
        }
        EXPECT_LE(most, 1 + 4e-16) << to_string(p) << " joint " << joint;
        EXPECT_GT(most, 0.9) << to_string(p) << " joint " << joint;  // the whole disk, not a dot
        EXPECT_TRUE(off_centre);
      }
}

// The lens takes the last two dimensions: t (and x, y) and the weights are
// those drawn without it, bit for bit, for every point set, weighting,
// normalisation and scramble; without it lu = lv = 0.
TEST(ScheduleLens, TheLensLeavesTheOtherCoordinatesAsTheyWere) {
  const auto lobed = std::make_shared<Lobed>();
  for (PointSet p : {PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol})
    for (bool joint : {false, true})
      for (Weighting w : {Weighting::Weighted, Weighting::Importance})
        for (Normalize nz : {Normalize::Sum, Normalize::Exact})
          for (Scramble sc : {Scramble::Owen, Scramble::DigitalShift}) {
            ScheduleOptions with = lens_opts(64, w, p, joint);
            with.normalize = nz;
            with.scramble = sc;
            with.spatial = lobed;
            ScheduleOptions without = with;
            without.lens = false;
            const Schedule a = make_schedule(Triangle(1.5), without, 9), b = make_schedule(Triangle(1.5), with, 9);
            ASSERT_EQ(a.passes.size(), b.passes.size());
            for (std::size_t i = 0; i < a.passes.size(); ++i) {
              EXPECT_EQ(a.passes[i].t, b.passes[i].t);
              EXPECT_EQ(a.passes[i].weight, b.passes[i].weight);
              EXPECT_EQ(a.passes[i].dx, b.passes[i].dx);
              EXPECT_EQ(a.passes[i].dy, b.passes[i].dy);
              EXPECT_EQ(a.passes[i].lu, 0.0);
              EXPECT_EQ(a.passes[i].lv, 0.0);
            }
          }
}

// Every coordinate from the keys docs/schedules.md gives, with the lens and
// without it (then lu = lv = 0 and the rest as before): random t from
// counter 0, x, y from 1, 2, the lens from 1, 2 (no --joint) or 5, 6
// (--joint); Sobol' point dimension d scrambled by the key of
// (seed, frame, pass 0xffffffff, dimension d). A box filter keeps the
// arithmetic exact: t = -1/2 + u.
TEST(ScheduleLens, CoordinatesComeFromTheDocumentedCounters) {
  const auto box = parse_filter("box");
  const auto spatial = parse_filter("box:width=2");  // dx = -1 + 2u
  const std::uint64_t seed = 21;
  const std::int64_t frame = -4;
  for (bool lens : {false, true})
  for (bool joint : {false, true}) {
    ScheduleOptions o = lens_opts(40, Weighting::Weighted, PointSet::Random, joint);
    o.seed = seed;
    o.spatial = spatial;
    o.lens = lens;
    const Schedule s = make_schedule(*box, o, frame);
    const std::uint32_t lens0 = joint ? 5 : 1;
    for (std::uint32_t i = 0; i < 40; ++i) {
      const Pass& p = s.passes[i];
      EXPECT_NEAR(p.t, -0.5 + uniform01(seed, frame, i, 0), 1e-15);
      if (joint) {
        EXPECT_NEAR(p.dx, -1 + 2 * uniform01(seed, frame, i, 1), 1e-15);
        EXPECT_NEAR(p.dy, -1 + 2 * uniform01(seed, frame, i, 2), 1e-15);
      }
      if (!lens) {
        EXPECT_EQ(p.lu, 0.0);
        EXPECT_EQ(p.lv, 0.0);
        continue;
      }
      const auto uv = square_of_disk(p.lu, p.lv);
      EXPECT_NEAR(uv[0], uniform01(seed, frame, i, lens0), 1e-12) << "joint " << joint << " pass " << i;
      EXPECT_NEAR(uv[1], uniform01(seed, frame, i, lens0 + 1), 1e-12) << "joint " << joint << " pass " << i;
    }
    o.points = PointSet::Sobol;
    const Schedule q = make_schedule(*box, o, frame);
    auto key = [&](std::uint32_t d) {
      const auto w = philox_words(seed, frame, 0xffffffffu, d);
      return (std::uint64_t{w[1]} << 32) | w[0];
    };
    const int l0 = joint ? 3 : 1;
    for (std::uint32_t i = 0; i < 40; ++i) {
      const Pass& p = q.passes[i];
      EXPECT_NEAR(p.t, -0.5 + sobol_owen(i, 0, key(0)), 1e-15);
      if (joint) {
        EXPECT_NEAR(p.dx, -1 + 2 * sobol_owen(i, 1, key(1)), 1e-15);
        EXPECT_NEAR(p.dy, -1 + 2 * sobol_owen(i, 2, key(2)), 1e-15);
      }
      if (!lens) {
        EXPECT_EQ(p.lu, 0.0);
        EXPECT_EQ(p.lv, 0.0);
        continue;
      }
      const auto uv = square_of_disk(p.lu, p.lv);
      EXPECT_NEAR(uv[0], sobol_owen(i, l0, key(l0)), 1e-12) << "joint " << joint << " pass " << i;
      EXPECT_NEAR(uv[1], sobol_owen(i, l0 + 1, key(l0 + 1)), 1e-12) << "joint " << joint << " pass " << i;
    }
  }
}

// grid: each lens axis takes every midpoint (k + 1/2)/N once, in the order of
// the radical inverses in bases 2, 3 (without --joint, as x, y would) or 5, 7
// (with it); jitter: a Latin hypercube, one point in each of the N strata of
// each lens axis.
TEST(ScheduleLens, GridAndJitterStratifyEachLensAxis) {
  const Triangle tri(1);
  const std::uint32_t n = 30;
  for (bool joint : {false, true}) {
    const Schedule g = make_schedule(tri, lens_opts(n, Weighting::Weighted, PointSet::Grid, joint), 0);
    const auto ru = radical_ranks(n, joint ? 5 : 2), rv = radical_ranks(n, joint ? 7 : 3);
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto uv = square_of_disk(g.passes[i].lu, g.passes[i].lv);
      EXPECT_NEAR(uv[0], (ru[i] + 0.5) / n, 1e-12) << "joint " << joint << " pass " << i;
      EXPECT_NEAR(uv[1], (rv[i] + 0.5) / n, 1e-12) << "joint " << joint << " pass " << i;
    }
    for (std::int64_t frame : {0, 1, 2}) {
      const Schedule j = make_schedule(tri, lens_opts(n, Weighting::Weighted, PointSet::Jitter, joint), frame);
      std::vector<int> hits_u(n), hits_v(n);
      for (const Pass& p : j.passes) {
        const auto uv = square_of_disk(p.lu, p.lv);
        ++hits_u[std::min<std::uint32_t>(n - 1, static_cast<std::uint32_t>(uv[0] * n))];
        ++hits_v[std::min<std::uint32_t>(n - 1, static_cast<std::uint32_t>(uv[1] * n))];
      }
      for (std::uint32_t k = 0; k < n; ++k) {
        EXPECT_EQ(hits_u[k], 1) << "joint " << joint << " frame " << frame << " stratum " << k;
        EXPECT_EQ(hits_v[k], 1) << "joint " << joint << " frame " << frame << " stratum " << k;
      }
    }
  }
}

// --joint with the lens: one 5D Sobol' point per pass. Each of its five
// one-dimensional projections is a (0, 1)-sequence, so N = 4096 points put
// exactly 64 in each of 64 equal strata of t, x, y, u and v; on the disk the
// lens is uniform (r^2 and the angle in 16 bins each within 4 sigma of N/16).
TEST(ScheduleLens, JointFiveDimensionalDrawHasUniformMarginals) {
  const auto box = parse_filter("box");
  const int n = 4096, bins = 64;
  ScheduleOptions o = lens_opts(n, Weighting::Importance, PointSet::Sobol, true);
  o.spatial = parse_filter("box:width=2");
  const Schedule s = make_schedule(*box, o, 7);
  std::vector<std::array<int, 5>> hits(bins, std::array<int, 5>{});
  std::vector<int> r2(16), angle(16);
  for (const Pass& p : s.passes) {
    const auto uv = square_of_disk(p.lu, p.lv);
    const double u[5] = {p.t + 0.5, (p.dx + 1) / 2, (p.dy + 1) / 2, uv[0], uv[1]};
    for (int d = 0; d < 5; ++d) ++hits[std::min(bins - 1, static_cast<int>(u[d] * bins))][d];
    ++r2[std::min(15, static_cast<int>((p.lu * p.lu + p.lv * p.lv) * 16))];
    ++angle[std::min(15, static_cast<int>((std::atan2(p.lv, p.lu) + kPi) / (2 * kPi) * 16))];
    EXPECT_EQ(p.weight, 1.0 / n);
  }
  for (int b = 0; b < bins; ++b)
    for (int d = 0; d < 5; ++d) EXPECT_EQ(hits[b][d], n / bins) << "dimension " << d << " bin " << b;
  const double sigma = std::sqrt(n * (1.0 / 16) * (15.0 / 16));
  for (int b = 0; b < 16; ++b) {
    EXPECT_LE(std::fabs(r2[b] - n / 16.0), 4 * sigma) << "r^2 bin " << b;
    EXPECT_LE(std::fabs(angle[b] - n / 16.0), 4 * sigma) << "angle bin " << b;
  }
  // And not one point copied into two dimensions: the lens is not x, y.
  int same = 0;
  for (const Pass& p : s.passes) same += square_of_disk(p.lu, p.lv)[0] == (p.dx + 1) / 2;
  EXPECT_EQ(same, 0);
}

// The comb with a lens: depth of field without motion blur, N passes at the
// one instant (the shutter offset), each through its own point of the lens.
TEST(ScheduleLens, TheCombWithALensIsNPassesAtOneInstant) {
  const auto comb = parse_filter("comb");
  ScheduleOptions o = lens_opts(8, Weighting::Weighted, PointSet::Grid, false);
  o.shutter_offset = 0.25;
  for (Normalize nz : {Normalize::Sum, Normalize::Exact}) {
    o.normalize = nz;
    const Schedule s = make_schedule(*comb, o, 0);
    ASSERT_EQ(s.passes.size(), 8u);
    EXPECT_TRUE(s.notes.empty());
    for (std::size_t i = 0; i < 8; ++i) {
      EXPECT_EQ(s.passes[i].t, 0.25);
      EXPECT_EQ(s.passes[i].weight, 1.0 / 8);
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_FALSE(s.passes[i].lu == s.passes[j].lu && s.passes[i].lv == s.passes[j].lv);
    }
  }
  o.lens = false;
  EXPECT_EQ(make_schedule(*comb, o, 0).passes.size(), 1u);
}

TEST(ScheduleLens, ATableIsReturnedAsItIsInEveryFrame) {
  auto table = std::make_shared<std::vector<Pass>>(
      std::vector<Pass>{{-0.25, 0.5, 0.125, -0.375, 0, 0}, {0.25, 0.5, -0.125, 0.375, 0, 0}});
  ScheduleOptions o = opts(99, Weighting::Importance, PointSet::Random);
  o.table = table;
  for (std::int64_t frame : {0, 5, -7}) {
    const Schedule s = make_schedule(*parse_filter("gaussian"), o, frame);
    ASSERT_EQ(s.passes.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(s.passes[i].t, (*table)[i].t);
      EXPECT_EQ(s.passes[i].weight, (*table)[i].weight);
      EXPECT_EQ(s.passes[i].dx, (*table)[i].dx);
      EXPECT_EQ(s.passes[i].dy, (*table)[i].dy);
    }
    EXPECT_TRUE(s.notes.empty());
  }
  // A lens the table does not use, and lens columns the scene does not use, get a note.
  o.lens = true;
  ASSERT_EQ(make_schedule(*parse_filter("box"), o, 0).notes.size(), 1u);
  (*table)[1].lu = 0.5;
  o.lens = false;
  const Schedule unused = make_schedule(*parse_filter("box"), o, 0);
  ASSERT_EQ(unused.notes.size(), 1u);
  EXPECT_NE(unused.notes[0].find("lu, lv are unused"), std::string::npos);
}

// --- the command ------------------------------------------------------------

std::vector<std::vector<double>> parse_csv(const std::string& out, std::string* header) {
  std::istringstream in(out);
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

TEST(ScheduleCli, PrintsTheCsvOfTheDefinition) {
  const auto r = run_cli("schedule --filter triangle:radius=1 --samples 8");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(r.out, &header);
  EXPECT_EQ(header, "index,t,weight,dx,dy");
  ASSERT_EQ(rows.size(), 8u);
  double hsum = 0;
  for (int i = 0; i < 8; ++i) hsum += triangle_h(-1 + 2 * (i + 0.5) / 8, 1);
  for (int i = 0; i < 8; ++i) {
    ASSERT_EQ(rows[i].size(), 5u);
    EXPECT_EQ(rows[i][0], i);
    EXPECT_NEAR(rows[i][1], -1 + 2 * (i + 0.5) / 8, 1e-15);
    EXPECT_NEAR(rows[i][2], triangle_h(rows[i][1], 1) / hsum, 1e-15);
    EXPECT_EQ(rows[i][3], 0.0);
    EXPECT_EQ(rows[i][4], 0.0);
  }
}

TEST(ScheduleCli, SeventeenDigitsRoundTrip) {
  const auto r = run_cli("schedule --filter gaussian --samples 5 --weighting importance --points random --seed 3 --frame 2");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(r.out, &header);
  ScheduleOptions o = opts(5, Weighting::Importance, PointSet::Random);
  o.seed = 3;
  const Schedule s = make_schedule(*parse_filter("gaussian"), o, 2);
  ASSERT_EQ(rows.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(rows[i][1], s.passes[i].t);
    EXPECT_EQ(rows[i][2], s.passes[i].weight);
  }
}

TEST(ScheduleCli, FramesAreReproducibleAndDiffer) {
  const std::string base = "schedule --filter box --samples 6 --points jitter --seed 7 --joint";
  const auto a = run_cli(base + " --frame 4"), b = run_cli(base + " --frame 4"), c = run_cli(base + " --frame 5");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  std::string header;
  const auto rows = parse_csv(a.out, &header);
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& row : rows) {
    EXPECT_NE(row[3], 0.0);  // joint: gaussian:sigma=1 offsets
    EXPECT_LE(std::fabs(row[3]), 3.0);
    EXPECT_LE(std::fabs(row[4]), 3.0);
  }
}

// --samples is a count (decimal digits: 1e3 is refused since issue 29, as
// ACCUMCL_MAX_ALLOC_BYTES refuses it; tests/test_counts.cpp); --frame may be negative.
TEST(ScheduleCli, TakesDecimalSamplesAndNegativeFrames) {
  const auto refused = run_cli("schedule --filter box --samples 1e3 --points random --frame -3");
  EXPECT_EQ(refused.status, 2) << refused.err;
  const auto r = run_cli("schedule --filter box --samples 1000 --points random --frame -3");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(r.out, &header);
  ASSERT_EQ(rows.size(), 1000u);
  ScheduleOptions o = opts(1000, Weighting::Weighted, PointSet::Random);
  const Schedule s = make_schedule(*parse_filter("box"), o, -3);
  EXPECT_EQ(rows[999][1], s.passes[999].t);
}

TEST(ScheduleCli, LensPrintsTheLuLvColumns) {
  const auto r = run_cli("schedule --filter gaussian --samples 9 --points sobol --seed 4 --frame 3 --joint --lens");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(r.out, &header);
  EXPECT_EQ(header, "index,t,weight,dx,dy,lu,lv");
  ScheduleOptions o = opts(9, Weighting::Weighted, PointSet::Sobol);
  o.seed = 4;
  o.joint = true;
  o.spatial = parse_filter(kDefaultSpatialFilter);
  o.lens = true;
  const Schedule s = make_schedule(*parse_filter("gaussian"), o, 3);
  ASSERT_EQ(rows.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    ASSERT_EQ(rows[i].size(), 7u);
    EXPECT_EQ(rows[i][1], s.passes[i].t);
    EXPECT_EQ(rows[i][3], s.passes[i].dx);
    EXPECT_EQ(rows[i][5], s.passes[i].lu);
    EXPECT_EQ(rows[i][6], s.passes[i].lv);
    EXPECT_LE(rows[i][5] * rows[i][5] + rows[i][6] * rows[i][6], 1 + 4e-16);
  }
  // Without --lens the columns stay the five they were, and t, weight, dx, dy
  // are the same numbers.
  const auto plain = run_cli("schedule --filter gaussian --samples 9 --points sobol --seed 4 --frame 3 --joint");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto five = parse_csv(plain.out, &header);
  EXPECT_EQ(header, "index,t,weight,dx,dy");
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 5; ++c) EXPECT_EQ(five[i][c], rows[i][c]) << "row " << i << " column " << c;
}

TEST(ScheduleCli, CombIsOnePassWithANote) {
  const auto r = run_cli("schedule --filter gaussian:sigma=0 --samples 9");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const auto rows = parse_csv(r.out, &header);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0][1], 0.0);
  EXPECT_EQ(rows[0][2], 1.0);
  EXPECT_NE(r.err.find("note"), std::string::npos) << r.err;
}

TEST(ScheduleCli, BadOptionsExitTwoWithOneLine) {
  const char* bad[] = {
      "schedule --samples 4",  // no --filter
      "schedule --filter box --samples 0",
      "schedule --filter box --samples -3",
      "schedule --filter box --samples 2.5",
      "schedule --filter box --samples 4 --weighting heavy",
      "schedule --filter box --samples 4 --points halton",
      "schedule --filter box --samples 4 --seed -1",
      "schedule --filter box --samples 4 --shutter-offset nan",
      "schedule --filter nosuch --samples 4",
      "schedule --filter gaussian:sigma=nan --samples 4",
      "schedule --filter box --samples 4 --joint --spatial gaussian:sigma=nan",
      "schedule --filter box --samples 4 --spatial-samples 0",
      "schedule --filter box --samples 4 --joint --spatial-samples 4",  // joint point-samples
  };
  for (const char* args : bad) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  const auto nan = run_cli("schedule --filter gaussian:sigma=nan --samples 4");
  EXPECT_NE(nan.err.find("sigma=nan"), std::string::npos) << nan.err;
  const auto samples = run_cli("schedule --filter box --samples 0");
  EXPECT_NE(samples.err.find("--samples"), std::string::npos) << samples.err;
}

}  // namespace
}  // namespace accumcl
