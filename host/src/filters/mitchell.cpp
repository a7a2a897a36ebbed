// Mitchell-Netravali cubics: h(t) = (2/R) k(2t/R), k piecewise cubic on
// |x| < 1 and 1 <= |x| < 2; bspline (B=1, C=0) and catmull-rom (B=0, C=1/2)
// are presets of the same class.
#include "common.hpp"

namespace accumcl::filter_detail {
namespace {

using Cubic = std::array<double, 4>;  // ascending powers

double eval_cubic(const Cubic& p, double x) { return ((p[3] * x + p[2]) * x + p[1]) * x + p[0]; }

// The Taylor coefficients of p at x0: p(x0 + d) = sum_j c_j d^j.
Cubic taylor_cubic(const Cubic& p, double x0) {
  return {eval_cubic(p, x0), p[1] + 2.0 * p[2] * x0 + 3.0 * p[3] * x0 * x0, p[2] + 3.0 * p[3] * x0, p[3]};
}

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
      for (std::size_t i = 0; i + 1 < cuts.size(); ++i) segs_.push_back(make_segment(pc.p, cuts[i], cuts[i + 1]));
    }
    tail_.assign(segs_.size() + 1, 0.0);
    signed_tail_.assign(segs_.size() + 1, 0.0);
    double signed_half = 0.0;
    for (std::size_t i = segs_.size(); i-- > 0;) {
      const double area = segs_[i].area(segs_[i].b - segs_[i].a);
      tail_[i] = tail_[i + 1] + std::abs(area);
      signed_half += area;
      signed_tail_[i] = signed_half;  // the same sums: 2 * signed_tail_[0] == integral_
    }
    abs_ = 2.0 * tail_[0];
    integral_ = 2.0 * signed_half;
  }

  // The kind's radius with the given B and C (a preset's own, or mitchell's keys).
  static std::shared_ptr<const Filter> create(const FilterParams& p, double b, double c) {
    const double r = p.get("radius");
    if (auto comb = p.comb_if_degenerate("radius", r)) return comb;
    p.require_radius("radius", r);
    if (p.kind().name == "mitchell") {
      p.require_at_most("b", b, kMaxMitchellBC);
      p.require_at_most("c", c, kMaxMitchellBC);
    }
    return std::make_shared<Mitchell>(p.kind().name, b, c, r);
  }

  std::string name() const override { return name_; }
  std::string spec() const override {
    if (name_ == "mitchell")
      return "mitchell:b=" + format_number(b_) + ",c=" + format_number(c_) + ",radius=" + format_number(r_);
    return name_ + ":radius=" + format_number(r_);
  }
  double radius() const override { return r_; }
  double evaluate(double t) const override { return s_ * kernel(s_ * t); }
  double integral() const override { return integral_; }
  double abs_integral() const override { return abs_; }

  // H(f) = K(f R / 2), K the transform of k: each cubic piece integrated
  // against cos(w x) in closed form (a power series in w for small w, where
  // the closed form would cancel).
  double frequency_response(double f) const override {
    const double w = 2.0 * kPi * std::abs(f) / s_;
    double total = 0.0;
    for (const Piece& pc : pieces_) total += cos_integral(pc.p, pc.a, pc.b, w);
    return 2.0 * total;
  }
  // The joins at |x| = 1, and x = 0 unless the inner cubic has no |x|^3 term
  // (12 - 9B - 6C = 0, as for B = 0, C = 2), which leaves h even and smooth there.
  std::vector<double> breakpoints() const override {
    if (pieces_[0].p[3] == 0.0) return {-r_, -0.5 * r_, 0.5 * r_, r_};
    return knots();
  }

 protected:
  double tail(double y) const override {
    const std::size_t j = segment_of(y);
    const Segment& sg = segs_[j];
    return (tail_[j + 1] + std::abs(sg.area(sg.b - std::min(s_ * y, 2.0)))) / abs_;
  }
  // integral_y^R h = integral_{2y/R}^2 k.
  double signed_tail(double y) const override {
    const std::size_t j = segment_of(y);
    const Segment& sg = segs_[j];
    return signed_tail_[j + 1] + sg.area(sg.b - std::min(s_ * y, 2.0));
  }
  double density(double y) const override { return s_ * std::abs(kernel(s_ * y)) / abs_; }
  void bracket(double v, double* lo, double* hi) const override {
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
    double area(double d) const {
      return d * (q[0] + d * (q[1] / 2.0 + d * (q[2] / 3.0 + d * q[3] / 4.0)));
    }
  };

  static Segment make_segment(const Cubic& p, double a, double b) {
    // Taylor coefficients of p at b, then s -> -s.
    const Cubic c = taylor_cubic(p, b);
    return Segment{a, b, Cubic{c[0], -c[1], c[2], -c[3]}};
  }

  // The boundaries of the cubic pieces in t.
  std::vector<double> knots() const { return {-r_, -0.5 * r_, 0.0, 0.5 * r_, r_}; }

  // The segment holding x = 2y/R (the last one for x >= 2).
  std::size_t segment_of(double y) const {
    const double x = std::min(s_ * y, 2.0);
    std::size_t j = 0;
    while (j + 1 < segs_.size() && x >= segs_[j].b) ++j;
    return j;
  }

  double kernel(double x) const {
    const double a = std::abs(x);
    if (a >= 2.0) return 0.0;
    return eval_cubic(a < 1.0 ? pieces_[0].p : pieces_[1].p, a);
  }

  // integral_a^b p(x) cos(w x) dx.
  static double cos_integral(const Cubic& p, double a, double b, double w) {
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

  // h on the four pieces between knots(), in powers of x = t - knot:
  // h = s k(u), u = u0 + dir s x (u0 = 2, 1, 0, 1; dir = -1, -1, +1, +1).
  PiecewisePolynomial exact_cdf() const override {
    struct Part {
      const Cubic* p;
      double u0, dir;
    };
    const Part parts[4] = {{&pieces_[1].p, 2.0, -1.0}, {&pieces_[0].p, 1.0, -1.0}, {&pieces_[0].p, 0.0, 1.0},
                           {&pieces_[1].p, 1.0, 1.0}};
    std::vector<std::vector<double>> density;
    for (const Part& part : parts) {
      const Cubic c = taylor_cubic(*part.p, part.u0);
      const double step = part.dir * s_;
      std::vector<double> h(4);
      double scale = s_;
      for (int j = 0; j < 4; ++j, scale *= step) h[j] = scale * c[j];
      density.push_back(std::move(h));
    }
    return cdf_of_density(*this, knots(), density);
  }

  std::string name_;
  double b_, c_, r_, s_;
  std::vector<Piece> pieces_;
  std::vector<Segment> segs_;
  std::vector<double> tail_;         // tail_[j] = integral of |k| from segs_[j].a to 2
  std::vector<double> signed_tail_;  // signed_tail_[j] = integral of k from segs_[j].a to 2
  double abs_ = 1.0, integral_ = 1.0;
};

}  // namespace

FilterKind bspline_kind() {
  return {"bspline", {}, {{"radius", 2.0}}, [](const FilterParams& p) { return Mitchell::create(p, 1.0, 0.0); }};
}

FilterKind catmull_rom_kind() {
  return {"catmull-rom", {}, {{"radius", 2.0}}, [](const FilterParams& p) { return Mitchell::create(p, 0.0, 0.5); }};
}

FilterKind mitchell_kind() {
  return {"mitchell", {}, {{"b", 1.0 / 3.0}, {"c", 1.0 / 3.0}, {"radius", 2.0}},
          [](const FilterParams& p) { return Mitchell::create(p, p.get("b"), p.get("c")); }};
}

}  // namespace accumcl::filter_detail
