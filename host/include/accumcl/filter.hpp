// Temporal (and spatial) reconstruction filters: pure maths, no OpenCL.
//
// Every filter h is normalised so that its integral over its support
// [-radius(), radius()] is 1. See docs/filters.md for each formula.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

class Filter {
 public:
  virtual ~Filter() = default;

  // "gaussian", "box", ... (the canonical name, aliases resolved).
  virtual std::string name() const = 0;
  // The spec with every parameter filled in, e.g. "gaussian:sigma=0.5,radius=1.5";
  // parse_filter(spec()) gives the same filter.
  virtual std::string spec() const = 0;
  // Support is [-radius(), radius()]; 0 for the comb.
  virtual double radius() const = 0;
  // h(t); 0 outside the support. The comb returns 0 everywhere (it is a delta).
  virtual double evaluate(double t) const = 0;
  // Integral of h over its support (1 by construction, up to rounding).
  virtual double integral() const = 0;
  // Integral of |h|; > 1 exactly when the filter has negative lobes.
  virtual double abs_integral() const = 0;
  // Area of the negative lobes, (abs_integral() - integral()) / 2.
  double negative_area() const { return 0.5 * (abs_integral() - integral()); }
  // F(t) = (1/abs_integral()) * integral_{-R}^{t} |h|; 0 below -R, 1 above R.
  virtual double abs_cdf(double t) const = 0;
  // F^-1(u) for u in [0, 1]: the smallest t with F(t) >= u.
  virtual double inverse_abs_cdf(double u) const = 0;
  // H(f) = integral h(t) cos(2 pi f t) dt, f in cycles per frame (or per pixel
  // for a spatial filter). Every filter here is even, so this is the whole
  // Fourier transform.
  virtual double frequency_response(double f) const = 0;
  bool is_comb() const { return radius() == 0.0; }
};

// Parses "NAME[:key=value,...]". Throws InputError naming the bad token
// (unknown name or key, a value that is not a finite non-negative number).
// Degenerate parameters (sigma, width or radius 0) give the comb and, when
// `note` is given, a sentence saying so.
std::shared_ptr<const Filter> parse_filter(std::string_view spec, std::string* note = nullptr);

// The names parse_filter accepts (canonical names, then aliases).
const std::vector<std::string>& filter_names();

}  // namespace accumcl
