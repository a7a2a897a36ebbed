// The CDF as a flat piecewise polynomial: exact for piecewise-polynomial h,
// else degree-7 Chebyshev interpolation on pieces halved until a check grid
// puts the error below the tolerance. See docs/filters.md.
#include "common.hpp"

#include <stdexcept>

namespace accumcl {

double PiecewisePolynomial::eval(double t) const {
  if (std::isnan(t)) return t;
  if (knots.size() < 2 || t < knots.front()) return 0.0;
  const std::size_t n = knots.size() - 1;
  std::size_t k = n - 1;
  double x = knots[n] - knots[n - 1];
  if (t < knots.back()) {
    k = static_cast<std::size_t>(std::upper_bound(knots.begin(), knots.end(), t) - knots.begin()) - 1;
    x = t - knots[k];
  }
  const double* c = coeffs.data() + k * static_cast<std::size_t>(degree + 1);
  double v = c[degree];
  for (int j = degree - 1; j >= 0; --j) v = v * x + c[j];
  return v;
}

namespace filter_detail {

PiecewisePolynomial cdf_of_density(const Filter& f, std::vector<double> knots,
                                   const std::vector<std::vector<double>>& density) {
  PiecewisePolynomial p;
  std::size_t most = 0;
  for (const auto& h : density) most = std::max(most, h.size());
  p.degree = static_cast<int>(most);
  p.coeffs.assign(density.size() * (most + 1), 0.0);
  for (std::size_t k = 0; k < density.size(); ++k) {
    double* c = p.coeffs.data() + k * (most + 1);
    c[0] = f.cdf(knots[k]);
    for (std::size_t j = 0; j < density[k].size(); ++j) c[j + 1] = density[k][j] / static_cast<double>(j + 1);
  }
  p.knots = std::move(knots);
  return p;
}

namespace {

constexpr int kDegree = 7;
constexpr int kCheckPoints = 64;  // per piece, evenly spread
constexpr std::size_t kMaxPieces = std::size_t{1} << 20;

using Coefficients = std::array<double, kDegree + 1>;

// The shifted Chebyshev polynomials T_j(2v - 1), j <= kDegree, in powers of v
// (integer coefficients, exact in double).
const std::array<Coefficients, kDegree + 1>& shifted_chebyshev() {
  static const std::array<Coefficients, kDegree + 1> t = [] {
    std::array<Coefficients, kDegree + 1> r{};
    r[0][0] = 1.0;
    r[1][0] = -1.0;
    r[1][1] = 2.0;
    for (int j = 1; j < kDegree; ++j)
      for (int k = 0; k <= kDegree; ++k)  // T_{j+1} = 2 (2v - 1) T_j - T_{j-1}
        r[j + 1][k] = -2.0 * r[j][k] + (k > 0 ? 4.0 * r[j][k - 1] : 0.0) - r[j - 1][k];
    return r;
  }();
  return t;
}

double horner(const Coefficients& c, double x) {
  double v = c[kDegree];
  for (int j = kDegree - 1; j >= 0; --j) v = v * x + c[j];
  return v;
}

// Interpolates cdf on [a, b] at the kDegree + 1 Chebyshev-Lobatto points (the
// ends among them): coefficients in powers of x = t - a, the constant cdf(a)
// itself. What is interpolated is cdf(t) - cdf(a), small on a short piece, so
// the change of basis rounds relative to that.
Coefficients fit(const Filter& f, double a, double b) {
  const double len = b - a, fa = f.cdf(a);
  std::array<double, kDegree + 1> g{};  // at u_m = cos(pi m / n), t = a + len (1 + u_m) / 2
  for (int m = 0; m <= kDegree; ++m) {
    const double t = m == 0 ? b : (m == kDegree ? a : a + 0.5 * len * (1.0 + std::cos(kPi * m / kDegree)));
    g[m] = f.cdf(t) - fa;
  }
  // Chebyshev coefficients (a discrete cosine transform of the first kind),
  // summed straight into powers of v = x / len.
  Coefficients in_v{};
  const auto& ts = shifted_chebyshev();
  for (int j = 0; j <= kDegree; ++j) {
    double s = 0.0;
    for (int m = 0; m <= kDegree; ++m) {
      const double w = (m == 0 || m == kDegree) ? 0.5 : 1.0;
      s += w * g[m] * std::cos(kPi * static_cast<double>(j * m % (2 * kDegree)) / kDegree);
    }
    double aj = 2.0 * s / kDegree;
    if (j == 0 || j == kDegree) aj *= 0.5;
    for (int k = 0; k <= kDegree; ++k) in_v[k] += aj * ts[j][k];
  }
  Coefficients c{};
  c[0] = fa;  // the interpolant is exact at x = 0, where g is 0
  double scale = 1.0;
  for (int k = 1; k <= kDegree; ++k) {
    scale /= len;
    c[k] = in_v[k] * scale;
  }
  return c;
}

// Largest |fit - cdf| on the check grid of [a, b] and at b, with x = t - a as
// PiecewisePolynomial::eval computes it.
double fit_error(const Filter& f, const Coefficients& c, double a, double b) {
  double worst = std::abs(horner(c, b - a) - f.cdf(b));
  for (int i = 0; i < kCheckPoints; ++i) {
    const double t = a + (b - a) * (i + 0.5) / kCheckPoints;
    worst = std::max(worst, std::abs(horner(c, t - a) - f.cdf(t)));
  }
  return worst;
}

struct Piece {
  double a, b;
  Coefficients c;
};

void fit_pieces(const Filter& f, double a, double b, double tolerance, std::vector<Piece>* out) {
  const Coefficients c = fit(f, a, b);
  const double mid = a + 0.5 * (b - a);
  if (fit_error(f, c, a, b) <= tolerance || !(mid > a && mid < b)) {
    out->push_back({a, b, c});
    return;
  }
  if (out->size() >= kMaxPieces) throw std::runtime_error("tabulate_cdf: more than 2^20 pieces for the tolerance");
  fit_pieces(f, a, mid, tolerance, out);
  fit_pieces(f, mid, b, tolerance, out);
}

}  // namespace
}  // namespace filter_detail

PiecewisePolynomial tabulate_cdf(const Filter& f, double tolerance) {
  using namespace filter_detail;
  PiecewisePolynomial exact = f.exact_cdf();
  if (!exact.knots.empty()) return exact;
  if (!(tolerance >= 1e-15) || std::isinf(tolerance))
    throw std::invalid_argument("tabulate_cdf: the tolerance must be finite and at least 1e-15");
  // Half the tolerance on the check grid, so that the error between its
  // points stays below the whole.
  std::vector<Piece> pieces;
  const std::vector<double> bp = f.breakpoints();
  for (std::size_t i = 0; i + 1 < bp.size(); ++i) fit_pieces(f, bp[i], bp[i + 1], 0.5 * tolerance, &pieces);
  PiecewisePolynomial p;
  p.degree = kDegree;
  for (const Piece& pc : pieces) {
    p.knots.push_back(pc.a);
    p.coeffs.insert(p.coeffs.end(), pc.c.begin(), pc.c.end());
  }
  p.knots.push_back(bp.back());
  return p;
}

}  // namespace accumcl
