// What the filter classes share: numerical helpers, the even-filter base that
// turns a tail integral into the CDFs and the inverse, and the parameters a
// kind's factory reads. Internal to the library (see docs/filters.md).
#pragma once

#include "accumcl/filter.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {
namespace filter_detail {

inline constexpr double kPi = std::numbers::pi;

// A filter whose scale (box width, triangle/cubic radius, Gaussian sigma or
// radius, Lanczos a) is below this, in frames (pixels for a spatial filter),
// is the comb: kernels hold time in fp32, whose resolution at frame 16 is already
// about 1e-6 frames, so a narrower filter cannot be told apart from a delta.
inline constexpr double kMinScale = 1e-6;

// ---------------------------------------------------------------------------
// Numerical helpers

// Shortest decimal text that reads back to the same double.
inline std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline double sinc(double x) {
  const double px = kPi * x;
  if (std::abs(px) < 1e-4) return 1.0 - px * px / 6.0 + px * px * px * px / 120.0;
  return std::sin(px) / px;
}

// An N-point quadrature rule on [-1, 1]: nodes x, weights w.
template <int N>
struct QuadratureRule {
  std::array<double, N> x{}, w{};
};

// The N-point Gauss-Legendre rule, nodes found by Newton's method on the
// Legendre recurrence (exact for polynomials of degree 2N - 1).
template <int N>
QuadratureRule<N> compute_gauss_legendre() {
  QuadratureRule<N> rule;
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
    rule.x[i] = z;
    rule.w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
  return rule;
}

template <int N>
const QuadratureRule<N>& gauss_legendre() {
  static const QuadratureRule<N> rule = compute_gauss_legendre<N>();
  return rule;
}

// Integral of f over [a, b] split into `panels` equal N-point Gauss-Legendre
// panels (N = 20 unless said).
template <int N = 20, class F>
double integrate(const F& f, double a, double b, long panels = 1) {
  const QuadratureRule<N>& g = gauss_legendre<N>();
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
inline long panel_count(double length, double max_len) {
  constexpr double kMaxPanels = 1 << 22;
  return static_cast<long>(std::clamp(std::ceil(length / max_len), 1.0, kMaxPanels));
}

// The CDF of a piecewise-polynomial h exactly: `density[k]` holds h on
// [knots[k], knots[k + 1]] in powers of x = t - knots[k] (lowest first); the
// CDF on that piece is their integral plus f.cdf(knots[k]).
PiecewisePolynomial cdf_of_density(const Filter& f, std::vector<double> knots,
                                   const std::vector<std::vector<double>>& density);

// ---------------------------------------------------------------------------
// The shared shape: an even filter with a monotone tail.
//
// Every filter here is even, so the CDF of |h| is built from its tail
// T(y) = (1/A) * integral_y^R |h|, y in [0, R], A = integral of |h|:
// F(t) = T(-t) for t <= 0 and 1 - T(t) for t > 0. Working with the tail keeps
// full relative precision near both ends of the support (u near 0 and near 1).
// The signed CDF likewise: S(y) = integral_y^R h, cdf(t) = S(-t) for t <= 0 and
// integral() - S(t) for t > 0.

class EvenFilter : public Filter {
 public:
  double abs_cdf(double t) const override;
  double inverse_abs_cdf(double u) const override;
  double cdf(double t) const override;

 protected:
  // (1/A) * integral_y^R |h|, y in [0, R]; tail(0) = 1/2.
  virtual double tail(double y) const = 0;
  // integral_y^R h, y in [0, R]; signed_tail(0) = integral() / 2.
  virtual double signed_tail(double y) const = 0;
  // |h(y)| / A = -tail'(y).
  virtual double density(double y) const = 0;
  // An interval [lo, hi] of y with tail(lo) >= v >= tail(hi).
  virtual void bracket(double v, double* lo, double* hi) const {
    (void)v;
    *lo = 0.0;
    *hi = radius();
  }

  // Solves tail(y) = v for y in [0, R], v in (0, 1/2]: the largest y with
  // tail(y) >= v (`largest_above`), else the smallest y with tail(y) <= v.
  double solve_tail(double v, bool largest_above) const;
};

// The comb: a delta at t = 0.
std::shared_ptr<const Filter> make_comb();

// `value` (the text after '=' of `token`) as a finite number, non-negative
// unless `allow_negative`; else InputError naming `token` in filter `spec`.
double parse_number(const std::string& token, std::string_view value, std::string_view spec,
                    bool allow_negative = false);

}  // namespace filter_detail

// ---------------------------------------------------------------------------
// The parameters a kind's factory reads.

class FilterParams {
 public:
  FilterParams(const FilterKind& kind, std::string spec, std::string* note) noexcept
      : kind_(&kind), spec_(std::move(spec)), note_(note) {}

  // Records `key` (lower case, one of the kind's) = value, given as `token`.
  void set(const std::string& key, double value, const std::string& token);
  // Records text key `key` (one of the kind's text_keys) = `value`.
  void set_text(const std::string& key, std::string value) { texts_[key] = std::move(value); }
  bool has(std::string_view key) const {
    return values_.find(key) != values_.end() || texts_.find(key) != texts_.end();
  }
  // The text given for text key `key`, else the kind's default for it.
  std::string text(std::string_view key) const;
  // The value given for `key`, else the kind's default for it.
  double get(std::string_view key) const;
  // The value given for `key`, else `fallback` (a default that depends on
  // other keys, like gaussian's radius = 3 sigma).
  double get(std::string_view key, double fallback) const;
  // The comb (and the note saying so) when `value`, the value of `key`, is
  // below kMinScale; else null.
  std::shared_ptr<const Filter> comb_if_degenerate(std::string_view key, double value) const;
  // Throws InputError naming `key`'s token when value > limit.
  void require_at_most(std::string_view key, double value, double limit) const;
  // Throws InputError naming `key`'s token unless radius <= kMaxFilterRadius;
  // `how` says how the radius follows from the key ("3 sigma"; empty when
  // the key is the radius).
  void require_radius(std::string_view key, double radius, std::string_view how = {}) const;

  const FilterKind& kind() const { return *kind_; }
  const std::string& spec() const { return spec_; }

 private:
  // The item as the user wrote it ("sigma=0.5"), else "key=value".
  std::string token(std::string_view key, double value) const;

  const FilterKind* kind_;
  std::string spec_;
  std::string* note_;
  std::map<std::string, double, std::less<>> values_;
  std::map<std::string, std::string, std::less<>> tokens_;
  std::map<std::string, std::string, std::less<>> texts_;
};

// The factory of a kind with one scale parameter `key`: the comb when it is
// degenerate, else T(value). The radius is `radius_per_unit` * value, which
// `how` describes ("width/2"; empty when the key is the radius).
template <class T>
std::shared_ptr<const Filter> create_scaled(const FilterParams& p, std::string_view key,
                                            double radius_per_unit = 1.0, std::string_view how = {}) {
  const double v = p.get(key);
  if (auto comb = p.comb_if_degenerate(key, v)) return comb;
  p.require_radius(key, v * radius_per_unit, how);
  return std::make_shared<T>(v);
}

}  // namespace accumcl
