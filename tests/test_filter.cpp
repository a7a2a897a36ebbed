// Temporal filters against their definitions: integrals and frequency
// responses against adaptive quadrature written here, closed forms where the
// maths gives one, the inverse CDF by round trip, parsing, and the command.
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

namespace accumcl {
// How GoogleTest names a registry entry (found by argument-dependent lookup).
void PrintTo(const FilterKind& k, std::ostream* os) { *os << k.name; }
}  // namespace accumcl

namespace {

using accumcl::Filter;
using accumcl::InputError;
using accumcl::parse_filter;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------
// Adaptive Simpson with Richardson extrapolation (Lyness), independent of the
// library's Gauss-Legendre code. The interval is cut at `cuts` (kinks of the
// integrand known from the definition) and into 64 starting pieces.

double simpson_step(const std::function<double(double)>& f, double a, double b, double fa, double fm,
                    double fb, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15.0 * tol) return left + right + delta / 15.0;
  return simpson_step(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1) +
         simpson_step(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1);
}

double quad(const std::function<double(double)>& f, double a, double b, double tol = 1e-13,
            std::vector<double> cuts = {}) {
  std::vector<double> pts{a};
  for (double c : cuts)
    if (c > a && c < b) pts.push_back(c);
  pts.push_back(b);
  std::sort(pts.begin(), pts.end());
  double total = 0.0;
  const int pieces = 64;
  const double piece_tol = tol / (pieces * static_cast<double>(pts.size()));
  for (std::size_t k = 0; k + 1 < pts.size(); ++k)
    for (int i = 0; i < pieces; ++i) {
      const double lo = pts[k] + (pts[k + 1] - pts[k]) * i / pieces;
      const double hi = pts[k] + (pts[k + 1] - pts[k]) * (i + 1) / pieces;
      const double fa = f(lo), fb = f(hi), fm = f(0.5 * (lo + hi));
      total += simpson_step(f, lo, hi, fa, fm, fb, (hi - lo) / 6.0 * (fa + 4.0 * fm + fb), piece_tol, 50);
    }
  return total;
}

// The t of a shutter curve's points, read from its spec: curve:points=t/v;...
// as written, trapezoid:open=A,close=B,width=W as -W/2, -W/2 + AW, -W/2 + BW, W/2.
std::vector<double> curve_points(const std::string& spec) {
  std::vector<double> t;
  if (spec.rfind("curve:points=", 0) == 0) {
    std::stringstream in(spec.substr(13));
    std::string item;
    while (std::getline(in, item, ';')) t.push_back(std::stod(item.substr(0, item.find('/'))));
  } else if (spec.rfind("trapezoid:", 0) == 0) {
    double a = 0, b = 1, w = 1;
    std::sscanf(spec.c_str(), "trapezoid:open=%lf,close=%lf,width=%lf", &a, &b, &w);
    t = {-w / 2, -w / 2 + a * w, -w / 2 + b * w, w / 2};
  }
  return t;
}

// Kinks of h from its definition: the ends of the support, t = 0 (triangle),
// the joins of the cubic pieces at |t| = R/2, Lanczos's zeros at the integers.
std::vector<double> kinks(const Filter& f) {
  const double r = f.radius();
  std::vector<double> c{-r, 0.0, r};
  if (f.name() == "bspline" || f.name() == "catmull-rom" || f.name() == "mitchell") {
    c.push_back(-0.5 * r);
    c.push_back(0.5 * r);
  }
  if (f.name() == "lanczos")
    for (double k = 1.0; k < r; k += 1.0) {
      c.push_back(k);
      c.push_back(-k);
    }
  if (f.name() == "curve" || f.name() == "trapezoid")  // its points, from the spec (breakpoints() is under test)
    for (double t : curve_points(f.spec())) c.push_back(t);
  return c;
}

// Filters with their defaults and with other parameters, covering every class.
const std::vector<std::string>& specs() {
  static const std::vector<std::string> s{
      "box",          "box:width=0.5",          "triangle",
      "tent:radius=3", "gaussian",               "gaussian:sigma=0.2",
      "gaussian:sigma=0.5,radius=0.4",           "gaussian:sigma=2,radius=1",
      "bspline",      "catmull-rom",            "catmull-rom:radius=1",
      "mitchell",     "mitchell:b=0,c=1",       "mitchell:b=0.5,c=0.8,radius=3",
      "mitchell:b=1.5,c=0",                     "lanczos",
      "lanczos:a=3",  "lanczos:a=2.5",          "lanczos:a=0.7",
      "curve:points=0/0;0.25/1;1/0",             "curve:points=-0.3/0.2;-0.1/1;0.4/0.5;0.6/0",
      "curve:points=-2/1;-1/3;1/3;2/1",          "trapezoid:open=0.25,close=0.75",
      "trapezoid:open=0.1,close=0.3,width=2",    "trapezoid:open=0.5,close=0.5,width=0.4"};
  return s;
}

std::string trace(const std::string& spec) { return "filter " + spec; }

// ---------------------------------------------------------------------------

TEST(Filter, IntegralsMatchQuadrature) {
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    auto h = [&](double t) { return f->evaluate(t); };
    const double integral = quad(h, -r, r, 1e-13, kinks(*f));
    const double abs_integral = quad([&](double t) { return std::abs(h(t)); }, -r, r, 1e-13, kinks(*f));
    const double negative = quad([&](double t) { return std::max(0.0, -h(t)); }, -r, r, 1e-13, kinks(*f));
    EXPECT_NEAR(integral, 1.0, 1e-9);
    EXPECT_NEAR(f->integral(), 1.0, 1e-12);
    EXPECT_NEAR(f->abs_integral(), abs_integral, 1e-9);
    EXPECT_NEAR(f->negative_area(), negative, 1e-9);
    EXPECT_GE(f->abs_integral(), 1.0 - 1e-12);
  }
}

TEST(Filter, NonNegativeFiltersHaveNoNegativeArea) {
  for (const char* spec : {"box", "triangle", "gaussian", "bspline", "gaussian:sigma=3"}) {
    SCOPED_TRACE(spec);
    const auto f = parse_filter(spec);
    EXPECT_NEAR(f->abs_integral(), 1.0, 1e-14);
    EXPECT_NEAR(f->negative_area(), 0.0, 1e-14);
  }
}

TEST(Filter, CatmullRomLobesInClosedForm) {
  // On 1 <= x <= 2, k(x) = -(x - 1)(x - 2)^2 / 2, whose integral is -1/24;
  // both lobes together: 1/12 below zero, so the integral of |h| is 7/6.
  for (const char* spec : {"catmull-rom", "catmull-rom:radius=5", "mitchell:b=0,c=0.5"}) {
    SCOPED_TRACE(spec);
    const auto f = parse_filter(spec);
    EXPECT_NEAR(f->negative_area(), 1.0 / 12.0, 1e-14);
    EXPECT_NEAR(f->abs_integral(), 7.0 / 6.0, 1e-14);
  }
}

TEST(Filter, ZeroPastTheRadius) {
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    for (double t : {r * (1.0 + 1e-12), std::nextafter(r, 2.0 * r + 1.0), r + 0.01, r + 0.5, 10.0 * r, 1e9}) {
      EXPECT_EQ(f->evaluate(t), 0.0) << "t = " << t;
      EXPECT_EQ(f->evaluate(-t), 0.0) << "t = " << -t;
      EXPECT_EQ(f->abs_cdf(-t), 0.0);
      EXPECT_EQ(f->abs_cdf(t), 1.0);
    }
    // Zero just outside its support too (inside [-R, R] for a shutter curve).
    const double lo = f->support_begin(), hi = f->support_end();
    EXPECT_EQ(f->evaluate(std::nextafter(lo, -HUGE_VAL)), 0.0);
    EXPECT_EQ(f->evaluate(std::nextafter(hi, HUGE_VAL)), 0.0);
    EXPECT_EQ(f->abs_cdf(lo), 0.0);
    EXPECT_EQ(f->abs_cdf(hi), 1.0);
    // Inside, somewhere it is positive (the middle of the support, 0 for
    // an even filter), and it is even where it says so.
    EXPECT_GT(f->evaluate(0.5 * (lo + hi)), 0.0);
    if (f->is_even()) {
      EXPECT_EQ(lo, -r);
      EXPECT_EQ(hi, r);
      for (double t : {0.1 * r, 0.37 * r, 0.8 * r}) EXPECT_EQ(f->evaluate(t), f->evaluate(-t));
    }
  }
}

TEST(Filter, AbsCdfMatchesQuadrature) {
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    auto absh = [&](double t) { return std::abs(f->evaluate(t)); };
    for (double x : {-0.999, -0.8, -0.45, -0.1, 0.0, 0.2, 0.5, 0.77, 0.9999}) {
      const double t = x * r;
      const double expected = quad(absh, -r, t, 1e-13, kinks(*f)) / f->abs_integral();
      EXPECT_NEAR(f->abs_cdf(t), expected, 1e-9) << "t = " << t;
    }
  }
}

// u on a grid of 10^4 points plus values within 1e-12 (and closer) of 0 and 1.
std::vector<double> round_trip_points() {
  std::vector<double> u;
  for (int i = 0; i < 10000; ++i) u.push_back((i + 0.5) / 10000.0);
  for (double e : {1e-300, 1e-16, 1e-15, 1e-13, 1e-12, 2e-12, 1e-10, 1e-8, 1e-6}) {
    u.push_back(e);
    u.push_back(1.0 - e);
  }
  u.push_back(0.0);
  u.push_back(0.5);
  u.push_back(1.0);
  std::sort(u.begin(), u.end());
  return u;
}

TEST(Filter, InverseAbsCdfRoundTrip) {
  const std::vector<double> us = round_trip_points();
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius(), lo = f->support_begin(), hi = f->support_end();
    double previous = lo;
    double worst_abs = 0.0, worst_rel = 0.0;
    for (double u : us) {
      const double t = f->inverse_abs_cdf(u);
      ASSERT_GE(t, lo);
      ASSERT_LE(t, hi);
      ASSERT_GE(t, previous) << "not monotone at u = " << u;
      previous = t;
      const double back = f->abs_cdf(t);
      worst_abs = std::max(worst_abs, std::abs(back - u));
      // Near either end the tail itself must come back to a relative 1e-9,
      // so u = 1e-12 does not land on u = 0. Slack: t itself is a double, so
      // F(t) cannot be nearer u than F's step between neighbouring doubles.
      const double tail = std::min(u, 1.0 - u);
      if (tail > 0.0 && tail < 1e-3) {
        const double back_tail = u < 0.5 ? back : 1.0 - back;
        const double step = std::max(std::abs(f->abs_cdf(std::nextafter(t, 2.0 * r)) - back),
                                     std::abs(back - f->abs_cdf(std::nextafter(t, -2.0 * r))));
        const double slack = 4.0 * step + 1e-300;
        worst_rel = std::max(worst_rel, std::abs(back_tail - tail) / (1e-9 * tail + slack));
      }
    }
    EXPECT_LE(worst_abs, 1e-13);
    EXPECT_LE(worst_rel, 1.0);
    EXPECT_EQ(f->inverse_abs_cdf(0.0), lo);
    EXPECT_EQ(f->inverse_abs_cdf(1.0), hi);
    if (f->is_even()) {
      EXPECT_NEAR(f->inverse_abs_cdf(0.5), 0.0, 1e-12 * r);
    } else {
      EXPECT_NEAR(f->abs_cdf(f->inverse_abs_cdf(0.5)), 0.5, 1e-15);
    }
  }
}

TEST(Filter, InverseAbsCdfIsAccurateInT) {
  // t -> F(t) -> F^-1 comes back to t wherever the density is not tiny.
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    double worst = 0.0;
    for (int i = 1; i < 1000; ++i) {
      const double t = -r + 2.0 * r * i / 1000.0;
      if (std::abs(f->evaluate(t)) < 1e-3) continue;
      worst = std::max(worst, std::abs(f->inverse_abs_cdf(f->abs_cdf(t)) - t));
    }
    EXPECT_LE(worst, 1e-9 * r);
  }
}

TEST(Filter, FrequencyResponseMatchesQuadrature) {
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    for (double fr : {0.0, 0.1, 0.5, 1.0, 2.0, 3.0, 5.5}) {
      const double w = 2.0 * kPi * fr;
      const double expected =
          quad([&](double t) { return f->evaluate(t) * std::cos(w * t); }, -r, r, 1e-12, kinks(*f));
      EXPECT_NEAR(f->frequency_response(fr), expected, 1e-6) << "f = " << fr;
      EXPECT_NEAR(f->frequency_response(-fr), f->frequency_response(fr), 1e-15);
    }
    EXPECT_NEAR(f->frequency_response(0.0), 1.0, 1e-12);
  }
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

TEST(Filter, FrequencyResponseClosedForms) {
  // The 180-degree shutter's reversed fence: H(3) = sin(3 pi/2) / (3 pi/2).
  EXPECT_NEAR(parse_filter("box:width=0.5")->frequency_response(3.0), -2.0 / (3.0 * kPi), 1e-14);
  const auto box = parse_filter("box:width=0.8");
  const auto tri = parse_filter("triangle:radius=1.5");
  const auto bsp = parse_filter("bspline:radius=3");  // four unit boxes convolved, scaled
  const auto wide = parse_filter("gaussian:sigma=0.3,radius=4.5");  // truncation below 1e-40
  for (double fr : {0.05, 0.3, 0.9, 1.7, 2.5, 4.0, 11.0}) {
    SCOPED_TRACE(fr);
    EXPECT_NEAR(box->frequency_response(fr), sinc(0.8 * fr), 1e-14);
    EXPECT_NEAR(tri->frequency_response(fr), std::pow(sinc(1.5 * fr), 2), 1e-14);
    EXPECT_NEAR(bsp->frequency_response(fr), std::pow(sinc(1.5 * fr), 4), 1e-13);
    EXPECT_NEAR(wide->frequency_response(fr), std::exp(-2.0 * kPi * kPi * 0.09 * fr * fr), 1e-13);
  }
}

TEST(Filter, ClosedFormCdfs) {
  const auto box = parse_filter("box:width=2");
  const auto tri = parse_filter("triangle:radius=2");
  for (double t : {-0.9, -0.3, 0.0, 0.4, 0.95}) {
    EXPECT_NEAR(box->abs_cdf(t), (t + 1.0) / 2.0, 1e-15);
    const double expected_tri = t <= 0 ? (t + 2) * (t + 2) / 8.0 : 1.0 - (2 - t) * (2 - t) / 8.0;
    EXPECT_NEAR(tri->abs_cdf(t), expected_tri, 1e-15);
  }
  // Gaussian: (erf(t / sigma sqrt2) + erf(R / sigma sqrt2)) / (2 erf(R / sigma sqrt2)).
  const auto g = parse_filter("gaussian:sigma=0.4,radius=1");
  const double s2 = 0.4 * std::sqrt(2.0);
  for (double t : {-0.99, -0.5, 0.0, 0.3, 0.999})
    EXPECT_NEAR(g->abs_cdf(t), (std::erf(t / s2) + std::erf(1.0 / s2)) / (2.0 * std::erf(1.0 / s2)), 1e-14);
}

TEST(Filter, Comb) {
  for (const char* spec : {"comb", "COMB"}) {
    const auto f = parse_filter(spec);
    EXPECT_EQ(f->name(), "comb");
    EXPECT_EQ(f->spec(), "comb");
    EXPECT_TRUE(f->is_comb());
    EXPECT_EQ(f->radius(), 0.0);
    EXPECT_EQ(f->evaluate(0.0), 0.0);
    EXPECT_EQ(f->integral(), 1.0);
    EXPECT_EQ(f->abs_integral(), 1.0);
    EXPECT_EQ(f->negative_area(), 0.0);
    for (double fr : {0.0, 0.5, 3.0, 1e6}) EXPECT_EQ(f->frequency_response(fr), 1.0);
    for (double u : {0.0, 1e-12, 0.5, 1.0}) EXPECT_EQ(f->inverse_abs_cdf(u), 0.0);
    EXPECT_EQ(f->abs_cdf(-1e-9), 0.0);
    EXPECT_EQ(f->abs_cdf(0.0), 1.0);
  }
}

void expect_input_error(const std::string& spec, const std::string& token) {
  SCOPED_TRACE("spec '" + spec + "'");
  try {
    parse_filter(spec);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(token), std::string::npos) << e.what();
  }
}

TEST(Filter, ParseErrorsNameTheBadToken) {
  expect_input_error("gaussian:sigma=-1", "sigma=-1");
  expect_input_error("box:widht=2", "widht");
  expect_input_error("nosuch", "nosuch");
  expect_input_error("nosuch:width=1", "nosuch");
  expect_input_error("gaussian:sigma=nan", "sigma=nan");
  expect_input_error("gaussian:sigma=inf", "sigma=inf");
  expect_input_error("gaussian:sigma=-inf", "sigma=-inf");
  expect_input_error("box:width=1e999", "width=1e999");
  expect_input_error("box:width=abc", "width=abc");
  expect_input_error("box:width=2x", "width=2x");
  expect_input_error("box:width=", "width=");
  expect_input_error("box:width", "width");
  expect_input_error("box:width=1,width=2", "width");
  expect_input_error("triangle:radius=-0", "radius=-0");
  expect_input_error("mitchell:b=-0.1", "b=-0.1");
  expect_input_error("comb:radius=1", "radius");
  expect_input_error("lanczos:a=1e6", "a=1e6");
  expect_input_error("", "empty");
}

TEST(Filter, DegenerateBecomesTheComb) {
  for (const char* spec : {"gaussian:sigma=0", "box:width=0", "triangle:radius=0", "gaussian:sigma=1e-9",
                           "gaussian:radius=0", "bspline:radius=0", "mitchell:radius=1e-12", "lanczos:a=0",
                           "box:width=1e-7"}) {
    SCOPED_TRACE(spec);
    std::string note;
    const auto f = parse_filter(spec, &note);
    EXPECT_TRUE(f->is_comb());
    EXPECT_EQ(f->spec(), "comb");
    EXPECT_NE(note.find("comb"), std::string::npos) << note;
    EXPECT_NE(note.find(spec), std::string::npos) << note;
    EXPECT_NO_THROW(parse_filter(spec));  // a note is optional
  }
  std::string note = "stale";
  EXPECT_FALSE(parse_filter("gaussian:sigma=1e-3", &note)->is_comb());
  EXPECT_TRUE(note.empty());
}

TEST(Filter, SpecRoundTripsAndFillsDefaults) {
  EXPECT_EQ(parse_filter("gaussian")->spec(), "gaussian:sigma=0.5,radius=1.5");
  EXPECT_EQ(parse_filter("box")->spec(), "box:width=1");
  EXPECT_EQ(parse_filter("bartlett")->spec(), "triangle:radius=1");
  EXPECT_EQ(parse_filter("tent:radius=2")->name(), "triangle");
  EXPECT_EQ(parse_filter("bspline")->spec(), "bspline:radius=2");
  EXPECT_EQ(parse_filter("catmull-rom")->spec(), "catmull-rom:radius=2");
  EXPECT_EQ(parse_filter("lanczos")->spec(), "lanczos:a=2");
  EXPECT_EQ(parse_filter(" Gaussian : Sigma = 0.25 ")->spec(), "gaussian:sigma=0.25,radius=0.75");
  EXPECT_EQ(parse_filter("gaussian:radius=2,sigma=1")->spec(), "gaussian:sigma=1,radius=2");
  for (const std::string& spec : specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const auto g = parse_filter(f->spec());
    EXPECT_EQ(g->spec(), f->spec());
    EXPECT_EQ(g->name(), f->name());
    EXPECT_EQ(g->radius(), f->radius());
    for (double x : {0.0, 0.13, 0.5, 0.71, 0.99}) EXPECT_EQ(g->evaluate(x * f->radius()), f->evaluate(x * f->radius()));
  }
  // Mitchell's default thirds survive the text.
  const auto m = parse_filter(parse_filter("mitchell")->spec());
  const auto third = parse_filter("mitchell:b=0.3333333333333333333,c=0.33333333333333333333");
  EXPECT_EQ(m->evaluate(0.7), third->evaluate(0.7));
}

TEST(Filter, NamesAllParse) {
  const std::vector<std::string>& names = accumcl::filter_names();
  for (const char* want : {"comb", "box", "triangle", "gaussian", "bspline", "catmull-rom", "mitchell",
                           "lanczos", "bartlett", "tent"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const std::string& n : names) EXPECT_NO_THROW(parse_filter(n)) << n;
}

TEST(Filter, RadiusOfAThousandFrames) {
  for (const char* spec : {"triangle:radius=1000", "box:width=2000", "gaussian:sigma=300,radius=1000",
                           "bspline:radius=1000", "mitchell:radius=1000", "catmull-rom:radius=1000",
                           "lanczos:a=1000"}) {
    SCOPED_TRACE(spec);
    const auto f = parse_filter(spec);
    ASSERT_EQ(f->radius(), 1000.0);
    const double r = f->radius();
    std::vector<double> cuts{-r, -r / 2, 0.0, r / 2, r};
    if (f->name() != "lanczos") {
      EXPECT_NEAR(quad([&](double t) { return f->evaluate(t); }, -r, r, 1e-12, cuts), 1.0, 1e-9);
      for (double fr : {0.0003, 0.002}) {
        const double w = 2 * kPi * fr;
        EXPECT_NEAR(f->frequency_response(fr),
                    quad([&](double t) { return f->evaluate(t) * std::cos(w * t); }, -r, r, 1e-12, cuts), 1e-6);
      }
    }
    EXPECT_NEAR(f->integral(), 1.0, 1e-12);
    double previous = -r;
    for (int i = 0; i <= 1000; ++i) {
      const double u = i / 1000.0;
      const double t = f->inverse_abs_cdf(u);
      EXPECT_GE(t, previous);
      previous = t;
      EXPECT_NEAR(f->abs_cdf(t), u, 1e-12);
    }
    EXPECT_EQ(f->evaluate(1000.5), 0.0);
  }
}

// ---------------------------------------------------------------------------
// The registry: every kind's names and keys, iterated rather than named.

using accumcl::FilterKind;
using accumcl::filter_kinds;

// Shortest text that reads back to the same double (as a spec prints numbers).
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string test_name(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

class FilterKinds : public ::testing::TestWithParam<FilterKind> {};

TEST_P(FilterKinds, NameAndAliasesParse) {
  const FilterKind& k = GetParam();
  EXPECT_EQ(parse_filter(k.name)->name(), k.name);
  const std::vector<std::string>& names = accumcl::filter_names();
  EXPECT_NE(std::find(names.begin(), names.end(), k.name), names.end());
  for (const std::string& alias : k.aliases) {
    SCOPED_TRACE(alias);
    EXPECT_EQ(parse_filter(alias)->name(), k.name);
    EXPECT_EQ(parse_filter(alias)->spec(), parse_filter(k.name)->spec());
    EXPECT_NE(std::find(names.begin(), names.end(), alias), names.end());
  }
}

TEST_P(FilterKinds, EveryKeyIsAcceptedAndNoOther) {
  const FilterKind& k = GetParam();
  for (const auto& [key, value] : k.keys) {
    SCOPED_TRACE(key);
    EXPECT_NO_THROW(parse_filter(k.name + ":" + key + "=" + shortest(value)));
    // Keys are case insensitive.
    std::string upper = key;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_NO_THROW(parse_filter(k.name + ":" + upper + "=" + shortest(value)));
  }
  for (const auto& [key, value] : k.text_keys) {
    if (value.empty()) continue;  // no default to give (curve's file)
    SCOPED_TRACE(key);
    EXPECT_NO_THROW(parse_filter(k.name + ":" + key + "=" + value));
  }
  // An unknown key names itself and lists the kind's keys, text keys last.
  try {
    parse_filter(k.name + ":nokey=1");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    std::string keys;
    for (const auto& key : k.keys) keys += (keys.empty() ? "" : ", ") + key.first;
    for (const auto& key : k.text_keys) keys += (keys.empty() ? "" : ", ") + key.first;
    const std::string what = e.what();
    EXPECT_NE(what.find("'nokey'"), std::string::npos) << what;
    EXPECT_NE(what.find(k.name + " takes " + (keys.empty() ? "no parameters" : keys)), std::string::npos) << what;
  }
}

TEST_P(FilterKinds, DefaultsReproduceSpec) {
  const FilterKind& k = GetParam();
  // spec() lists the keys in the registry's order with their defaults.
  std::string expected = k.name;
  for (std::size_t i = 0; i < k.keys.size(); ++i)
    expected += (i == 0 ? ":" : ",") + k.keys[i].first + "=" + shortest(k.keys[i].second);
  for (const auto& [key, value] : k.text_keys)
    if (!value.empty()) expected += (expected == k.name ? ":" : ",") + key + "=" + value;
  const auto f = parse_filter(k.name);
  EXPECT_EQ(f->spec(), expected);
  EXPECT_EQ(parse_filter(expected)->spec(), expected);
  for (double x : {0.0, 0.21, 0.5, 0.93}) EXPECT_EQ(parse_filter(expected)->evaluate(x * f->radius()), f->evaluate(x * f->radius()));
}

INSTANTIATE_TEST_SUITE_P(Registry, FilterKinds, ::testing::ValuesIn(filter_kinds()),
                         [](const ::testing::TestParamInfo<FilterKind>& i) { return test_name(i.param.name); });

TEST(FilterRegistry, NamesAreKindsThenAliases) {
  std::vector<std::string> expected;
  for (const FilterKind& k : filter_kinds()) expected.push_back(k.name);
  for (const FilterKind& k : filter_kinds()) expected.insert(expected.end(), k.aliases.begin(), k.aliases.end());
  EXPECT_EQ(accumcl::filter_names(), expected);
  // One entry per name: no two kinds share a name or an alias.
  std::vector<std::string> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  for (const FilterKind& k : filter_kinds()) EXPECT_NE(k.create, nullptr) << k.name;
}

// ---------------------------------------------------------------------------
// The signed CDF, integral(a, b), breakpoints and tabulate_cdf, on every kind
// (defaults, from the registry) and on the non-default specs above.

std::vector<std::string> cdf_specs() {
  std::vector<std::string> s;
  for (const FilterKind& k : filter_kinds())
    if (!parse_filter(k.name)->is_comb()) s.push_back(k.name);
  for (const std::string& spec : specs()) s.push_back(spec);
  for (const char* more : {"gaussian:sigma=0.05", "gaussian:sigma=5", "gaussian:sigma=0.3,radius=4.5",
                           "catmull-rom:radius=0.5", "bspline:radius=3", "mitchell:b=0,c=2"})
    s.push_back(more);
  return s;
}

TEST(FilterRegistry, CdfSpecsCoverEveryKind) {
  // A new kind is in the tables below without an edit to them; the comb has tests of its own.
  for (const FilterKind& k : filter_kinds()) {
    const auto f = parse_filter(k.name);
    if (f->is_comb()) continue;
    bool covered = false, non_default = false;
    for (const std::string& spec : cdf_specs()) {
      const auto g = parse_filter(spec);
      if (g->name() != k.name) continue;
      covered = true;
      non_default = non_default || g->spec() != f->spec();
    }
    EXPECT_TRUE(covered) << k.name;
    if (!k.keys.empty() || !k.text_keys.empty()) {
      EXPECT_TRUE(non_default) << k.name << " with parameters other than its defaults";
    }
  }
}

class FilterCdf : public ::testing::TestWithParam<std::string> {};

std::string spec_name(const ::testing::TestParamInfo<std::string>& i) {
  return test_name(i.param) + "_" + std::to_string(i.index);
}

// The CDF against the integral of evaluate() from -R, accumulated over a grid
// by the adaptive quadrature above, one grid step at a time.
TEST_P(FilterCdf, MatchesQuadrature) {
  const auto f = parse_filter(GetParam());
  const double r = f->radius();
  auto h = [&](double t) { return f->evaluate(t); };
  const int n = 256;
  double expected = 0.0, worst = 0.0, t0 = -r;
  EXPECT_EQ(f->cdf(-r), 0.0);
  for (int i = 1; i <= n; ++i) {
    const double t1 = i == n ? r : -r + 2.0 * r * i / n;
    expected += quad(h, t0, t1, 1e-15);
    t0 = t1;
    const double got = f->cdf(t1);
    worst = std::max(worst, std::abs(got - expected));
    EXPECT_NEAR(got, expected, 1e-12) << "t = " << t1;
  }
  // Points off the grid, the negative lobes of catmull-rom and lanczos included.
  for (double x : {-0.987, -0.61, -0.333, -0.02, 0.0123, 0.29, 0.58, 0.871, 0.9999}) {
    const double t = x * r;
    const double q = quad(h, -r, t, 1e-14, {-0.5 * r, 0.0, 0.5 * r});
    worst = std::max(worst, std::abs(f->cdf(t) - q));
    EXPECT_NEAR(f->cdf(t), q, 1e-12) << "t = " << t;
  }
  RecordProperty("max_error_vs_quadrature", shortest(worst));
}

TEST_P(FilterCdf, EndsMiddleAndOutside) {
  const auto f = parse_filter(GetParam());
  const double r = f->radius();
  EXPECT_EQ(f->cdf(-r), 0.0);
  EXPECT_NEAR(f->cdf(r), f->integral(), 1e-14);
  EXPECT_NEAR(f->cdf(r), 1.0, 1e-12);
  EXPECT_EQ(f->cdf(f->support_begin()), 0.0);
  EXPECT_NEAR(f->cdf(f->support_end()), f->integral(), 1e-14);
  if (f->is_even()) {
    EXPECT_NEAR(f->cdf(0.0), 0.5 * f->integral(), 1e-15);
  }
  for (double t : {r * (1.0 + 1e-12), r + 0.5, 10.0 * r, 1e300}) {
    EXPECT_EQ(f->cdf(-t), 0.0) << t;
    EXPECT_EQ(f->cdf(t), f->integral()) << t;
  }
  EXPECT_TRUE(std::isnan(f->cdf(std::nan(""))));
  // Even h: cdf(-t) = integral() - cdf(t).
  if (f->is_even()) {
    for (double x : {0.1, 0.45, 0.77, 0.999}) EXPECT_NEAR(f->cdf(-x * r), f->integral() - f->cdf(x * r), 1e-15);
  }
}

// Rising where h >= 0, falling where h <= 0 (so the negative lobes subtract),
// judged by h sampled across each step.
TEST_P(FilterCdf, MonotoneExactlyWhereNonNegative) {
  const auto f = parse_filter(GetParam());
  const double r = f->radius();
  const int n = 4000;
  int rising = 0, falling = 0;
  bool negative = false;
  for (int i = 0; i < n; ++i) {
    const double t0 = -r + 2.0 * r * i / n, t1 = -r + 2.0 * r * (i + 1) / n;
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k <= 8; ++k) {
      const double v = f->evaluate(t0 + (t1 - t0) * k / 8.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    negative = negative || lo < 0.0;
    if (lo >= 0.0 && hi > 0.0) {
      ++rising;
      EXPECT_GE(f->cdf(t1), f->cdf(t0)) << "t = " << t0 << " .. " << t1;
    } else if (hi <= 0.0 && lo < 0.0) {
      ++falling;
      EXPECT_LE(f->cdf(t1), f->cdf(t0)) << "t = " << t0 << " .. " << t1;
    }
  }
  EXPECT_GT(rising, n / 4);
  EXPECT_EQ(negative, falling > 0);
  EXPECT_EQ(negative, f->negative_area() > 0.0);
  // The CDF of |h| rises everywhere and differs from cdf / integral() exactly
  // where there are negative lobes.
  if (!negative) {
    for (double x : {-0.8, -0.3, 0.2, 0.6}) EXPECT_NEAR(f->cdf(x * r), f->abs_cdf(x * r) * f->integral(), 1e-15);
  }
}

TEST_P(FilterCdf, IntegralIsAdditive) {
  const auto f = parse_filter(GetParam());
  const double r = f->radius();
  const std::vector<double> xs{-1.3, -1.0, -0.71, -0.5, -0.2, 0.0, 0.05, 0.5, 0.64, 0.99, 1.0, 2.0};
  for (double xa : xs)
    for (double xb : xs) {
      const double a = xa * r, b = xb * r;
      EXPECT_EQ(f->integral(a, b), f->cdf(b) - f->cdf(a));
      EXPECT_EQ(f->integral(a, b), -f->integral(b, a));
      for (double xc : xs) {
        const double c = xc * r;
        EXPECT_NEAR(f->integral(a, b) + f->integral(b, c), f->integral(a, c), 1e-15);
      }
    }
  EXPECT_EQ(f->integral(-r, r), f->integral());
  EXPECT_EQ(f->integral(0.3 * r, 0.3 * r), 0.0);
  EXPECT_NEAR(f->integral(-2.0 * r, 2.0 * r), 1.0, 1e-12);
  // Against quadrature over a stretch that crosses a negative lobe or two.
  auto h = [&](double t) { return f->evaluate(t); };
  EXPECT_NEAR(f->integral(-0.9 * r, 0.35 * r), quad(h, -0.9 * r, 0.35 * r, 1e-14), 1e-12);
  EXPECT_NEAR(f->integral(0.35 * r, -0.9 * r), -quad(h, -0.9 * r, 0.35 * r, 1e-14), 1e-12);
}

// Residual of degree-(n-1) interpolation of h at n Chebyshev points of the
// first kind on [a, b] (ends excluded), measured on points between them,
// relative to max |h|: it falls geometrically with n where h is analytic on
// [a, b], only like a power of 1/n across a kink, a jump or a jump in a
// derivative.
double interpolation_residual(const Filter& f, double a, double b, int n) {
  std::vector<double> x(n), v(n), w(n);
  for (int m = 0; m < n; ++m) {
    const double theta = kPi * (m + 0.5) / n;
    x[m] = 0.5 * (a + b) + 0.5 * (b - a) * std::cos(theta);
    v[m] = f.evaluate(x[m]);
    w[m] = (m % 2 ? -1.0 : 1.0) * std::sin(theta);
  }
  double worst = 0.0, scale = 0.0;
  for (int i = 1; i < 1000; ++i) {
    const double t = a + (b - a) * (i + 0.37) / 1000.0;
    if (!(t > a && t < b)) continue;
    double num = 0.0, den = 0.0;
    for (int m = 0; m < n; ++m) {
      const double d = t - x[m];
      if (d == 0.0) {
        num = v[m];
        den = 1.0;
        break;
      }
      num += w[m] * v[m] / d;
      den += w[m] / d;
    }
    const double exact = f.evaluate(t);
    worst = std::max(worst, std::abs(num / den - exact));
    scale = std::max(scale, std::abs(exact));
  }
  return worst / scale;
}

TEST_P(FilterCdf, BreakpointsHoldTheEndsAndHIsSmoothBetween) {
  const auto f = parse_filter(GetParam());
  const double r = f->radius();
  const std::vector<double> bp = f->breakpoints();
  ASSERT_GE(bp.size(), 2u);
  EXPECT_EQ(bp.front(), f->support_begin());
  EXPECT_EQ(bp.back(), f->support_end());
  EXPECT_EQ(std::max(-bp.front(), bp.back()), r);
  for (std::size_t i = 0; i < bp.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(bp[i - 1], bp[i]);
    }
    if (f->is_even()) {
      EXPECT_EQ(bp[i], -bp[bp.size() - 1 - i]);
    }
  }
  for (std::size_t i = 0; i + 1 < bp.size(); ++i) {
    SCOPED_TRACE("between " + shortest(bp[i]) + " and " + shortest(bp[i + 1]));
    // Degree 255 resolves a Gaussian 15 sigma wide or Lanczos with a = 3 to rounding.
    EXPECT_LE(interpolation_residual(*f, bp[i], bp[i + 1], 256), 1e-11);
  }
  // Each interior breakpoint is a real one: across it the interpolant misses.
  for (std::size_t i = 1; i + 1 < bp.size(); ++i) {
    SCOPED_TRACE("across " + shortest(bp[i]));
    EXPECT_GT(interpolation_residual(*f, bp[i - 1], bp[i + 1], 64), 1e-8);
  }
  // And so is the support's end (h drops to 0 there).
  EXPECT_GT(interpolation_residual(*f, bp[bp.size() - 2], 2.0 * bp.back() - bp[bp.size() - 2], 64), 1e-8);
}

// Dense grid over [-1.1 R, 1.1 R], every knot and both its neighbours.
double tabulate_error(const Filter& f, const accumcl::PiecewisePolynomial& p) {
  const double r = f.radius();
  double worst = 0.0;
  auto check = [&](double t) { worst = std::max(worst, std::abs(p.eval(t) - f.cdf(t))); };
  const int n = 100000;
  for (int i = -n; i <= n; ++i) check(1.1 * r * i / n);
  for (double k : p.knots) {
    check(k);
    check(std::nextafter(k, -2.0 * r - 1.0));
    check(std::nextafter(k, 2.0 * r + 1.0));
  }
  check(-r);
  check(r);
  check(f.support_begin());
  check(f.support_end());
  return worst;
}

TEST_P(FilterCdf, TabulatedCdfMatchesCdf) {
  const auto f = parse_filter(GetParam());
  const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(*f);
  // The flat layout a kernel searches.
  ASSERT_GE(p.knots.size(), 2u);
  EXPECT_EQ(p.pieces(), p.knots.size() - 1);
  EXPECT_EQ(p.coeffs.size(), p.pieces() * static_cast<std::size_t>(p.degree + 1));
  EXPECT_TRUE(std::is_sorted(p.knots.begin(), p.knots.end()));
  EXPECT_EQ(std::adjacent_find(p.knots.begin(), p.knots.end()), p.knots.end());
  const double lo = f->support_begin(), hi = f->support_end();
  EXPECT_EQ(p.knots.front(), lo);
  EXPECT_EQ(p.knots.back(), hi);
  EXPECT_LE(p.degree, 7);
  // Every breakpoint is a knot.
  for (double b : f->breakpoints()) EXPECT_TRUE(std::binary_search(p.knots.begin(), p.knots.end(), b)) << b;
  const double err = tabulate_error(*f, p);
  EXPECT_LE(err, 1e-13);
  EXPECT_EQ(p.eval(lo - 1.0), 0.0);
  EXPECT_NEAR(p.eval(hi), f->integral(), 1e-13);
  EXPECT_EQ(p.eval(hi + 1.0), p.eval(hi));
  EXPECT_LE(p.pieces(), 500u);
  RecordProperty("pieces", static_cast<int>(p.pieces()));
  RecordProperty("max_error_vs_cdf", shortest(err));
}

INSTANTIATE_TEST_SUITE_P(Specs, FilterCdf, ::testing::ValuesIn(cdf_specs()), spec_name);

// Where h is a polynomial between breakpoints the table is the CDF itself:
// degree one above h's, one piece per stretch, exact to rounding.
TEST(FilterTabulate, PiecewisePolynomialFiltersAreExact) {
  struct Case {
    const char* spec;
    int degree;  // h constant, linear, cubic: CDF linear, quadratic, quartic
  };
  for (const Case& c : {Case{"box", 1}, Case{"box:width=0.37", 1}, Case{"triangle", 2}, Case{"tent:radius=3", 2},
                        Case{"bspline", 4}, Case{"catmull-rom", 4}, Case{"catmull-rom:radius=0.5", 4},
                        Case{"mitchell", 4}, Case{"mitchell:b=0.5,c=0.8,radius=3", 4},
                        Case{"mitchell:radius=1000", 4}}) {
    SCOPED_TRACE(c.spec);
    const auto f = parse_filter(c.spec);
    const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(*f);
    EXPECT_EQ(p.degree, c.degree);
    EXPECT_LE(p.pieces(), 4u);
    EXPECT_LE(tabulate_error(*f, p), 2e-15);
    // The tolerance is irrelevant to an exact table.
    EXPECT_EQ(accumcl::tabulate_cdf(*f, 1e-3).coeffs, p.coeffs);
  }
  // The box's CDF is (t + w/2) / w: coefficients 0 and 1/w.
  const accumcl::PiecewisePolynomial box = accumcl::tabulate_cdf(*parse_filter("box:width=0.5"));
  EXPECT_EQ(box.coeffs, (std::vector<double>{0.0, 2.0}));
}

TEST(FilterTabulate, FittedFiltersStayModest) {
  // The fit is scale-free: the same pieces for sigma = 0.05 ... 5 at R = 3 sigma.
  for (const char* spec : {"gaussian", "gaussian:sigma=0.05", "gaussian:sigma=0.2", "gaussian:sigma=1",
                           "gaussian:sigma=5", "lanczos", "lanczos:a=3"}) {
    SCOPED_TRACE(spec);
    const auto f = parse_filter(spec);
    const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(*f);
    EXPECT_EQ(p.degree, 7);
    EXPECT_LE(p.pieces(), 200u);
    EXPECT_LE(tabulate_error(*f, p), 1e-13);
    // A looser tolerance, fewer pieces, still within it.
    const accumcl::PiecewisePolynomial loose = accumcl::tabulate_cdf(*f, 1e-8);
    EXPECT_LT(loose.pieces(), p.pieces());
    EXPECT_LE(tabulate_error(*f, loose), 1e-8);
  }
  EXPECT_THROW(accumcl::tabulate_cdf(*parse_filter("gaussian"), 1e-17), std::invalid_argument);
  EXPECT_THROW(accumcl::tabulate_cdf(*parse_filter("lanczos"), std::nan("")), std::invalid_argument);
}

TEST(FilterTabulate, EvalFollowsTheLayout) {
  // Two pieces by hand: 1 + 2x on [0, 1], 3 - x^2 on [1, 3].
  const accumcl::PiecewisePolynomial p{{0.0, 1.0, 3.0}, 2, {1.0, 2.0, 0.0, 3.0, 0.0, -1.0}};
  EXPECT_EQ(p.pieces(), 2u);
  EXPECT_EQ(p.eval(-0.5), 0.0);
  EXPECT_EQ(p.eval(0.0), 1.0);
  EXPECT_EQ(p.eval(0.5), 2.0);
  EXPECT_EQ(p.eval(1.0), 3.0);
  EXPECT_EQ(p.eval(2.0), 2.0);
  EXPECT_EQ(p.eval(3.0), -1.0);  // the last piece at its end
  EXPECT_EQ(p.eval(7.0), -1.0);
  EXPECT_TRUE(std::isnan(p.eval(std::nan(""))));
  EXPECT_EQ(accumcl::PiecewisePolynomial{}.eval(1.0), 0.0);
}

// A class defined outside the library gets Filter's defaults: breakpoints
// {-R, R} and the CDF by quadrature of evaluate(). Epanechnikov's kernel,
// 3/4 (1 - t^2) on [-1, 1], whose CDF is (2 + 3t - t^3) / 4.
class Epanechnikov final : public Filter {
 public:
  std::string name() const override { return "test-epanechnikov"; }
  std::string spec() const override { return "test-epanechnikov"; }
  double radius() const override { return 1.0; }
  double evaluate(double t) const override { return std::abs(t) <= 1.0 ? 0.75 * (1.0 - t * t) : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  double abs_cdf(double t) const override { return cdf(t); }
  double inverse_abs_cdf(double) const override { return 0.0; }
  double frequency_response(double) const override { return 0.0; }
};

TEST(FilterDefaults, CdfByQuadratureForAClassDefinedElsewhere) {
  const Epanechnikov f;
  EXPECT_EQ(f.breakpoints(), (std::vector<double>{-1.0, 1.0}));
  for (double t : {-1.5, -1.0, -0.999, -0.6, -0.1, 0.0, 0.3, 0.75, 0.9999, 1.0, 2.0}) {
    const double x = std::clamp(t, -1.0, 1.0);
    EXPECT_NEAR(f.cdf(t), (2.0 + 3.0 * x - x * x * x) / 4.0, 1e-15) << t;
  }
  const Filter& base = f;  // Epanechnikov::integral() hides integral(a, b)
  EXPECT_NEAR(base.integral(-0.5, 0.5), 11.0 / 16.0, 1e-15);
  const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(f);
  EXPECT_LE(tabulate_error(f, p), 1e-13);
}

TEST(FilterCombCdf, IsAStep) {
  const auto f = parse_filter("comb");
  EXPECT_EQ(f->cdf(-1e-300), 0.0);
  EXPECT_EQ(f->cdf(-5.0), 0.0);
  EXPECT_EQ(f->cdf(0.0), 1.0);
  EXPECT_EQ(f->cdf(3.0), 1.0);
  EXPECT_EQ(f->integral(-1.0, 1.0), 1.0);
  EXPECT_EQ(f->integral(0.5, 1.0), 0.0);
  EXPECT_EQ(f->integral(1.0, -1.0), -1.0);
  EXPECT_EQ(f->breakpoints(), std::vector<double>{0.0});
  const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(*f);
  EXPECT_EQ(p.knots, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(p.degree, 0);
  for (double t : {-2.0, -1e-300, 0.0, 1e-300, 4.0}) EXPECT_EQ(p.eval(t), f->cdf(t)) << t;
  // A degenerate spec is the same comb.
  EXPECT_EQ(parse_filter("gaussian:sigma=0")->cdf(0.0), 1.0);
}

// ---------------------------------------------------------------------------
// The command

using accumcl::testing::run_cli;
using accumcl::testing::slurp;
using accumcl::testing::temp_dir;

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

// The table row whose first word is `spec`.
std::vector<std::string> row_for(const std::string& out, const std::string& spec) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const auto w = words(line);
    if (!w.empty() && w[0] == spec) return w;
  }
  return {};
}

std::string g6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

TEST(FiltersCommand, ListsEveryFilterWithDefaults) {
  const auto r = run_cli("filters");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* spec : {"comb", "box:width=1", "triangle:radius=1", "gaussian:sigma=0.5,radius=1.5",
                           "bspline:radius=2", "catmull-rom:radius=2",
                           "mitchell:b=0.3333333333333333,c=0.3333333333333333,radius=2", "lanczos:a=2"})
    EXPECT_EQ(row_for(r.out, spec).size(), 9u) << spec << "\n" << r.out;
  const auto cr = row_for(r.out, "catmull-rom:radius=2");
  ASSERT_EQ(cr.size(), 9u);
  EXPECT_EQ(cr[1], "2");
  EXPECT_EQ(cr[2], g6(7.0 / 6.0));
  EXPECT_EQ(cr[3], g6(1.0 / 12.0));
  EXPECT_EQ(row_for(r.out, "comb").back(), "none");
}

TEST(FiltersCommand, BoxHalfWidthFigures) {
  const auto r = run_cli("filters --filter box:width=0.5 --filter triangle");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto box = row_for(r.out, "box:width=0.5");
  ASSERT_EQ(box.size(), 9u) << r.out;
  EXPECT_EQ(box[1], "0.25");
  EXPECT_EQ(box[4], g6(std::sin(kPi * 0.25) / (kPi * 0.25)));  // H(0.5)
  EXPECT_EQ(box[7], g6(-2.0 / (3.0 * kPi)));                    // H(3)
  // |sinc(w f)| first reaches 1/2 where sin(x)/x = 1/2, x = pi w f, x in (1.5, 2).
  double lo = 1.5, hi = 2.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::sin(mid) / mid > 0.5 ? lo : hi) = mid;
  }
  EXPECT_EQ(box[8], g6(lo / (kPi * 0.5)));
  EXPECT_TRUE(row_for(r.out, "gaussian:sigma=0.5,radius=1.5").empty());
}

TEST(FiltersCommand, BadSpecExitsTwoNamingTheToken) {
  for (const auto& [spec, token] : std::vector<std::pair<std::string, std::string>>{
           {"box:widht=2", "widht"}, {"nosuch", "nosuch"}, {"gaussian:sigma=-1", "sigma=-1"},
           {"gaussian:sigma=nan", "sigma=nan"}}) {
    const auto r = run_cli("filters --filter '" + spec + "'");
    EXPECT_EQ(r.status, 2) << spec;
    EXPECT_NE(r.err.find(token), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(FiltersCommand, DegenerateSpecNotesTheComb) {
  const auto r = run_cli("filters --filter gaussian:sigma=0");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("note"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("comb"), std::string::npos) << r.err;
  EXPECT_EQ(row_for(r.out, "comb").size(), 9u) << r.out;
}

TEST(FiltersCommand, CsvHoldsTheSampledCurves) {
  const std::string dir = temp_dir("filters_csv");
  const std::string path = dir + "/curves.csv";
  const auto r = run_cli("filters --filter box:width=0.5 --filter gaussian --filter comb --csv '" + path + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(slurp(path));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "filter,curve,x,value");
  std::map<std::string, std::map<std::string, int>> counts;
  // The truncated Gaussian's normaliser: sigma sqrt(2 pi) erf(R / sigma sqrt2).
  const double gauss_norm = 0.5 * std::sqrt(2.0 * kPi) * std::erf(1.5 / (0.5 * std::sqrt(2.0)));
  while (std::getline(in, line)) {
    // "spec",curve,x,value: the spec is quoted because specs hold commas.
    ASSERT_EQ(line[0], '"') << line;
    const std::size_t close = line.find('"', 1);
    ASSERT_NE(close, std::string::npos) << line;
    std::vector<std::string> cell{line.substr(1, close - 1)};
    std::istringstream cs(line.substr(close + 2));
    for (std::string c; std::getline(cs, c, ',');) cell.push_back(c);
    ASSERT_EQ(cell.size(), 4u) << line;
    const double x = std::stod(cell[2]), v = std::stod(cell[3]);
    ++counts[cell[0]][cell[1]];
    if (cell[0] == "box:width=0.5" && cell[1] == "H") {
      EXPECT_NEAR(v, x == 0 ? 1.0 : std::sin(kPi * 0.5 * x) / (kPi * 0.5 * x), 1e-14) << line;
    } else if (cell[0] == "box:width=0.5" && cell[1] == "h") {
      EXPECT_EQ(v, std::abs(x) <= 0.25 ? 2.0 : 0.0) << line;
    } else if (cell[0] == "gaussian:sigma=0.5,radius=1.5" && cell[1] == "h") {
      const double expected = std::abs(x) <= 1.5 ? std::exp(-2.0 * x * x) / gauss_norm : 0.0;
      EXPECT_NEAR(v, expected, 1e-14) << line;
    } else if (cell[0] == "comb") {
      EXPECT_NE(cell[1], "h");
      if (cell[1] == "delta") {
        EXPECT_EQ(x, 0.0);
      }
      if (cell[1] == "H") {
        EXPECT_EQ(v, 1.0);
      }
    }
  }
  EXPECT_GE(counts["box:width=0.5"]["h"], 100);
  EXPECT_GE(counts["box:width=0.5"]["H"], 100);
  EXPECT_GE(counts["gaussian:sigma=0.5,radius=1.5"]["h"], 100);
  EXPECT_EQ(counts["comb"]["delta"], 1);
  EXPECT_EQ(counts["comb"]["h"], 0);

  // No file: the CSV goes to stdout, without the table.
  const auto s = run_cli("filters --filter triangle --csv");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out.rfind("filter,curve,x,value\n", 0), 0u) << s.out.substr(0, 200);
  EXPECT_EQ(s.out.find("radius  "), std::string::npos);
}

// Issue 12 #3: a radius beyond kMaxFilterRadius (gaussian:sigma=1e308 gave an
// infinite one, whose NaN bracket never closed in the spatial path) is
// refused where the spec is parsed, with one line naming the parameter, in
// every command and both roles (temporal and spatial).
TEST(FilterBounds, RadiusBeyondTheBoundIsRefusedEverywhere) {
  const std::string dir = temp_dir("filter_bounds");
  const std::string scene = dir + "/s.json";
  std::ofstream(scene) << R"({"width": 8, "height": 8, "objects": [{"type": "fence", "period": 4}]})";
  const double max = accumcl::kMaxFilterRadius;
  const std::string limit = "at most " + shortest(max);
  struct Bad {
    std::string spec, token;
  };
  const std::vector<Bad> bad = {
      {"gaussian:sigma=1e308", "sigma=1e308"},
      {"gaussian:sigma=" + shortest(max / 3 * 1.001), "sigma="},  // its radius, 3 sigma, is over
      {"gaussian:sigma=1,radius=" + shortest(std::nextafter(max, 2 * max)), "radius="},
      {"gaussian:sigma=1e300,radius=1", "sigma=1e300"},
      {"box:width=" + shortest(2 * max * 1.001), "width="},
      {"triangle:radius=1e308", "radius=1e308"},
      {"bspline:radius=" + shortest(max + 1), "radius="},
      {"catmull-rom:radius=1e200", "radius=1e200"},
      {"mitchell:radius=1e20", "radius=1e20"},
      {"lanczos:a=1e308", "a=1e308"},
  };
  const std::vector<std::string> uses = {
      "render '" + scene + "' --out '" + dir + "/x.png' --samples 2 --filter ",
      "render '" + scene + "' --out '" + dir + "/x.png' --samples 2 --spatial ",
      "schedule --samples 4 --filter ",
      "schedule --samples 4 --filter box --joint --spatial ",
      "resample --in '" + dir + "/in.####.exr' --in-rate 4 --out '" + dir +
          "/o.####.exr' --out-rate 1 --filter ",
      "filters --filter ",
  };
  // Every use for the first two (the issue's example and a radius derived
  // from sigma); the parse is shared, so two uses cover the rest.
  for (std::size_t i = 0; i < bad.size(); ++i)
    for (std::size_t u = 0; u < uses.size(); ++u) {
      if (i >= 2 && u != 1 && u != 2) continue;
      const Bad& b = bad[i];
      const std::string& use = uses[u];
      const auto r = run_cli(use + "'" + b.spec + "'");
      EXPECT_EQ(r.status, 2) << use << b.spec << "\n" << r.err;
      EXPECT_NE(r.err.find("'" + b.token), std::string::npos) << use << b.spec << "\n" << r.err;
      EXPECT_NE(r.err.find(limit), std::string::npos) << use << b.spec << "\n" << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << use << b.spec << "\n" << r.err;
      EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
    }
  // Mitchell's B and C have their own bound (the cubic overflows far past it).
  for (const char* spec : {"mitchell:b=1e308", "mitchell:c=1e300"}) {
    const auto r = run_cli(std::string("schedule --samples 4 --filter '") + spec + "'");
    EXPECT_EQ(r.status, 2) << spec << "\n" << r.err;
    EXPECT_NE(r.err.find("at most " + shortest(accumcl::kMaxMitchellBC)), std::string::npos) << r.err;
  }
  // At the bound: accepted, and quick.
  for (const std::string& spec :
       {"triangle:radius=" + shortest(max), "box:width=" + shortest(2 * max), "gaussian:sigma=1,radius=" + shortest(max),
        "lanczos:a=" + shortest(max), "mitchell:b=" + shortest(accumcl::kMaxMitchellBC) + ",radius=" + shortest(max)}) {
    const auto r = run_cli("schedule --samples 4 --weighting importance --normalize exact --filter '" + spec + "' --spatial '" + spec + "' --joint");
    EXPECT_EQ(r.status, 0) << spec << "\n" << r.err;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << spec << "\n" << r.out;
    const auto f = parse_filter(spec);
    EXPECT_EQ(f->radius(), max) << spec;
    EXPECT_TRUE(std::isfinite(f->abs_integral())) << spec;
  }
}

// Issue 12 #4, #11: the figures' work is bounded (a radius of at most 100
// frames; samples x radius x max(fmax, 3) at most 4e6), so that `filters`
// answers within about a second; --fmax must be finite; a --plot into a
// directory that does not exist is one line, not Python's traceback.
TEST(FiltersCommand, WorkIsBoundedAndBadOptionsAreOneLine) {
  const std::string dir = temp_dir("filters_bounds");
  struct Bad {
    std::string args, words;
  };
  const std::vector<Bad> bad = {
      {"--filter gaussian --fmax nan --csv '" + dir + "/c.csv'", "--fmax"},
      {"--filter gaussian --fmax inf --csv '" + dir + "/c.csv'", "--fmax"},
      {"--filter gaussian --fmax -1", "--fmax"},
      {"--filter gaussian:sigma=1e4,radius=1e4", "at most 100 frames"},
      {"--filter lanczos:a=1000", "at most 100 frames"},
      {"--filter gaussian:sigma=34", "at most 100 frames"},  // radius 3 sigma = 102
      {"--filter box:width=201", "at most 100 frames"},
      {"--filter gaussian --fmax 1e6 --csv '" + dir + "/c.csv'", "too much work"},
      {"--filter lanczos:a=100 --samples 100000 --csv '" + dir + "/c.csv'", "too much work"},
      {"--filter gaussian --plot /nonexistent/dir/p.png", "no directory /nonexistent/dir"},
      {"--filter gaussian --plot '" + dir + "'", "is a directory"},
      {"--filter gaussian --csv /nonexistent/dir/c.csv", "no directory /nonexistent/dir"},
      {"--filter gaussian --csv '" + dir + "'", "is a directory"},
  };
  for (const Bad& b : bad) {
    const auto r = run_cli("filters " + b.args);
    EXPECT_EQ(r.status, 2) << b.args << "\n" << r.err;
    EXPECT_NE(r.err.find(b.words), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << b.args;  // refused before the table
    EXPECT_FALSE(std::filesystem::exists(dir + "/c.csv")) << b.args;
  }
  // At the bounds: quick, and every value finite.
  for (const std::string spec : {"lanczos:a=100", "gaussian:sigma=33", "gaussian:sigma=0.5,radius=100", "box:width=200"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_cli("filters --filter '" + spec + "' --csv '" + dir + "/ok.csv'");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 0) << spec << "\n" << r.err;
    EXPECT_LT(seconds, 20.0) << spec;  // about a second unloaded; a shared CI machine is slower
    const std::string csv = slurp(dir + "/ok.csv");
    EXPECT_GT(csv.size(), 1000u) << spec;
    EXPECT_EQ(csv.find("nan"), std::string::npos) << spec;
    EXPECT_EQ(csv.find("inf"), std::string::npos) << spec;
  }
  // The CSV is written under a temporary name and renamed: none is left.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"ok.csv"});
}

// ---------------------------------------------------------------------------
// Shutter curves (curve, trapezoid): piecewise linear, not even in general.

// The shutter curves of specs() and a few more.
std::vector<std::string> curve_specs() {
  std::vector<std::string> c;
  for (const std::string& spec : specs())
    if (spec.rfind("curve", 0) == 0 || spec.rfind("trapezoid", 0) == 0) c.push_back(spec);
  for (const char* more : {"curve:points=0/1;1/1", "curve:points=-1/0;-0.9/1;0/1;0.1/0.3;0.2/0",
                           "trapezoid:open=0,close=0.2,width=0.5", "trapezoid:open=0.6,close=1,width=3"})
    c.push_back(more);
  return c;
}

TEST(ShutterCurve, TransformMatchesQuadrature) {
  for (const std::string& spec : curve_specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const double r = f->radius();
    for (double fr : {0.0, 1e-7, 0.01, 0.1, 0.5, 1.0, 2.0, 3.0, 5.5, 17.0}) {
      const double w = 2.0 * kPi * fr;
      const double re = quad([&](double t) { return f->evaluate(t) * std::cos(w * t); }, -r, r, 1e-14, kinks(*f));
      const double im = quad([&](double t) { return -f->evaluate(t) * std::sin(w * t); }, -r, r, 1e-14, kinks(*f));
      const std::complex<double> h = f->transform(fr);
      EXPECT_NEAR(h.real(), re, 1e-12) << "f = " << fr;
      EXPECT_NEAR(h.imag(), im, 1e-12) << "f = " << fr;
      EXPECT_EQ(f->frequency_response(fr), h.real());
      if (f->is_even()) {
        EXPECT_EQ(h.imag(), 0.0);
      }
    }
    EXPECT_NEAR(f->transform(0.0).real(), 1.0, 1e-15);
  }
}

TEST(ShutterCurve, TransformClosedForms) {
  // A box from 0 to 1 (a shutter opening on the frame): sinc(f) e^(-i pi f).
  const auto open_on_frame = parse_filter("curve:points=0/1;1/1");
  EXPECT_FALSE(open_on_frame->is_even());
  // The symmetric trapezoid is a box of width 3/4 convolved with one of 1/4.
  const auto trap = parse_filter("trapezoid:open=0.25,close=0.75");
  EXPECT_TRUE(trap->is_even());
  for (double fr : {0.1, 0.37, 1.0, 2.5, 4.0}) {
    const std::complex<double> want = sinc(fr) * std::exp(std::complex<double>(0.0, -kPi * fr));
    EXPECT_NEAR(std::abs(open_on_frame->transform(fr) - want), 0.0, 1e-15) << fr;
    EXPECT_NEAR(trap->transform(fr).real(), sinc(0.75 * fr) * sinc(0.25 * fr), 1e-15) << fr;
  }
}

// The smallest t with F(t) >= u, by bisection over the support: of abs_cdf
// (checked against quadrature above) for u <= 1/2, of the tail integral of
// h from t to the end for u > 1/2, keeping the tail's relative precision
// where 1 - F would round to multiples of 1e-16. The tail: the trapezoid
// rule on each stretch between the curve's points, exact for linear h.
double bisect_inverse(const Filter& f, double u) {
  double lo = f.support_begin(), hi = f.support_end();
  const std::vector<double> pts = curve_points(f.spec());
  auto tail = [&](double t) {
    double sum = 0.0;
    for (std::size_t k = pts.size() - 1; k-- > 0;) {
      const double a = std::max(t, pts[k]), b = pts[k + 1];
      if (a < b) sum += 0.5 * (b - a) * (f.evaluate(a) + f.evaluate(b));
    }
    return sum;
  };
  for (int i = 0; i < 2000 && std::nextafter(lo, hi) < hi; ++i) {
    const double mid = lo + 0.5 * (hi - lo);
    const bool reached = u <= 0.5 ? f.abs_cdf(mid) >= u : tail(mid) <= 1.0 - u;
    (reached ? hi : lo) = mid;
  }
  return hi;
}

TEST(ShutterCurve, InverseCdfMatchesBisection) {
  for (const std::string& spec : curve_specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    double worst = 0.0;
    for (int i = 1; i < 2000; ++i) {
      const double u = i / 2000.0;
      worst = std::max(worst, std::abs(f->inverse_abs_cdf(u) - bisect_inverse(*f, u)));
    }
    for (double u : {1e-12, 1e-6, 1.0 - 1e-6, 1.0 - 1e-12})
      worst = std::max(worst, std::abs(f->inverse_abs_cdf(u) - bisect_inverse(*f, u)));
    EXPECT_LE(worst, 1e-12 * f->radius());
  }
}

TEST(ShutterCurve, ExactTableIsQuadratic) {
  for (const std::string& spec : curve_specs()) {
    SCOPED_TRACE(trace(spec));
    const auto f = parse_filter(spec);
    const accumcl::PiecewisePolynomial p = accumcl::tabulate_cdf(*f);
    EXPECT_EQ(p.degree, 2);
    EXPECT_EQ(p.knots, f->breakpoints());
  }
}

TEST(ShutterCurve, NormalisedWhateverTheWeightsScale) {
  const auto a = parse_filter("curve:points=0/0;0.3/2;1/1");
  const auto b = parse_filter("curve:points=0/0;0.3/20;1/10");
  // Area of the weights as given: 0.3 * 2 / 2 + 0.7 * 1.5 = 1.35.
  EXPECT_NEAR(a->evaluate(0.3), 2.0 / 1.35, 1e-15);
  for (double t : {0.1, 0.3, 0.55, 0.99}) EXPECT_NEAR(a->evaluate(t), b->evaluate(t), 1e-15);
  EXPECT_EQ(a->support_begin(), 0.0);
  EXPECT_EQ(a->support_end(), 1.0);
  EXPECT_EQ(a->radius(), 1.0);
  EXPECT_FALSE(a->is_even());
}

// Where a curve and a box or triangle describe the same shutter, they are the
// same filter: bit for bit where the arithmetic allows (box of any width, the
// unit triangle), to rounding otherwise.
TEST(ShutterCurve, EqualsBoxAndTriangle) {
  struct Case {
    const char *curve, *filter;
    bool bitwise;
  };
  for (const Case& c : {Case{"curve:points=-0.5/1;0.5/1", "box", true},
                        Case{"curve:points=-0.15/1;0.15/1", "box:width=0.3", true},
                        Case{"curve:points=-0.15/7;0.15/7", "box:width=0.3", false},
                        Case{"trapezoid:open=0,close=1,width=0.3", "box:width=0.3", true},
                        Case{"trapezoid", "box", true},
                        Case{"curve:points=-1/0;0/1;1/0", "triangle", true},
                        Case{"trapezoid:open=0.5,close=0.5,width=2", "triangle", true},
                        Case{"curve:points=-2.5/0;0/3;2.5/0", "triangle:radius=2.5", false},
                        Case{"trapezoid:open=0.5,close=0.5,width=0.6", "triangle:radius=0.3", false}}) {
    SCOPED_TRACE(std::string(c.curve) + " vs " + c.filter);
    const auto f = parse_filter(c.curve), g = parse_filter(c.filter);
    EXPECT_EQ(f->radius(), g->radius());
    EXPECT_EQ(f->support_begin(), g->support_begin());
    EXPECT_EQ(f->support_end(), g->support_end());
    EXPECT_TRUE(f->is_even());
    const double r = g->radius(), tol = c.bitwise ? 0.0 : 4e-16 / r;
    for (int i = -1100; i <= 1100; ++i) {
      const double t = r * i / 1000.0, u = (i + 1100) / 2200.0;
      EXPECT_NEAR(f->evaluate(t), g->evaluate(t), tol) << t;
      EXPECT_NEAR(f->abs_cdf(t), g->abs_cdf(t), c.bitwise ? 1e-16 : 4e-16) << t;
      EXPECT_NEAR(f->inverse_abs_cdf(u), g->inverse_abs_cdf(u), c.bitwise ? 0.0 : 1e-15 * r) << u;
    }
    for (double fr : {0.3, 1.0, 2.7}) EXPECT_NEAR(f->frequency_response(fr), g->frequency_response(fr), 1e-15);
  }
}

TEST(ShutterCurve, BadPointsNameTheProblem) {
  struct Case {
    const char *spec, *says;
  };
  for (const Case& c : {Case{"curve:points=0/1", "at least two points"},
                        Case{"curve:points=0/1;0.5/1;0.2/1", "t must increase"},
                        Case{"curve:points=0/1;0/1", "t must increase"},
                        Case{"curve:points=0/0;0.5/0;1/0", "every weight of the shutter curve is zero"},
                        Case{"curve:points=0/1;1/-0.5", "negative"},
                        Case{"curve:points=0/1;x/1", "'x/1' is not a number"},
                        Case{"curve:points=0/1;1", "'1' is not a point t/weight"},
                        Case{"curve:points=0/1;1/2/3", "not a point"},
                        Case{"curve:points=0/1;inf/1", "infinite"},
                        Case{"curve:points=0/1;2e4/1", "beyond 10000 frames"},
                        Case{"curve:points=0/1;1e-9/1", "spans less than"},
                        // Areas and slopes beyond double range (an infinite area made every h zero).
                        Case{"curve:points=0/1e308;1/1e308", "point 2 '1/1e+308': the area under the shutter curve overflows"},
                        Case{"curve:points=0/1e308;1/1e308;2/1e308", "overflows double range"},
                        Case{"curve:points=0/0;1e-300/1e10;1/0", "slope from the point before overflows"},
                        Case{"curve:points=0/1;1/1,file=a.csv", "both points= and file="},
                        Case{"curve:file=", "empty file="},
                        Case{"curve:file=/no/such/shutter.csv", "cannot open"},
                        Case{"trapezoid:open=0.7,close=0.2", "0 <= open <= close <= 1"},
                        Case{"trapezoid:close=1.5", "0 <= open <= close <= 1"}}) {
    SCOPED_TRACE(c.spec);
    try {
      parse_filter(c.spec);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.says), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  EXPECT_EQ(parse_filter("trapezoid:width=0")->name(), "comb");
}

TEST(ShutterCurve, ReadsACsvFile) {
  const std::string dir = temp_dir("shutter_csv");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string good = write("good.csv", "t,weight\n# opening and closing ramps\n0, 0\n0.1,1\n\n0.9,1\r\n1,0\n");
  const auto f = parse_filter("curve:file=" + good);
  const auto same = parse_filter("curve:points=0/0;0.1/1;0.9/1;1/0");
  EXPECT_EQ(f->spec(), "curve:file=" + good);
  EXPECT_EQ(parse_filter(f->spec())->evaluate(0.05), f->evaluate(0.05));
  for (double t : {0.0, 0.05, 0.5, 0.93}) EXPECT_EQ(f->evaluate(t), same->evaluate(t));
  for (double u : {0.01, 0.5, 0.99}) EXPECT_EQ(f->inverse_abs_cdf(u), same->inverse_abs_cdf(u));
  struct Case {
    std::string file, says;
  };
  for (const Case& c : {Case{write("malformed.csv", "0,0\n0.5,x\n1,0\n"), "malformed.csv:2: '0.5,x' is not two numbers"},
                        Case{write("three.csv", "0,0,1\n1,1,1\n"), "three.csv:2: '1,1,1' is not two numbers"},
                        Case{write("unsorted.csv", "0,1\n1,1\n0.5,1\n"), "unsorted.csv:3: t must increase"},
                        Case{write("single.csv", "0,1\n"), "at least two points"},
                        Case{write("empty.csv", ""), "at least two points"},
                        Case{write("zero.csv", "0,0\n1,0\n"), "every weight"},
                        Case{write("negative.csv", "0,1\n1,-1\n"), "negative.csv:2: the weight is negative"},
                        Case{dir + "/missing.csv", "cannot open (No such file or directory)"},
                        Case{dir, "is a directory"}}) {
    SCOPED_TRACE(c.file);
    const auto r = run_cli("filters --filter 'curve:file=" + c.file + "'");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// A curve file is read within 2^16 points and 16 MiB: /dev/zero (once read
// until memory ran out: 3.8 GB in 8 s) and a file one point over are refused
// as they pass the bound, naming the file and the bound; one at the bound is
// taken.
TEST(ShutterCurve, FileIsReadWithinItsBounds) {
  const std::string dir = temp_dir("shutter_csv_bounds");
  const auto t0 = std::chrono::steady_clock::now();
  const auto zero = run_cli("filters --filter curve:file=/dev/zero");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(zero.status, 2) << zero.err;
  EXPECT_EQ(std::count(zero.err.begin(), zero.err.end(), '\n'), 1) << zero.err;
  EXPECT_NE(zero.err.find("shutter curve file '/dev/zero': longer than 16777216 bytes"), std::string::npos) << zero.err;
  EXPECT_LT(seconds, 10.0);  // 16 MiB, then the refusal (the command's start-up included)
  auto write = [&](const std::string& name, std::size_t points) {
    std::ofstream out(dir + "/" + name);
    out << "t,weight\n";
    for (std::size_t i = 0; i < points; ++i) out << 0.0625 * double(i) << ",1\n";
    return dir + "/" + name;
  };
  const std::string at = write("at.csv", 65536), over = write("over.csv", 65537);
  const auto ok = run_cli("schedule --samples 4 --filter 'curve:file=" + at + "'");
  EXPECT_EQ(ok.status, 0) << ok.err;
  const auto r = run_cli("filters --filter 'curve:file=" + over + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("shutter curve file '" + over + "': more than 65536 points (line 65538)"), std::string::npos)
      << r.err;
  // Within the points, past the bytes (comments): refused at 16 MiB too.
  {
    std::ofstream out(dir + "/comments.csv");
    out << "0,1\n1,1\n";
    const std::string comment = "# " + std::string(1000, 'c') + "\n";
    for (int i = 0; i < 17 * 1024; ++i) out << comment;
  }
  const auto c = run_cli("filters --filter 'curve:file=" + dir + "/comments.csv'");
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("comments.csv': longer than 16777216 bytes"), std::string::npos) << c.err;
}

TEST(FiltersCommand, ShutterCurveFiguresAndCsv) {
  const auto r = run_cli("filters --filter 'curve:points=0/1;1/1' --filter trapezoid:open=0.25,close=0.75");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto c = row_for(r.out, "curve:points=0/1;1/1");
  ASSERT_EQ(c.size(), 9u) << r.out;
  EXPECT_EQ(c[1], "1");                                            // radius: the larger end
  EXPECT_EQ(c[4], g6(std::abs(sinc(0.5))));                       // |H(0.5)|
  EXPECT_EQ(c[8], row_for(run_cli("filters --filter box").out, "box:width=1")[8]);  // |H| is the box's
  EXPECT_NE(r.out.find("(curve:points=0/1;1/1 is not even, over [0, 1]: its H columns are |H(f)|)"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("(trapezoid"), std::string::npos) << r.out;  // even: real H, no note
  const auto t = row_for(r.out, "trapezoid:open=0.25,close=0.75,width=1");
  ASSERT_EQ(t.size(), 9u) << r.out;
  EXPECT_EQ(t[6], g6(sinc(0.75 * 2.0) * sinc(0.25 * 2.0)));  // H(2), negative
  // The CSV: Re H as H, Im H as Hi, h sampled at both edges of [0, 1].
  const auto csv = run_cli("filters --filter 'curve:points=0/1;1/1' --csv --samples 5");
  ASSERT_EQ(csv.status, 0) << csv.err;
  EXPECT_NE(csv.out.find("\"curve:points=0/1;1/1\",h,0,1\n"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find("\"curve:points=0/1;1/1\",h,-4.9406564584124654e-324,0\n"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find("\"curve:points=0/1;1/1\",Hi,1,"), std::string::npos) << csv.out;
  const auto box = run_cli("filters --filter box --csv --samples 5");
  EXPECT_EQ(box.out.find(",Hi,"), std::string::npos);
}

TEST(FiltersCommand, PlotWritesAPng) {
  const std::string dir = temp_dir("filters_plot");
  const std::string png = dir + "/filters.png";
  const auto r = run_cli("filters --filter comb --filter box:width=0.5 --filter gaussian --plot '" + png + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

}  // namespace
