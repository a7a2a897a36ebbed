// Temporal (and spatial) reconstruction filters. See docs/filters.md for the
// formulas and the accuracy of each part.
//
// Every filter here is even, so the CDF of |h| is built from its tail
// T(y) = (1/A) * integral_y^R |h|, y in [0, R], A = integral of |h|:
// F(t) = T(-t) for t <= 0 and 1 - T(t) for t > 0. Working with the tail keeps
// full relative precision near both ends of the support (u near 0 and near 1).
#include "accumcl/filter.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <functional>

namespace accumcl {
namespace {

constexpr double kPi = std::numbers::pi;

// A filter whose scale (box width, triangle/cubic radius, Gaussian sigma or
// radius, Lanczos a) is below this, in frames (pixels for a spatial filter),
// is the comb: kernels hold time in fp32, whose resolution at frame 16 is already
// about 1e-6 frames, so a narrower filter cannot be told apart from a delta.
constexpr double kMinScale = 1e-6;

// Lanczos is tabulated in cells of 1/16 frame; larger a is refused.
constexpr double kMaxLanczosA = 1e4;

// ---------------------------------------------------------------------------
// Numerical helpers

// Shortest decimal text that reads back to the same double.
std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

double sinc(double x) {
  const double px = kPi * x;
  if (std::abs(px) < 1e-4) return 1.0 - px * px / 6.0 + px * px * px * px / 120.0;
  return std::sin(px) / px;
}

// N-point Gauss-Legendre rule on [-1, 1], nodes found by Newton's method on
// the Legendre recurrence (exact for polynomials of degree 2N - 1).
template <int N>
struct GaussLegendre {
  std::array<double, N> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < N; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (N + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= N; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-17) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

template <int N>
const GaussLegendre<N>& gauss_legendre() {
  static const GaussLegendre<N> rule;
  return rule;
}

// Integral of f over [a, b] split into `panels` equal N-point Gauss-Legendre
// panels (N = 20 unless said).
template <int N = 20, class F>
double integrate(const F& f, double a, double b, long panels = 1) {
  const GaussLegendre<N>& g = gauss_legendre<N>();
  const double len = (b - a) / static_cast<double>(panels);
  double total = 0.0;
  for (long p = 0; p < panels; ++p) {
    const double lo = a + len * static_cast<double>(p);
    const double mid = lo + 0.5 * len, half = 0.5 * len;
    double s = 0.0;
    for (int i = 0; i < N; ++i) s += g.w[i] * f(mid + half * g.x[i]);
    total += s * half;
  }
  return total;
}

// Panels so that each covers at most `max_len` of [a, b] (at least one).
long panel_count(double length, double max_len) {
  constexpr double kMaxPanels = 1 << 22;
  return static_cast<long>(std::clamp(std::ceil(length / max_len), 1.0, kMaxPanels));
}

// ---------------------------------------------------------------------------
// The shared shape: an even filter with a monotone tail.

class EvenFilter : public Filter {
 public:
  double abs_cdf(double t) const override {
    if (std::isnan(t)) return t;
    const double r = radius();
    if (t <= -r) return 0.0;
    if (t >= r) return 1.0;
    return t <= 0.0 ? Tail(-t) : 1.0 - Tail(t);
  }

  double inverse_abs_cdf(double u) const override {
    if (std::isnan(u)) return u;
    const double r = radius();
    if (u <= 0.0) return -r;
    if (u >= 1.0) return r;
    if (u == 0.5) return 0.0;
    if (u < 0.5) {
      // The smallest t = -y with Tail(y) >= u: the largest such y.
      const double y = SolveTail(u, true);
      return y == 0.0 ? 0.0 : -y;
    }
    // The smallest t = y with 1 - Tail(y) >= u; 1 - u is exact for u >= 1/2.
    return SolveTail(1.0 - u, false);
  }

 protected:
  // (1/A) * integral_y^R |h|, y in [0, R]; Tail(0) = 1/2.
  virtual double Tail(double y) const = 0;
  // |h(y)| / A = -Tail'(y).
  virtual double Density(double y) const = 0;
  // An interval [lo, hi] of y with Tail(lo) >= v >= Tail(hi).
  virtual void Bracket(double v, double* lo, double* hi) const {
    (void)v;
    *lo = 0.0;
    *hi = radius();
  }

  // Solves Tail(y) = v for y in [0, R], v in (0, 1/2]: Newton's method kept
  // inside a shrinking bracket (bisection whenever a step leaves it), then a
  // walk of a few units in the last place to the exact answer in floating
  // point: the largest y with Tail(y) >= v (`largest_above`), else the
  // smallest y with Tail(y) <= v. So the inverse is monotone to the last bit
  // wherever the computed Tail is.
  double SolveTail(double v, bool largest_above) const {
    double lo, hi;
    Bracket(v, &lo, &hi);
    const double t_lo = Tail(lo), t_hi = Tail(hi);
    double y;
    if (t_lo <= v) {
      y = lo;
    } else if (t_hi >= v) {
      y = hi;
    } else {
      // Start from the secant through the bracket's ends.
      y = lo + (t_lo - v) / (t_lo - t_hi) * (hi - lo);
      if (!(y > lo && y < hi)) y = 0.5 * (lo + hi);
      double step_before = hi - lo, step = hi - lo;
      for (int it = 0; it < 400; ++it) {
        const double g = Tail(y) - v;
        if (g == 0.0) break;
        if (g > 0.0) lo = y;  // the tail decreases: y is still too small
        else hi = y;
        if (std::nextafter(lo, hi) >= hi) break;
        const double d = Density(y);
        double next = d > 0.0 ? y + g / d : lo - 1.0;
        // Bisect when Newton leaves the bracket or converges slowly (as at
        // a high-order zero of h, like the B-spline's end).
        if (!(next > lo && next < hi) || std::abs(next - y) > 0.5 * step_before) next = 0.5 * (lo + hi);
        step_before = step;
        step = std::abs(next - y);
        if (next == y) break;
        const bool tiny = std::abs(next - y) <= 2.0 * std::numeric_limits<double>::epsilon() * std::abs(y);
        y = next;
        if (tiny) break;
      }
    }
    // Polish: bracket y between neighbours a < b where `ahead` flips from
    // true to false (steps doubling from one unit in the last place), then
    // bisect until a and b are adjacent doubles.
    const double top = radius();
    auto ahead = [&](double x) { return largest_above ? Tail(x) >= v : Tail(x) > v; };
    double a, b;
    double step = std::max(std::nextafter(y, top + 1.0) - y, std::numeric_limits<double>::epsilon() * 1e-3 * top);
    if (ahead(y)) {
      a = y;
      for (;;) {
        b = std::min(a + step, top);
        if (b == a || !ahead(b)) break;
        a = b;
        step *= 2.0;
      }
      if (b == a) return a;
    } else {
      b = y;
      for (;;) {
        a = std::max(b - step, 0.0);
        if (a == b) return largest_above ? a : b;
        if (ahead(a)) break;
        b = a;
        step *= 2.0;
      }
    }
    for (int it = 0; it < 1100; ++it) {
      const double m = a + 0.5 * (b - a);
      if (m <= a || m >= b) break;
      (ahead(m) ? a : b) = m;
    }
    return largest_above ? a : b;
  }
};

// ---------------------------------------------------------------------------
// comb: a delta at t = 0.

class Comb final : public Filter {
 public:
  std::string name() const override { return "comb"; }
  std::string spec() const override { return "comb"; }
  double radius() const override { return 0.0; }
  double evaluate(double) const override { return 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  double abs_cdf(double t) const override { return std::isnan(t) ? t : (t < 0.0 ? 0.0 : 1.0); }
  double inverse_abs_cdf(double u) const override { return std::isnan(u) ? u : 0.0; }
  double frequency_response(double) const override { return 1.0; }
};

// ---------------------------------------------------------------------------
// box: 1/w on |t| <= w/2.

class Box final : public EvenFilter {
 public:
  explicit Box(double width) : w_(width) {}
  std::string name() const override { return "box"; }
  std::string spec() const override { return "box:width=" + format_number(w_); }
  double radius() const override { return 0.5 * w_; }
  double evaluate(double t) const override { return std::abs(t) <= 0.5 * w_ ? 1.0 / w_ : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  double inverse_abs_cdf(double u) const override {
    if (std::isnan(u)) return u;
    const double r = 0.5 * w_;
    if (u <= 0.0) return -r;
    if (u >= 1.0) return r;
    return u <= 0.5 ? -r + u * w_ : r - (1.0 - u) * w_;
  }
  double frequency_response(double f) const override { return sinc(f * w_); }

 protected:
  double Tail(double y) const override { return (0.5 * w_ - y) / w_; }
  double Density(double) const override { return 1.0 / w_; }

 private:
  double w_;
};

// ---------------------------------------------------------------------------
// triangle: (1 - |t|/R)/R.

class Triangle final : public EvenFilter {
 public:
  explicit Triangle(double radius) : r_(radius) {}
  std::string name() const override { return "triangle"; }
  std::string spec() const override { return "triangle:radius=" + format_number(r_); }
  double radius() const override { return r_; }
  double evaluate(double t) const override {
    const double a = std::abs(t);
    return a < r_ ? (1.0 - a / r_) / r_ : 0.0;
  }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  double inverse_abs_cdf(double u) const override {
    if (std::isnan(u)) return u;
    if (u <= 0.0) return -r_;
    if (u >= 1.0) return r_;
    // Tail(y) = (R - y)^2 / (2 R^2).
    return u <= 0.5 ? -r_ + r_ * std::sqrt(2.0 * u) : r_ - r_ * std::sqrt(2.0 * (1.0 - u));
  }
  double frequency_response(double f) const override {
    const double s = sinc(f * r_);
    return s * s;
  }

 protected:
  double Tail(double y) const override {
    const double d = (r_ - y) / r_;
    return 0.5 * d * d;
  }
  double Density(double y) const override { return (1.0 - y / r_) / r_; }

 private:
  double r_;
};

// ---------------------------------------------------------------------------
// gaussian: exp(-t^2 / 2 sigma^2) on |t| <= R, renormalised.

class Gaussian final : public EvenFilter {
 public:
  Gaussian(double sigma, double radius) : s_(sigma), r_(radius) {
    z_ = 2.0 * RawTail(0.0);
    // Tail at evenly spaced nodes, to bracket the inverse CDF tightly.
    for (int i = 0; i <= kNodes; ++i) node_tail_[i] = i == kNodes ? 0.0 : Tail(r_ * i / kNodes);
  }
  std::string name() const override { return "gaussian"; }
  std::string spec() const override {
    return "gaussian:sigma=" + format_number(s_) + ",radius=" + format_number(r_);
  }
  double radius() const override { return r_; }
  double evaluate(double t) const override { return std::abs(t) <= r_ ? G(t) / z_ : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  // Composite Gauss-Legendre over [0, R]; panels no longer than sigma or
  // half a period of the cosine, which keeps the error near 1e-15.
  double frequency_response(double f) const override {
    f = std::abs(f);
    double len = std::min(s_, r_);
    if (f > 0.0) len = std::min(len, 0.5 / f);
    const double w = 2.0 * kPi * f;
    return 2.0 * integrate([&](double t) { return G(t) * std::cos(w * t); }, 0.0, r_,
                           panel_count(r_, len)) /
           z_;
  }

 protected:
  double Tail(double y) const override { return RawTail(y) / z_; }
  double Density(double y) const override { return G(y) / z_; }
  void Bracket(double v, double* lo, double* hi) const override {
    const auto it = std::upper_bound(node_tail_.begin(), node_tail_.end(), v, std::greater<>());
    const long k = std::clamp<long>(it - node_tail_.begin(), 1, kNodes);
    *lo = r_ * (k - 1) / kNodes;
    *hi = k == kNodes ? r_ : r_ * k / kNodes;
  }

 private:
  static constexpr int kNodes = 64;
  double G(double t) const { return std::exp(-0.5 * (t / s_) * (t / s_)); }
  // integral_y^R G: by quadrature over a short interval (no cancellation near
  // y = R), else by erf/erfc differences whose arguments are far apart.
  double RawTail(double y) const {
    if (r_ - y <= s_) return integrate([&](double t) { return G(t); }, y, r_);
    const double k = s_ * std::sqrt(0.5 * kPi);
    const double a = y / (s_ * std::numbers::sqrt2), b = r_ / (s_ * std::numbers::sqrt2);
    return a >= 0.5 ? k * (std::erfc(a) - std::erfc(b)) : k * (std::erf(b) - std::erf(a));
  }

  double s_, r_, z_ = 1.0;
  std::array<double, kNodes + 1> node_tail_{};
};

// ---------------------------------------------------------------------------
// Mitchell-Netravali cubics: h(t) = (2/R) k(2t/R), k piecewise cubic on
// |x| < 1 and 1 <= |x| < 2; bspline (B=1, C=0) and catmull-rom (B=0, C=1/2)
// are presets of the same class.

using Cubic = std::array<double, 4>;  // ascending powers

double eval_cubic(const Cubic& p, double x) { return ((p[3] * x + p[2]) * x + p[1]) * x + p[0]; }

// Roots of p in the open interval (a, b), ascending: split at the critical
// points, then bisect every monotone piece whose ends differ in sign.
std::vector<double> cubic_roots(const Cubic& p, double a, double b) {
  std::vector<double> knots{a};
  const double qa = 3.0 * p[3], qb = 2.0 * p[2], qc = p[1];  // p'
  std::vector<double> crit;
  if (qa != 0.0) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc > 0.0) {
      const double sq = std::sqrt(disc);
      const double q = -0.5 * (qb + std::copysign(sq, qb));
      crit.push_back(q / qa);
      if (q != 0.0) crit.push_back(qc / q);
    }
  } else if (qb != 0.0) {
    crit.push_back(-qc / qb);
  }
  std::sort(crit.begin(), crit.end());
  for (double c : crit)
    if (c > a && c < b) knots.push_back(c);
  knots.push_back(b);
  std::vector<double> roots;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    double lo = knots[i], hi = knots[i + 1];
    double flo = eval_cubic(p, lo), fhi = eval_cubic(p, hi);
    if (flo == 0.0 || fhi == 0.0 || (flo < 0.0) == (fhi < 0.0)) continue;
    for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      const double fm = eval_cubic(p, mid);
      if (fm == 0.0) {
        lo = hi = mid;
        break;
      }
      if ((fm < 0.0) == (flo < 0.0)) lo = mid, flo = fm;
      else hi = mid;
    }
    const double r = 0.5 * (lo + hi);
    if (r > a && r < b) roots.push_back(r);
  }
  return roots;
}

class Mitchell final : public EvenFilter {
 public:
  Mitchell(std::string name, double b, double c, double radius)
      : name_(std::move(name)), b_(b), c_(c), r_(radius), s_(2.0 / radius) {
    const Cubic inner{(6.0 - 2.0 * b) / 6.0, 0.0, (-18.0 + 12.0 * b + 6.0 * c) / 6.0,
                      (12.0 - 9.0 * b - 6.0 * c) / 6.0};
    const Cubic outer{(8.0 * b + 24.0 * c) / 6.0, (-12.0 * b - 48.0 * c) / 6.0,
                      (6.0 * b + 30.0 * c) / 6.0, (-b - 6.0 * c) / 6.0};
    pieces_ = {Piece{0.0, 1.0, inner}, Piece{1.0, 2.0, outer}};
    for (const Piece& pc : pieces_) {
      std::vector<double> cuts{pc.a};
      for (double r : cubic_roots(pc.p, pc.a, pc.b)) cuts.push_back(r);
      cuts.push_back(pc.b);
      for (std::size_t i = 0; i + 1 < cuts.size(); ++i) segs_.push_back(MakeSegment(pc.p, cuts[i], cuts[i + 1]));
    }
    tail_.assign(segs_.size() + 1, 0.0);
    double signed_half = 0.0;
    for (std::size_t i = segs_.size(); i-- > 0;) {
      const double area = segs_[i].Area(segs_[i].b - segs_[i].a);
      tail_[i] = tail_[i + 1] + std::abs(area);
      signed_half += area;
    }
    abs_ = 2.0 * tail_[0];
    integral_ = 2.0 * signed_half;
  }

  std::string name() const override { return name_; }
  std::string spec() const override {
    if (name_ == "mitchell")
      return "mitchell:b=" + format_number(b_) + ",c=" + format_number(c_) + ",radius=" + format_number(r_);
    return name_ + ":radius=" + format_number(r_);
  }
  double radius() const override { return r_; }
  double evaluate(double t) const override { return s_ * K(s_ * t); }
  double integral() const override { return integral_; }
  double abs_integral() const override { return abs_; }

  // H(f) = K(f R / 2), K the transform of k: each cubic piece integrated
  // against cos(w x) in closed form (a power series in w for small w, where
  // the closed form would cancel).
  double frequency_response(double f) const override {
    const double w = 2.0 * kPi * std::abs(f) / s_;
    double total = 0.0;
    for (const Piece& pc : pieces_) total += CosIntegral(pc.p, pc.a, pc.b, w);
    return 2.0 * total;
  }

 protected:
  double Tail(double y) const override {
    const double x = std::min(s_ * y, 2.0);
    std::size_t j = 0;
    while (j + 1 < segs_.size() && x >= segs_[j].b) ++j;
    const Segment& sg = segs_[j];
    return (tail_[j + 1] + std::abs(sg.Area(sg.b - x))) / abs_;
  }
  double Density(double y) const override { return s_ * std::abs(K(s_ * y)) / abs_; }
  void Bracket(double v, double* lo, double* hi) const override {
    const double target = v * abs_;
    std::size_t j = 0;
    while (j + 1 < segs_.size() && tail_[j + 1] >= target) ++j;
    *lo = segs_[j].a / s_;
    *hi = segs_[j].b / s_;
  }

 private:
  struct Piece {
    double a, b;
    Cubic p;
  };
  // A stretch [a, b] of one piece where k keeps its sign; q(s) = p(b - s), so
  // the integral from b - d to b is a polynomial in d with no cancellation.
  struct Segment {
    double a, b;
    Cubic q;
    double Area(double d) const {
      return d * (q[0] + d * (q[1] / 2.0 + d * (q[2] / 3.0 + d * q[3] / 4.0)));
    }
  };

  static Segment MakeSegment(const Cubic& p, double a, double b) {
    // Taylor coefficients of p at b, then s -> -s.
    const double c0 = eval_cubic(p, b);
    const double c1 = p[1] + 2.0 * p[2] * b + 3.0 * p[3] * b * b;
    const double c2 = p[2] + 3.0 * p[3] * b;
    const double c3 = p[3];
    return Segment{a, b, Cubic{c0, -c1, c2, -c3}};
  }

  double K(double x) const {
    const double a = std::abs(x);
    if (a >= 2.0) return 0.0;
    return eval_cubic(a < 1.0 ? pieces_[0].p : pieces_[1].p, a);
  }

  // integral_a^b p(x) cos(w x) dx.
  static double CosIntegral(const Cubic& p, double a, double b, double w) {
    if (w * b <= 2.0) {
      // sum_k (-1)^k w^2k / (2k)! * integral_a^b p(x) x^2k dx
      double total = 0.0, coef = 1.0;
      for (int k = 0; k < 40; ++k) {
        double mom = 0.0;
        for (int n = 0; n < 4; ++n) {
          const int e = n + 2 * k + 1;
          mom += p[n] * (std::pow(b, e) - std::pow(a, e)) / e;
        }
        const double term = coef * mom;
        total += term;
        if (std::abs(term) < 1e-18 * std::abs(total) && k > 2) break;
        coef *= -w * w / ((2.0 * k + 1.0) * (2.0 * k + 2.0));
      }
      return total;
    }
    // F(x) = sin(wx)(p/w - p''/w^3) + cos(wx)(p'/w^2 - p'''/w^4)
    auto anti = [&](double x) {
      const double p0 = eval_cubic(p, x);
      const double p1 = p[1] + 2.0 * p[2] * x + 3.0 * p[3] * x * x;
      const double p2 = 2.0 * p[2] + 6.0 * p[3] * x;
      const double p3 = 6.0 * p[3];
      const double w2 = w * w;
      return std::sin(w * x) * (p0 - p2 / w2) / w + std::cos(w * x) * (p1 - p3 / w2) / w2;
    };
    return anti(b) - anti(a);
  }

  std::string name_;
  double b_, c_, r_, s_;
  std::vector<Piece> pieces_;
  std::vector<Segment> segs_;
  std::vector<double> tail_;  // tail_[j] = integral of |k| from segs_[j].a to 2
  double abs_ = 1.0, integral_ = 1.0;
};

// ---------------------------------------------------------------------------
// lanczos: sinc(t) sinc(t/a) on |t| < a, renormalised.
//
// Tabulated: h changes sign only at the integers, so the support splits into
// unit stretches of one sign, each cut into 16 cells. The integral of |h| over
// every cell is computed once by 20-point Gauss-Legendre (error below 1e-16
// on a cell of length 1/16) and summed into a table of the tail at the cell
// edges. Tail(y) is the table entry at the next edge plus an 8-point
// Gauss-Legendre integral from y to that edge (again below 1e-16 for an
// analytic integrand on 1/16 of a frame). The table's edges bracket the
// inverse CDF, which Newton's method then refines.

class Lanczos final : public EvenFilter {
 public:
  explicit Lanczos(double a) : a_(a) {
    const long n = static_cast<long>(std::ceil(a_));
    std::vector<double> cell_area;
    for (long j = 0; j < n; ++j) {
      const double lo = static_cast<double>(j), hi = std::min(static_cast<double>(j + 1), a_);
      for (int k = 0; k < kCellsPerUnit; ++k) {
        const double c0 = lo + (hi - lo) * k / kCellsPerUnit;
        const double c1 = k + 1 == kCellsPerUnit ? hi : lo + (hi - lo) * (k + 1) / kCellsPerUnit;
        const double area = integrate([this](double t) { return Raw(t); }, c0, c1);
        edge_y_.push_back(c0);
        cell_area.push_back(area);
      }
    }
    edge_y_.push_back(a_);
    edge_tail_.assign(edge_y_.size(), 0.0);
    // Signed and absolute sums in the same order, so a filter without
    // negative cells has a negative area of exactly 0.
    double signed_half = 0.0;
    for (std::size_t i = cell_area.size(); i-- > 0;) {
      edge_tail_[i] = edge_tail_[i + 1] + std::abs(cell_area[i]);
      signed_half += cell_area[i];
    }
    z_ = 2.0 * signed_half;
    abs_raw_ = 2.0 * edge_tail_[0];
    for (double& e : edge_tail_) e /= abs_raw_;
  }

  std::string name() const override { return "lanczos"; }
  std::string spec() const override { return "lanczos:a=" + format_number(a_); }
  double radius() const override { return a_; }
  double evaluate(double t) const override { return std::abs(t) < a_ ? Raw(t) / z_ : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return abs_raw_ / z_; }
  // Composite 20-point Gauss-Legendre over [0, a], panels no longer than
  // half a frame or half a period of the cosine.
  double frequency_response(double f) const override {
    f = std::abs(f);
    const double len = f > 0.0 ? std::min(0.5, 0.5 / f) : 0.5;
    const double w = 2.0 * kPi * f;
    return 2.0 * integrate([&](double t) { return Raw(t) * std::cos(w * t); }, 0.0, a_,
                           panel_count(a_, len)) /
           z_;
  }

 protected:
  double Tail(double y) const override {
    if (y >= a_) return 0.0;
    if (y <= 0.0) return edge_tail_[0];
    const std::size_t i = Cell(y);
    const double part = integrate<8>([this](double t) { return Raw(t); }, y, edge_y_[i + 1]);
    return edge_tail_[i + 1] + std::abs(part) / abs_raw_;
  }
  double Density(double y) const override { return std::abs(Raw(y)) / abs_raw_; }
  void Bracket(double v, double* lo, double* hi) const override {
    // The first edge whose tail is below v; the answer lies in the cell before it.
    const auto it = std::upper_bound(edge_tail_.begin(), edge_tail_.end(), v, std::greater<>());
    const std::size_t k = std::clamp<std::size_t>(it - edge_tail_.begin(), 1, edge_y_.size() - 1);
    *lo = edge_y_[k - 1];
    *hi = edge_y_[k];
  }

 private:
  static constexpr int kCellsPerUnit = 16;
  double Raw(double t) const { return sinc(t) * sinc(t / a_); }
  // The cell [edge_y_[i], edge_y_[i + 1]) holding y, 0 <= y < a.
  std::size_t Cell(double y) const {
    const auto it = std::upper_bound(edge_y_.begin(), edge_y_.end(), y);
    return std::min<std::size_t>(it - edge_y_.begin(), edge_y_.size() - 1) - 1;
  }

  double a_;
  std::vector<double> edge_y_;     // cell edges, increasing, last = a
  std::vector<double> edge_tail_;  // Tail at each edge (normalised)
  double z_ = 1.0, abs_raw_ = 1.0;
};

// ---------------------------------------------------------------------------
// Parsing

struct Kind {
  const char* name;  // canonical
  std::vector<const char*> keys;
};

const std::vector<Kind>& kinds() {
  static const std::vector<Kind> k{
      {"comb", {}},
      {"box", {"width"}},
      {"triangle", {"radius"}},
      {"gaussian", {"sigma", "radius"}},
      {"bspline", {"radius"}},
      {"catmull-rom", {"radius"}},
      {"mitchell", {"b", "c", "radius"}},
      {"lanczos", {"a"}},
  };
  return k;
}

const std::map<std::string, std::string>& aliases() {
  static const std::map<std::string, std::string> a{{"bartlett", "triangle"}, {"tent", "triangle"}};
  return a;
}

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string join_keys(const Kind& k) {
  std::string out;
  for (const char* key : k.keys) out += (out.empty() ? "" : ", ") + std::string(key);
  return out.empty() ? "no parameters" : out;
}

// A finite non-negative number, else InputError naming `token`.
double parse_value(const std::string& token, const std::string& value, std::string_view spec) {
  std::string_view v = value;
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  double x = 0.0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  const bool whole = r.ec == std::errc() && r.ptr == v.data() + v.size() && !v.empty();
  const std::string where = " in filter '" + std::string(spec) + "'";
  if (!whole) {
    // from_chars reports out-of-range values (1e999) as an error too.
    if (r.ec == std::errc::result_out_of_range)
      throw InputError("'" + token + "' is out of range" + where + " (want a finite non-negative number)");
    throw InputError("'" + token + "' is not a number" + where);
  }
  if (std::isnan(x)) throw InputError("'" + token + "' is not a number" + where);
  if (std::isinf(x)) throw InputError("'" + token + "' is infinite" + where + " (want a finite non-negative number)");
  if (x < 0.0 || std::signbit(x)) throw InputError("'" + token + "' is negative" + where + " (want a non-negative number)");
  return x;
}

std::shared_ptr<const Filter> comb_for(std::string_view spec, const std::string& why, std::string* note) {
  if (note)
    *note = "filter '" + std::string(spec) + "' is degenerate (" + why +
            "): using the comb, one sample at t = 0";
  return std::make_shared<Comb>();
}

}  // namespace

std::shared_ptr<const Filter> parse_filter(std::string_view spec, std::string* note) {
  if (note) note->clear();
  const std::string text = trim(spec);
  if (text.empty()) throw InputError("empty filter spec (want NAME[:key=value,...])");
  const std::size_t colon = text.find(':');
  const std::string raw_name = trim(std::string_view(text).substr(0, colon));
  std::string name = lower(raw_name);
  if (auto it = aliases().find(name); it != aliases().end()) name = it->second;
  const Kind* kind = nullptr;
  for (const Kind& k : kinds())
    if (name == k.name) kind = &k;
  if (!kind) {
    std::string known;
    for (const std::string& n : filter_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown filter '" + raw_name + "' (known: " + known + ")");
  }

  std::map<std::string, double> params;
  std::map<std::string, std::string> tokens;
  if (colon != std::string::npos) {
    const std::string_view rest = std::string_view(text).substr(colon + 1);
    std::size_t pos = 0;
    while (pos <= rest.size()) {
      const std::size_t comma = std::min(rest.find(',', pos), rest.size());
      const std::string item = trim(rest.substr(pos, comma - pos));
      pos = comma + 1;
      if (item.empty()) throw InputError("empty parameter in filter '" + text + "' (want NAME:key=value,...)");
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos)
        throw InputError("'" + item + "' is not key=value in filter '" + text + "'");
      const std::string key = lower(trim(std::string_view(item).substr(0, eq)));
      const std::string value = trim(std::string_view(item).substr(eq + 1));
      if (std::find_if(kind->keys.begin(), kind->keys.end(), [&](const char* k) { return key == k; }) ==
          kind->keys.end())
        throw InputError("unknown parameter '" + trim(std::string_view(item).substr(0, eq)) + "' in filter '" +
                         text + "' (" + kind->name + " takes " + join_keys(*kind) + ")");
      if (params.count(key)) throw InputError("parameter '" + key + "' given twice in filter '" + text + "'");
      params[key] = parse_value(item, value, text);
      tokens[key] = item;
    }
  }
  auto get = [&](const char* key, double fallback) {
    const auto it = params.find(key);
    return it == params.end() ? fallback : it->second;
  };
  auto what = [&](const char* key, double v) {
    const auto it = tokens.find(key);
    return (it != tokens.end() ? it->second : std::string(key) + "=" + format_number(v)) +
           (v == 0.0 ? " is zero" : " is below " + format_number(kMinScale) + " frames");
  };

  if (name == "comb") return std::make_shared<Comb>();
  if (name == "box") {
    const double w = get("width", 1.0);
    if (w < kMinScale) return comb_for(text, what("width", w), note);
    return std::make_shared<Box>(w);
  }
  if (name == "triangle") {
    const double r = get("radius", 1.0);
    if (r < kMinScale) return comb_for(text, what("radius", r), note);
    return std::make_shared<Triangle>(r);
  }
  if (name == "gaussian") {
    const double s = get("sigma", 0.5);
    const double r = get("radius", 3.0 * s);
    if (s < kMinScale) return comb_for(text, what("sigma", s), note);
    if (r < kMinScale) return comb_for(text, what("radius", r), note);
    return std::make_shared<Gaussian>(s, r);
  }
  if (name == "lanczos") {
    const double a = get("a", 2.0);
    if (a < kMinScale) return comb_for(text, what("a", a), note);
    if (a > kMaxLanczosA)
      throw InputError("'" + tokens["a"] + "' is too large in filter '" + text + "' (at most " +
                       format_number(kMaxLanczosA) + ")");
    return std::make_shared<Lanczos>(a);
  }
  // The cubics.
  double b = 1.0 / 3.0, c = 1.0 / 3.0;
  if (name == "bspline") b = 1.0, c = 0.0;
  if (name == "catmull-rom") b = 0.0, c = 0.5;
  b = get("b", b);
  c = get("c", c);
  const double r = get("radius", 2.0);
  if (r < kMinScale) return comb_for(text, what("radius", r), note);
  return std::make_shared<Mitchell>(name, b, c, r);
}

const std::vector<std::string>& filter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Kind& k : kinds()) n.emplace_back(k.name);
    for (const auto& [alias, target] : aliases()) n.push_back(alias);
    return n;
  }();
  return names;
}

}  // namespace accumcl
