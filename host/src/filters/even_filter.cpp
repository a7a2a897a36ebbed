// The even-filter base: both CDFs and the inverse CDF from a filter's tails.
#include "common.hpp"

#include <limits>

namespace accumcl::filter_detail {

double EvenFilter::abs_cdf(double t) const {
  if (std::isnan(t)) return t;
  const double r = radius();
  if (t <= -r) return 0.0;
  if (t >= r) return 1.0;
  return t <= 0.0 ? tail(-t) : 1.0 - tail(t);
}

double EvenFilter::cdf(double t) const {
  if (std::isnan(t)) return t;
  const double r = radius();
  if (t <= -r) return 0.0;
  if (t >= r) return integral();
  return t <= 0.0 ? signed_tail(-t) : integral() - signed_tail(t);
}

double EvenFilter::inverse_abs_cdf(double u) const {
  if (std::isnan(u)) return u;
  const double r = radius();
  if (u <= 0.0) return -r;
  if (u >= 1.0) return r;
  if (u == 0.5) return 0.0;
  if (u < 0.5) {
    // The smallest t = -y with tail(y) >= u: the largest such y.
    const double y = solve_tail(u, true);
    return y == 0.0 ? 0.0 : -y;
  }
  // The smallest t = y with 1 - tail(y) >= u; 1 - u is exact for u >= 1/2.
  return solve_tail(1.0 - u, false);
}

// Newton's method kept inside a shrinking bracket (bisection whenever a step
// leaves it), then a walk of a few units in the last place to the exact answer
// in floating point. So the inverse is monotone to the last bit wherever the
// computed tail is.
double EvenFilter::solve_tail(double v, bool largest_above) const {
  double lo, hi;
  bracket(v, &lo, &hi);
  const double t_lo = tail(lo), t_hi = tail(hi);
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
      const double g = tail(y) - v;
      if (g == 0.0) break;
      if (g > 0.0) lo = y;  // the tail decreases: y is still too small
      else hi = y;
      if (std::nextafter(lo, hi) >= hi) break;
      const double d = density(y);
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
  auto ahead = [&](double x) { return largest_above ? tail(x) >= v : tail(x) > v; };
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

}  // namespace accumcl::filter_detail
