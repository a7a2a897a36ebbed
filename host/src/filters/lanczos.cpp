// lanczos: sinc(t) sinc(t/a) on |t| < a, renormalised.
//
// Tabulated: h changes sign only at the integers, so the support splits into
// unit stretches of one sign, each cut into 16 cells. The integral of h over
// every cell is computed once by 20-point Gauss-Legendre (error below 1e-16
// on a cell of length 1/16) and summed into tables of the tails of |h| and of
// h at the cell edges. A tail at y between edges is the table entry at the
// next edge plus an 8-point Gauss-Legendre integral from y to that edge (again
// below 1e-16 for an analytic integrand on 1/16 of a frame). The table's edges
// bracket the inverse CDF, which Newton's method then refines.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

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
        const double area = integrate([this](double t) { return raw(t); }, c0, c1);
        edge_y_.push_back(c0);
        cell_area.push_back(area);
      }
    }
    edge_y_.push_back(a_);
    edge_tail_.assign(edge_y_.size(), 0.0);
    edge_signed_.assign(edge_y_.size(), 0.0);
    // Signed and absolute sums in the same order, so a filter without
    // negative cells has a negative area of exactly 0.
    double signed_half = 0.0;
    for (std::size_t i = cell_area.size(); i-- > 0;) {
      edge_tail_[i] = edge_tail_[i + 1] + std::abs(cell_area[i]);
      signed_half += cell_area[i];
      edge_signed_[i] = signed_half;  // the same sums: 2 * edge_signed_[0] == z_
    }
    z_ = 2.0 * signed_half;
    abs_raw_ = 2.0 * edge_tail_[0];
    for (double& e : edge_tail_) e /= abs_raw_;
  }
  static std::shared_ptr<const Filter> create(const FilterParams& p) {
    const double a = p.get("a");
    if (auto comb = p.comb_if_degenerate("a", a)) return comb;
    // Tabulated in cells of 1/16 frame: the common radius bound keeps that
    // table at most 160,000 cells.
    p.require_radius("a", a);
    return std::make_shared<Lanczos>(a);
  }

  std::string name() const override { return "lanczos"; }
  std::string spec() const override { return "lanczos:a=" + format_number(a_); }
  double radius() const override { return a_; }
  double evaluate(double t) const override { return std::abs(t) < a_ ? raw(t) / z_ : 0.0; }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return abs_raw_ / z_; }
  // Composite 20-point Gauss-Legendre over [0, a], panels no longer than
  // half a frame or half a period of the cosine.
  double frequency_response(double f) const override {
    f = std::abs(f);
    const double len = f > 0.0 ? std::min(0.5, 0.5 / f) : 0.5;
    const double w = 2.0 * kPi * f;
    return 2.0 * integrate([&](double t) { return raw(t) * std::cos(w * t); }, 0.0, a_,
                           panel_count(a_, len)) /
           z_;
  }
  // h is analytic inside the support (its zeros at the integers are smooth).
  std::vector<double> breakpoints() const override { return {-a_, a_}; }

 protected:
  double tail(double y) const override {
    if (y >= a_) return 0.0;
    if (y <= 0.0) return edge_tail_[0];
    const std::size_t i = cell(y);
    const double part = integrate<8>([this](double t) { return raw(t); }, y, edge_y_[i + 1]);
    return edge_tail_[i + 1] + std::abs(part) / abs_raw_;
  }
  double signed_tail(double y) const override {
    if (y >= a_) return 0.0;
    if (y <= 0.0) return edge_signed_[0] / z_;
    const std::size_t i = cell(y);
    const double part = integrate<8>([this](double t) { return raw(t); }, y, edge_y_[i + 1]);
    return (edge_signed_[i + 1] + part) / z_;
  }
  double density(double y) const override { return std::abs(raw(y)) / abs_raw_; }
  void bracket(double v, double* lo, double* hi) const override {
    // The first edge whose tail is below v; the answer lies in the cell before it.
    const auto it = std::upper_bound(edge_tail_.begin(), edge_tail_.end(), v, std::greater<>());
    const std::size_t k = std::clamp<std::size_t>(it - edge_tail_.begin(), 1, edge_y_.size() - 1);
    *lo = edge_y_[k - 1];
    *hi = edge_y_[k];
  }

 private:
  static constexpr int kCellsPerUnit = 16;
  double raw(double t) const { return sinc(t) * sinc(t / a_); }
  // The cell [edge_y_[i], edge_y_[i + 1]) holding y, 0 <= y < a.
  std::size_t cell(double y) const {
    const auto it = std::upper_bound(edge_y_.begin(), edge_y_.end(), y);
    return std::min<std::size_t>(it - edge_y_.begin(), edge_y_.size() - 1) - 1;
  }

  double a_;
  std::vector<double> edge_y_;       // cell edges, increasing, last = a
  std::vector<double> edge_tail_;    // the tail of |h| at each edge (normalised)
  std::vector<double> edge_signed_;  // integral of raw from each edge to a
  double z_ = 1.0, abs_raw_ = 1.0;
};

}  // namespace

FilterKind lanczos_kind() { return {"lanczos", {}, {{"a", 2.0}}, &Lanczos::create}; }

}  // namespace accumcl::filter_detail
