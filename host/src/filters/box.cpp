// box: 1/w on |t| <= w/2.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

class Box final : public EvenFilter {
 public:
  explicit Box(double width) : w_(width) {}
  static std::shared_ptr<const Filter> create(const FilterParams& p) {
    return create_scaled<Box>(p, "width", 0.5, "width/2");
  }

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
  std::vector<double> breakpoints() const override { return {-0.5 * w_, 0.5 * w_}; }

 protected:
  double tail(double y) const override { return (0.5 * w_ - y) / w_; }
  double signed_tail(double y) const override { return tail(y); }  // h >= 0 and A = 1
  double density(double) const override { return 1.0 / w_; }

 private:
  PiecewisePolynomial exact_cdf() const override { return cdf_of_density(*this, breakpoints(), {{1.0 / w_}}); }

  double w_;
};

}  // namespace

FilterKind box_kind() { return {"box", {}, {{"width", 1.0}}, &Box::create}; }

}  // namespace accumcl::filter_detail
