// comb: a delta at t = 0.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

class Comb final : public Filter {
 public:
  static std::shared_ptr<const Filter> create(const FilterParams&) { return make_comb(); }

  std::string name() const override { return "comb"; }
  std::string spec() const override { return "comb"; }
  double radius() const override { return 0.0; }
  double evaluate(double) const override { return 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  double abs_cdf(double t) const override { return std::isnan(t) ? t : (t < 0.0 ? 0.0 : 1.0); }
  double inverse_abs_cdf(double u) const override { return std::isnan(u) ? u : 0.0; }
  double frequency_response(double) const override { return 1.0; }
  double cdf(double t) const override { return abs_cdf(t); }
  std::vector<double> breakpoints() const override { return {0.0}; }

 private:
  // A step: one piece of length 0 at t = 0 whose value is 1.
  PiecewisePolynomial exact_cdf() const override { return {{0.0, 0.0}, 0, {1.0}}; }
};

}  // namespace

std::shared_ptr<const Filter> make_comb() { return std::make_shared<Comb>(); }

FilterKind comb_kind() { return {"comb", {}, {}, &Comb::create}; }

}  // namespace accumcl::filter_detail
