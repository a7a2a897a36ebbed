// gaussian: exp(-t^2 / 2 sigma^2) on |t| <= R, renormalised.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

class Gaussian final : public EvenFilter {
 public:
  Gaussian(double sigma, double radius) : s_(sigma), r_(radius) {
    z_ = 2.0 * raw_tail(0.0);
    // The tail at evenly spaced nodes, to bracket the inverse CDF tightly.
    for (int i = 0; i <= kNodes; ++i) node_tail_[i] = i == kNodes ? 0.0 : tail(r_ * i / kNodes);
  }
  static std::shared_ptr<const Filter> create(const FilterParams& p) {
    const double s = p.get("sigma");
    const double r = p.get("radius", 3.0 * s);
    if (auto comb = p.comb_if_degenerate("sigma", s)) return comb;
    if (auto comb = p.comb_if_degenerate("radius", r)) return comb;
    // sigma too: a radius given beside a huge sigma is a box by another name.
    p.require_at_most("sigma", s, kMaxFilterRadius);
    if (p.has("radius")) p.require_radius("radius", r);
    else p.require_radius("sigma", r, "3 sigma");
    return std::make_shared<Gaussian>(s, r);
  }

  std::string name() const override { return "gaussian"; }
  std::string spec() const override {
    return "gaussian:sigma=" + format_number(s_) + ",radius=" + format_number(r_);
  }
  double radius() const override { return r_; }
  double evaluate(double t) const override { return std::abs(t) <= r_ ? gauss(t) / z_ : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }
  // Composite Gauss-Legendre over [0, R]; panels no longer than sigma or
  // half a period of the cosine, which keeps the error near 1e-15.
  double frequency_response(double f) const override {
    f = std::abs(f);
    double len = std::min(s_, r_);
    if (f > 0.0) len = std::min(len, 0.5 / f);
    const double w = 2.0 * kPi * f;
    return 2.0 * integrate([&](double t) { return gauss(t) * std::cos(w * t); }, 0.0, r_,
                           panel_count(r_, len)) /
           z_;
  }
  std::vector<double> breakpoints() const override { return {-r_, r_}; }

 protected:
  double tail(double y) const override { return raw_tail(y) / z_; }
  double signed_tail(double y) const override { return tail(y); }  // h >= 0 and A = 1
  double density(double y) const override { return gauss(y) / z_; }
  void bracket(double v, double* lo, double* hi) const override {
    const auto it = std::upper_bound(node_tail_.begin(), node_tail_.end(), v, std::greater<>());
    const long k = std::clamp<long>(it - node_tail_.begin(), 1, kNodes);
    *lo = r_ * (k - 1) / kNodes;
    *hi = k == kNodes ? r_ : r_ * k / kNodes;
  }

 private:
  static constexpr int kNodes = 64;
  double gauss(double t) const { return std::exp(-0.5 * (t / s_) * (t / s_)); }
  // integral_y^R gauss: by quadrature over a short interval (no cancellation
  // near y = R), else by erf/erfc differences whose arguments are far apart.
  double raw_tail(double y) const {
    if (r_ - y <= s_) return integrate([&](double t) { return gauss(t); }, y, r_);
    const double k = s_ * std::sqrt(0.5 * kPi);
    const double a = y / (s_ * std::numbers::sqrt2), b = r_ / (s_ * std::numbers::sqrt2);
    return a >= 0.5 ? k * (std::erfc(a) - std::erfc(b)) : k * (std::erf(b) - std::erf(a));
  }

  double s_, r_, z_ = 1.0;
  std::array<double, kNodes + 1> node_tail_{};
};

}  // namespace

// radius defaults to 3 sigma: 1.5 for the default sigma.
FilterKind gaussian_kind() { return {"gaussian", {}, {{"sigma", 0.5}, {"radius", 1.5}}, &Gaussian::create}; }

}  // namespace accumcl::filter_detail
