// Filter's default cdf() and breakpoints(), for classes defined outside the
// library; every kind in the registry overrides both with its own.
#include "common.hpp"

namespace accumcl {

std::vector<double> Filter::breakpoints() const {
  const double r = radius();
  if (r == 0.0) return {0.0};
  return {-r, r};
}

double Filter::cdf(double t) const {
  if (std::isnan(t)) return t;
  const double r = radius();
  if (r == 0.0) return t < 0.0 ? 0.0 : integral();
  if (t <= -r) return 0.0;
  if (t >= r) return integral();
  // Panels of at most R/16 on each stretch between breakpoints.
  const std::vector<double> bp = breakpoints();
  auto h = [this](double s) { return evaluate(s); };
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < bp.size() && bp[i] < t; ++i) {
    const double b = std::min(bp[i + 1], t);
    total += filter_detail::integrate(h, bp[i], b, filter_detail::panel_count(b - bp[i], r / 16.0));
  }
  return total;
}

}  // namespace accumcl
