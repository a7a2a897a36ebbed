// Sample schedules as docs/schedules.md defines them; the formulas
// are repeated in docs/schedules.md.
#include "accumcl/schedule.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/random.hpp"
#include "accumcl/sobol.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

namespace accumcl {
namespace {

// Dimensions of the random stream (key (seed, frame, pass, dimension)).
constexpr std::uint32_t kDimXi[3] = {0, 1, 2};  // xi for t, x, y
constexpr std::uint32_t kDimPermX = 3, kDimPermY = 4;  // jitter --joint: the shuffles of x and y
// Pass word reserved for per-frame draws (Sobol' scramble seeds); N < kMaxSamples never reaches it.
constexpr std::uint32_t kFramePass = 0xffffffffu;

constexpr double kBelowOne = 0x1.fffffffffffffp-1;  // the largest double < 1

// Neumaier's compensated sum.
class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    if (std::fabs(sum_) >= std::fabs(x))
      c_ += (sum_ - t) + x;
    else
      c_ += (x - t) + sum_;
    sum_ = t;
  }
  double value() const { return sum_ + c_; }

 private:
  double sum_ = 0, c_ = 0;
};

double clamp01(double u) { return u < 0 ? 0 : (u > kBelowOne ? kBelowOne : u); }

// Radical inverse of i in base b.
double radical_inverse(std::uint64_t i, unsigned base) {
  const double inv = 1.0 / base;
  double scale = inv, r = 0;
  for (; i != 0; i /= base, scale *= inv) r += static_cast<double>(i % base) * scale;
  return r;
}

// rank[i] = the rank of the radical inverse of i among those of 0..n-1: the
// grid's x (base 2) or y (base 3) cell of pass i. Each axis then sees every
// midpoint (k + 1/2)/n once, and (t, x, y) is spread like a Hammersley set.
std::vector<std::uint32_t> radical_inverse_ranks(std::uint32_t n, unsigned base) {
  std::vector<std::pair<double, std::uint32_t>> key(n);
  for (std::uint32_t i = 0; i < n; ++i) key[i] = {radical_inverse(i, base), i};
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> rank(n);
  for (std::uint32_t r = 0; r < n; ++r) rank[key[r].second] = r;
  return rank;
}

// A permutation of 0..n-1 by Fisher–Yates, each swap keyed by (seed, frame, j, dim).
std::vector<std::uint32_t> shuffled(std::uint32_t n, std::uint64_t seed, std::int64_t frame,
                                    std::uint32_t dim) {
  std::vector<std::uint32_t> p(n);
  std::iota(p.begin(), p.end(), 0u);
  for (std::uint32_t j = n; j-- > 1;) {
    auto k = static_cast<std::uint32_t>(uniform01(seed, frame, j, dim) * (j + 1.0));
    if (k > j) k = j;
    std::swap(p[j], p[k]);
  }
  return p;
}

std::uint64_t frame_key(std::uint64_t seed, std::int64_t frame, std::uint32_t dim) {
  const auto w = philox_words(seed, frame, kFramePass, dim);
  return (static_cast<std::uint64_t>(w[1]) << 32) | w[0];
}

// The points u_i in [0, 1)^dims of one frame; dims is 1 or 3.
class PointGenerator {
 public:
  PointGenerator(const ScheduleOptions& o, std::int64_t frame, unsigned dims)
      : o_(o), frame_(frame), n_(static_cast<std::uint32_t>(o.samples)) {
    if (o.points == PointSet::Grid && dims > 1) {
      perm_x_ = radical_inverse_ranks(n_, 2);
      perm_y_ = radical_inverse_ranks(n_, 3);
    }
    if (o.points == PointSet::Jitter && dims > 1) {
      perm_x_ = shuffled(n_, o.seed, frame, kDimPermX);
      perm_y_ = shuffled(n_, o.seed, frame, kDimPermY);
    }
    if (o.points == PointSet::Sobol)
      for (unsigned d = 0; d < dims; ++d) key_[d] = frame_key(o.seed, frame, d);
  }

  double operator()(std::uint32_t i, unsigned d) const {
    const double n = n_;
    switch (o_.points) {
      case PointSet::Grid: {
        const std::uint32_t cell = d == 0 ? i : (d == 1 ? perm_x_[i] : perm_y_[i]);
        return (cell + 0.5) / n;
      }
      case PointSet::Jitter: {
        const double xi = uniform01(o_.seed, frame_, i, kDimXi[d]);
        const std::uint32_t cell = d == 0 ? i : (d == 1 ? perm_x_[i] : perm_y_[i]);
        return clamp01((cell + xi) / n);
      }
      case PointSet::Random:
        return uniform01(o_.seed, frame_, i, kDimXi[d]);
      case PointSet::Sobol:
        return o_.scramble == Scramble::Owen ? sobol_owen(i, static_cast<int>(d), key_[d])
                                             : sobol_shift(i, static_cast<int>(d), key_[d]);
    }
    return 0;
  }

 private:
  const ScheduleOptions& o_;
  std::int64_t frame_;
  std::uint32_t n_;
  std::vector<std::uint32_t> perm_x_, perm_y_;
  std::uint64_t key_[3] = {0, 0, 0};
};

// -1 where h < 0, else +1 (h = 0 happens only on a set of zero probability).
double sign_of(double h) { return h < 0 ? -1.0 : 1.0; }

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

}  // namespace

Schedule make_schedule(const Filter& filter, const ScheduleOptions& o, std::int64_t frame) {
  if (o.samples < 1)
    throw InputError("--samples must be at least 1 (got " + std::to_string(o.samples) + ")");
  if (o.samples > kMaxSamples)
    throw InputError("--samples " + std::to_string(o.samples) + " is more than the " +
                     std::to_string(kMaxSamples) + " accepted");
  if (!(std::abs(o.shutter_offset) <= kMaxShutterOffset))  // also NaN and inf
    throw InputError("--shutter-offset must be a finite number of frames, at most " +
                     std::to_string(static_cast<long long>(kMaxShutterOffset)) + " either way");
  if (o.joint && !o.spatial) throw InputError("--joint needs a spatial filter (--spatial)");

  Schedule s;
  if (filter.is_comb()) {
    s.passes.push_back({o.shutter_offset, 1.0, 0.0, 0.0});
    if (o.samples != 1)
      s.notes.push_back("comb filter: one pass at t = 0 with weight 1, --samples " +
                        std::to_string(o.samples) + " ignored");
    return s;
  }

  const double R = filter.radius();
  if (!(R > 0) || !std::isfinite(R))
    throw InputError("filter " + filter.spec() + " has no finite support");
  // Weighted times spread evenly over the support: [-R, R] for the even
  // filters (lo + span = -R + 2R, as exact as before), [t0, tn] for a curve.
  const double lo = filter.support_begin(), span = filter.support_end() - lo;
  const auto n = static_cast<std::uint32_t>(o.samples);
  const unsigned dims = o.joint ? 3 : 1;
  const bool spatial_delta = o.joint && o.spatial->is_comb();
  // Monte Carlo factor of each spatial axis: x ~ |h_s| / A_s, weight h_s / (|h_s| / A_s).
  const double spatial_abs = (o.joint && !spatial_delta) ? o.spatial->abs_integral() : 1.0;

  const PointGenerator u(o, frame, dims);
  s.passes.resize(n);
  CompensatedSum sum;
  for (std::uint32_t i = 0; i < n; ++i) {
    Pass& p = s.passes[i];
    const double u0 = u(i, 0);
    double raw;  // the weight before normalisation (the "sum" numerator)
    if (o.weighting == Weighting::Weighted) {
      p.t = lo + span * u0;
      raw = filter.evaluate(p.t);
    } else {
      p.t = filter.inverse_abs_cdf(u0);
      raw = sign_of(filter.evaluate(p.t));
    }
    if (o.joint && !spatial_delta) {
      p.dx = o.spatial->inverse_abs_cdf(u(i, 1));
      p.dy = o.spatial->inverse_abs_cdf(u(i, 2));
      raw *= sign_of(o.spatial->evaluate(p.dx)) * sign_of(o.spatial->evaluate(p.dy));
    }
    p.weight = raw;
    sum.add(raw);
  }

  if (o.normalize == Normalize::Sum) {
    const double total = sum.value();
    if (total == 0 || !std::isfinite(total))
      throw InputError("the weights of " + std::to_string(n) + " samples of " + filter.spec() +
                       " sum to zero; use more --samples or --normalize exact");
    for (Pass& p : s.passes) p.weight /= total;
  } else {
    const double scale =
        (o.weighting == Weighting::Weighted ? span : filter.abs_integral()) * spatial_abs *
        spatial_abs / static_cast<double>(n);
    for (Pass& p : s.passes) p.weight *= scale;
  }
  if (o.shutter_offset != 0)
    for (Pass& p : s.passes) p.t += o.shutter_offset;
  return s;
}

Weighting parse_weighting(std::string_view s) {
  if (s == "weighted") return Weighting::Weighted;
  if (s == "importance") return Weighting::Importance;
  throw InputError("unknown weighting " + quoted(s) + " (expected weighted or importance)");
}

PointSet parse_points(std::string_view s) {
  if (s == "grid") return PointSet::Grid;
  if (s == "jitter") return PointSet::Jitter;
  if (s == "random") return PointSet::Random;
  if (s == "sobol") return PointSet::Sobol;
  throw InputError("unknown point set " + quoted(s) + " (expected grid, jitter, random or sobol)");
}

Normalize parse_normalize(std::string_view s) {
  if (s == "sum") return Normalize::Sum;
  if (s == "exact") return Normalize::Exact;
  throw InputError("unknown normalisation " + quoted(s) + " (expected sum or exact)");
}

Scramble parse_scramble(std::string_view s) {
  if (s == "owen") return Scramble::Owen;
  if (s == "shift") return Scramble::DigitalShift;
  throw InputError("unknown scramble " + quoted(s) + " (expected owen or shift)");
}

std::string to_string(Weighting w) { return w == Weighting::Weighted ? "weighted" : "importance"; }

std::string to_string(PointSet p) {
  switch (p) {
    case PointSet::Grid: return "grid";
    case PointSet::Jitter: return "jitter";
    case PointSet::Random: return "random";
    case PointSet::Sobol: return "sobol";
  }
  return "?";
}

std::string to_string(Normalize n) { return n == Normalize::Sum ? "sum" : "exact"; }

std::string to_string(Scramble s) { return s == Scramble::Owen ? "owen" : "shift"; }

}  // namespace accumcl
