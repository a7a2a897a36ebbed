// triangle: (1 - |t|/R)/R.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

class Triangle final : public EvenFilter {
 public:
  explicit Triangle(double radius) : r_(radius) {}
  static std::shared_ptr<const Filter> create(const FilterParams& p) {
    return create_scaled<Triangle>(p, "radius");
  }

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
    // tail(y) = (R - y)^2 / (2 R^2).
    return u <= 0.5 ? -r_ + r_ * std::sqrt(2.0 * u) : r_ - r_ * std::sqrt(2.0 * (1.0 - u));
  }
  double frequency_response(double f) const override {
    const double s = sinc(f * r_);
    return s * s;
  }
  std::vector<double> breakpoints() const override { return {-r_, 0.0, r_}; }

 protected:
  double tail(double y) const override {
    const double d = (r_ - y) / r_;
    return 0.5 * d * d;
  }
  double signed_tail(double y) const override { return tail(y); }  // h >= 0 and A = 1
  double density(double y) const override { return (1.0 - y / r_) / r_; }

 private:
  // h = x / R^2 on [-R, 0] (x = t + R), 1/R - x / R^2 on [0, R] (x = t).
  PiecewisePolynomial exact_cdf() const override {
    const double k = 1.0 / (r_ * r_);
    return cdf_of_density(*this, breakpoints(), {{0.0, k}, {1.0 / r_, -k}});
  }

  double r_;
};

}  // namespace

FilterKind triangle_kind() { return {"triangle", {"bartlett", "tent"}, {{"radius", 1.0}}, &Triangle::create}; }

}  // namespace accumcl::filter_detail
