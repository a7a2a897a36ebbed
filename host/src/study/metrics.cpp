// The study's metrics: errors against a reference, bias and spread over
// seeds, and the fence's fundamental (docs/study.md, "Columns").
#include "accumcl/study.hpp"

#include "accumcl/error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace accumcl::study {

// --- metrics ----------------------------------------------------------------

namespace {

void check_same_shape(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels)
    throw InputError("cannot compare a " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                     "x" + std::to_string(a.channels) + " image with a " + std::to_string(b.width) +
                     "x" + std::to_string(b.height) + "x" + std::to_string(b.channels) + " one");
}

}  // namespace

double psnr_from_rmse(double rmse) {
  return rmse > 0 ? -20.0 * std::log10(rmse) : std::numeric_limits<double>::infinity();
}

ErrorMetrics compare(const Image& image, const Image& reference) {
  check_same_shape(image, reference);
  double sum = 0, worst = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const double d = double(image.pixels[i]) - double(reference.pixels[i]);
    sum += d * d;
    worst = std::max(worst, std::fabs(d));
  }
  ErrorMetrics m;
  m.rmse = image.pixels.empty() ? 0.0 : std::sqrt(sum / double(image.pixels.size()));
  m.psnr = psnr_from_rmse(m.rmse);
  m.max_abs = worst;
  return m;
}

BiasSpread bias_spread(const std::vector<Image>& seeds, const Image& reference) {
  if (seeds.empty()) throw InputError("bias_spread: no images");
  for (const Image& s : seeds) check_same_shape(s, reference);
  const double k = double(seeds.size());
  double bias2 = 0, var = 0;
  const std::size_t n = reference.pixels.size();
  for (std::size_t i = 0; i < n; ++i) {
    double mean = 0;
    for (const Image& s : seeds) mean += double(s.pixels[i]);
    mean /= k;
    double v = 0;
    for (const Image& s : seeds) v += (double(s.pixels[i]) - mean) * (double(s.pixels[i]) - mean);
    const double d = mean - double(reference.pixels[i]);
    bias2 += d * d;
    var += v / k;
  }
  return n ? BiasSpread{std::sqrt(bias2 / double(n)), std::sqrt(var / double(n))} : BiasSpread{};
}

Phasor fence_fundamental(const Image& image, double period) {
  Phasor c;
  if (image.width <= 0 || image.height <= 0 || !(period > 0)) return c;
  const int y = image.height / 2;
  for (int x = 0; x < image.width; ++x) {
    const double phase = 2.0 * M_PI * (x + 0.5) / period;
    const double v = image.at(x, y, 0);
    c.re += v * std::cos(phase);
    c.im -= v * std::sin(phase);
  }
  c.re *= 2.0 / image.width;
  c.im *= 2.0 / image.width;
  return c;
}

double fundamental_contrast(const Phasor& c, const Phasor& still) {
  const double norm = still.re * still.re + still.im * still.im;
  if (!(norm > 0)) return std::numeric_limits<double>::quiet_NaN();
  return (c.re * still.re + c.im * still.im) / norm;
}

}  // namespace accumcl::study
