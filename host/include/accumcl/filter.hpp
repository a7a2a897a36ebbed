// Temporal (and spatial) reconstruction filters: pure maths, no OpenCL.
//
// Every filter h is normalised so that its integral over its support
// [support_begin(), support_end()] (within [-radius(), radius()]) is 1. See
// docs/filters.md for each formula.
#pragma once

#include <complex>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace accumcl {

// A piecewise polynomial in a flat layout that a kernel can search: piece k
// covers [knots[k], knots[k + 1]] and is
//   sum_{j = 0..degree} coeffs[k * (degree + 1) + j] * x^j,   x = t - knots[k]
// (lowest power first). Below knots.front() the value is 0; at and above
// knots.back() it is the last piece's value at its end.
struct PiecewisePolynomial {
  std::vector<double> knots;   // sorted; pieces() + 1 of them
  int degree = 0;
  std::vector<double> coeffs;  // (degree + 1) * pieces()
  std::size_t pieces() const { return knots.size() < 2 ? 0 : knots.size() - 1; }
  // Binary search for the piece, then Horner. NaN gives NaN.
  double eval(double t) const;
};

class Filter;

// The signed CDF of `f` (Filter::cdf) as a PiecewisePolynomial. Exact (the
// CDF's own pieces, degree 1, 2 or 4) for the box, the triangle and the cubics;
// for the others degree-7 Chebyshev interpolation on pieces halved until its
// error against f.cdf() on a check grid is below `tolerance` (at least 1e-15,
// else std::invalid_argument). The comb is knots {0, 0}, degree 0, coeffs {1}.
PiecewisePolynomial tabulate_cdf(const Filter& f, double tolerance = 1e-13);

class Filter {
 public:
  virtual ~Filter() = default;

  // "gaussian", "box", ... (the canonical name, aliases resolved).
  virtual std::string name() const = 0;
  // The spec with every parameter filled in, e.g. "gaussian:sigma=0.5,radius=1.5";
  // parse_filter(spec()) gives the same filter.
  virtual std::string spec() const = 0;
  // h is 0 outside [-radius(), radius()]; 0 for the comb. The even filters'
  // support is exactly that interval; a shutter curve's is [support_begin(),
  // support_end()], and its radius is the larger of |begin| and |end|.
  virtual double radius() const = 0;
  // The support's ends: -radius() and radius() unless a class says otherwise.
  virtual double support_begin() const { return -radius(); }
  virtual double support_end() const { return radius(); }
  // h(-t) == h(t) for every t. Every kind but the shutter curves (curve,
  // trapezoid) is even by construction; a curve is when its points are.
  virtual bool is_even() const { return true; }
  // h(t); 0 outside the support. The comb returns 0 everywhere (it is a delta).
  virtual double evaluate(double t) const = 0;
  // Integral of h over its support (1 by construction, up to rounding).
  virtual double integral() const = 0;
  // Integral of |h|; > 1 exactly when the filter has negative lobes.
  virtual double abs_integral() const = 0;
  // Area of the negative lobes, (abs_integral() - integral()) / 2.
  double negative_area() const { return 0.5 * (abs_integral() - integral()); }
  // F(t) = (1/abs_integral()) * integral_{-R}^{t} |h|; 0 below the support, 1 above.
  virtual double abs_cdf(double t) const = 0;
  // F^-1(u) for u in [0, 1]: the smallest t with F(t) >= u.
  virtual double inverse_abs_cdf(double u) const = 0;
  // integral h(t) cos(2 pi f t) dt, f in cycles per frame (or per pixel for a
  // spatial filter): the real part of transform(f), and for an even filter
  // the whole of it.
  virtual double frequency_response(double f) const = 0;
  // H(f) = integral h(t) exp(-2 pi i f t) dt, the whole Fourier transform.
  // The default, for even filters: {frequency_response(f), 0}.
  virtual std::complex<double> transform(double f) const { return {frequency_response(f), 0.0}; }
  bool is_comb() const { return radius() == 0.0; }

  // The signed CDF, integral_{-R}^{t} h (negative lobes subtract): 0 at and
  // below the support, integral() at and above it, integral() / 2 at 0 for an
  // even filter. The comb: 0 for
  // t < 0, 1 for t >= 0. Every filter parse_filter makes has its own, exact;
  // the default (for a class defined elsewhere, as in a test) is composite
  // 20-point Gauss-Legendre quadrature of evaluate() between breakpoints().
  virtual double cdf(double t) const;
  // integral_a^b h = cdf(b) - cdf(a); negative when a > b. (A class that
  // overrides integral() hides this overload: call it through a Filter&.)
  double integral(double a, double b) const { return cdf(b) - cdf(a); }
  // The sorted points of the support where h or one of its derivatives is
  // not smooth, its ends included (h is analytic between neighbours): the
  // piece boundaries of the piecewise polynomials, {-R, R} for the Gaussian
  // and Lanczos, a curve's points. The comb: {0}. The default: {-R, R} ({0}
  // when R = 0).
  virtual std::vector<double> breakpoints() const;

 private:
  friend PiecewisePolynomial tabulate_cdf(const Filter& f, double tolerance);
  // The CDF as the piecewise polynomial it is, where h is piecewise polynomial;
  // no knots otherwise.
  virtual PiecewisePolynomial exact_cdf() const { return {}; }
};

// The largest radius of any filter, in frames (pixels for a spatial filter):
// a wider support is no motion blur a frame sequence shows, and it keeps every
// sample, bracket and quadrature finite and short. parse_filter refuses a
// spec whose radius would be larger, naming the parameter (gaussian's sigma
// through its default radius of 3 sigma, box's width through width/2).
inline constexpr double kMaxFilterRadius = 1e4;
// Mitchell's B and C: beyond this the cubic's coefficients hold no filter
// anyone means, and far beyond it they overflow.
inline constexpr double kMaxMitchellBC = 1e6;

// Parses "NAME[:key=value,...]". Throws InputError naming the bad token
// (unknown name or key, a value that is not a finite non-negative number, a
// radius above kMaxFilterRadius, Mitchell's B or C above kMaxMitchellBC, a
// shutter curve's bad points or file).
// Degenerate parameters (sigma, width or radius 0) give the comb and, when
// `note` is given, a sentence saying so.
std::shared_ptr<const Filter> parse_filter(std::string_view spec, std::string* note = nullptr);

// The names parse_filter accepts (canonical names, then aliases).
const std::vector<std::string>& filter_names();

// What a kind's factory reads: the parsed key=value pairs, the spec, the note
// (defined in host/src/filters/common.hpp, not part of the interface).
class FilterParams;

// One kind of filter as parse_filter knows it: one entry per filter class (or
// per preset of one, like bspline and catmull-rom of the Mitchell class).
struct FilterKind {
  std::string name;                  // canonical, what Filter::name() returns
  std::vector<std::string> aliases;  // other names for it, lower case
  // Keys in spec() order, each with its default when every key takes its
  // default (gaussian's radius is 3 sigma in general).
  std::vector<std::pair<std::string, double>> keys;
  // Builds the filter (or the comb, for degenerate parameters); parse_filter calls it.
  std::shared_ptr<const Filter> (*create)(const FilterParams& params) = nullptr;
  // Keys whose value is text, kept as written (curve's points and file), in
  // spec() order after `keys`, each with its default ("" for none).
  std::vector<std::pair<std::string, std::string>> text_keys = {};
};

// Every kind, in the order filter_names() lists them.
const std::vector<FilterKind>& filter_kinds();

}  // namespace accumcl
