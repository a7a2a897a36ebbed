// curve and trapezoid: a piecewise-linear shutter h(t) through points
// (t_i, v_i), zero outside [t_0, t_n], divided by its area so that it
// integrates to 1. Not even in general: its support is [t_0, t_n] and its
// Fourier transform complex. See docs/filters.md.
#include "common.hpp"

#include "accumcl/error.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace accumcl::filter_detail {
namespace {

// More points than a measured shutter curve has (Cycles samples its curve at
// 256 points), few enough that a CSV's table stays cheap.
constexpr std::size_t kMaxCurvePoints = 1 << 16;
// A curve file's bytes: 256 a point at the most points, room for comments
// and padding.
constexpr std::size_t kMaxCurveFileBytes = std::size_t(16) << 20;

// G(x) = (sin x - x cos x) / x^2; below |x| = 1, where the difference
// cancels, its series sum_{k>=1} (-1)^(k+1) 2k x^(2k-1) / (2k+1)! (terms
// shrink by x^2/(4k^2) or faster: 12 of them reach rounding).
double odd_moment(double x) {
  if (std::abs(x) >= 1.0) return (std::sin(x) - x * std::cos(x)) / (x * x);
  double power = x, fact = 6.0, sum = 0.0;  // x^(2k-1), (2k+1)!
  for (int k = 1; k <= 12; ++k) {
    sum += (k % 2 ? 1.0 : -1.0) * 2.0 * k * power / fact;
    power *= x * x;
    fact *= (2.0 * k + 2.0) * (2.0 * k + 3.0);
  }
  return sum;
}

class Curve final : public Filter {
 public:
  // `t` strictly increasing, `v` >= 0 with a positive area (create() checks).
  Curve(std::string name, std::string spec, std::vector<double> t, std::vector<double> v)
      : name_(std::move(name)), spec_(std::move(spec)), t_(std::move(t)), v_(std::move(v)) {
    const std::size_t n = t_.size() - 1;
    prefix_.assign(n + 1, 0.0);
    suffix_.assign(n + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k) prefix_[k + 1] = prefix_[k] + mass(k);
    for (std::size_t k = n; k-- > 0;) suffix_[k] = suffix_[k + 1] + mass(k);
    area_ = prefix_[n];
    for (double x : v_) h_.push_back(x / area_);
    even_ = true;
    for (std::size_t i = 0; i <= n; ++i) even_ = even_ && t_[i] == -t_[n - i] && v_[i] == v_[n - i];
  }

  std::string name() const override { return name_; }
  std::string spec() const override { return spec_; }
  double radius() const override { return std::max(std::abs(t_.front()), std::abs(t_.back())); }
  double support_begin() const override { return t_.front(); }
  double support_end() const override { return t_.back(); }
  bool is_even() const override { return even_; }
  double evaluate(double t) const override {
    if (!(t >= t_.front() && t <= t_.back())) return 0.0;
    if (even_) t = -std::abs(t);  // the left half, so that h(-t) == h(t) to the bit
    const std::size_t k = piece(t);
    return h_[k] + (h_[k + 1] - h_[k]) * ((t - t_[k]) / (t_[k + 1] - t_[k]));
  }
  double integral() const override { return 1.0; }
  double abs_integral() const override { return 1.0; }

  // Left of the median the mass from t_0 to t, right of it 1 minus the mass
  // from t to t_n, each from its own end (full relative precision near
  // either end, as the even filters' tails).
  double abs_cdf(double t) const override {
    if (std::isnan(t)) return t;
    if (t <= t_.front()) return 0.0;
    if (t >= t_.back()) return 1.0;
    const std::size_t k = piece(t);
    const double x = t - t_[k], s = slope(k);
    const double left = (prefix_[k] + x * (v_[k] + 0.5 * s * x)) / area_;
    if (left <= 0.5) return left;
    const double y = t_[k + 1] - t;
    return 1.0 - (suffix_[k + 1] + y * (v_[k + 1] - 0.5 * s * y)) / area_;
  }
  double cdf(double t) const override { return abs_cdf(t); }  // h >= 0 and its integral is 1

  // The piece holding the mass u (u <= 1/2, from the left) or 1 - u (from
  // the right), then the root of the piece's quadratic in the form that does
  // not cancel.
  double inverse_abs_cdf(double u) const override {
    if (std::isnan(u)) return u;
    if (u <= 0.0) return t_.front();
    if (u >= 1.0) return t_.back();
    const std::size_t n = t_.size() - 1;
    if (u <= 0.5) {
      const double m = u * area_;
      // The first piece whose end holds at least m.
      const std::size_t k =
          static_cast<std::size_t>(std::lower_bound(prefix_.begin() + 1, prefix_.end(), m) - prefix_.begin()) - 1;
      const std::size_t kk = std::min(k, n - 1);
      const double x = root(v_[kk], slope(kk), m - prefix_[kk], t_[kk + 1] - t_[kk]);
      return std::min(t_[kk] + x, t_[kk + 1]);
    }
    const double m = (1.0 - u) * area_;
    // The last piece whose start holds at least m of the mass to its right.
    std::size_t lo = 0, hi = n - 1;  // suffix_ does not increase
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      if (suffix_[mid] >= m) lo = mid;
      else hi = mid - 1;
    }
    const std::size_t k = lo;
    const double y = root(v_[k + 1], -slope(k), m - suffix_[k + 1], t_[k + 1] - t_[k]);
    return std::max(t_[k + 1] - y, t_[k]);
  }

  // Each piece on [c - d, c + d] with mean height m and slope s contributes
  // e^(-i w c) (2 d m sinc(2 f d) - 2 i d^2 s G(w d)), w = 2 pi f,
  // sinc(x) = sin(pi x)/(pi x), G(x) = (sin x - x cos x)/x^2: the cosine
  // and sine moments of m + s (t - c) over [-d, d].
  std::complex<double> transform(double f) const override {
    const double w = 2.0 * kPi * f;
    double re = 0.0, im = 0.0;
    for (std::size_t k = 0; k + 1 < t_.size(); ++k) {
      const double d = 0.5 * (t_[k + 1] - t_[k]), c = t_[k] + d;
      const double mean = 0.5 * (h_[k] + h_[k + 1]), s = (h_[k + 1] - h_[k]) / (2.0 * d);
      const double a = 2.0 * d * mean * sinc(2.0 * f * d), b = -2.0 * d * d * s * odd_moment(w * d);
      const double cs = std::cos(w * c), sn = -std::sin(w * c);  // e^(-i w c)
      re += a * cs - b * sn;
      im += a * sn + b * cs;
    }
    return {re, even_ ? 0.0 : im};
  }
  double frequency_response(double f) const override { return transform(f).real(); }
  std::vector<double> breakpoints() const override { return t_; }

 private:
  std::size_t piece(double t) const {
    const auto k = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
    return std::min(k, t_.size() - 1) - 1;
  }
  double slope(std::size_t k) const { return (v_[k + 1] - v_[k]) / (t_[k + 1] - t_[k]); }
  double mass(std::size_t k) const { return 0.5 * (v_[k] + v_[k + 1]) * (t_[k + 1] - t_[k]); }
  // The x in [0, len] with a x + s x^2 / 2 = m (a >= 0 the height at the
  // piece's end, s the slope away from it).
  static double root(double a, double s, double m, double len) {
    if (!(m > 0.0)) return 0.0;
    double x;
    if (s == 0.0) x = m / a;
    else if (a == 0.0) x = std::sqrt(2.0 * m / s);
    else x = 2.0 * m / (a + std::sqrt(std::max(0.0, a * a + 2.0 * s * m)));
    return std::clamp(x, 0.0, len);
  }
  PiecewisePolynomial exact_cdf() const override {
    std::vector<std::vector<double>> density;
    for (std::size_t k = 0; k + 1 < t_.size(); ++k) density.push_back({h_[k], slope(k) / area_});
    return cdf_of_density(*this, t_, density);
  }

  std::string name_, spec_;
  std::vector<double> t_, v_, h_;       // the points, the weights as given and normalised
  std::vector<double> prefix_, suffix_;  // area of v left of t_k, right of t_k
  double area_ = 0.0;
  bool even_ = false;
};

// ---------------------------------------------------------------------------
// Reading and checking the points

struct Points {
  std::vector<double> t, v;
};

// Checks what a curve needs: at least two points, t strictly increasing,
// finite, within kMaxFilterRadius, weights >= 0 with a positive area.
// `where(i)` names point i in a message.
template <class Where>
void check_points(const Points& p, std::string_view spec, const Where& where) {
  const std::string in = " in filter '" + echo(std::string(spec)) + "'";
  if (p.t.size() < 2)
    throw InputError("a shutter curve needs at least two points t/weight (got " + std::to_string(p.t.size()) + ")" +
                     in);
  if (p.t.size() > kMaxCurvePoints)
    throw InputError("a shutter curve takes at most " + std::to_string(kMaxCurvePoints) + " points (got " +
                     std::to_string(p.t.size()) + ")" + in);
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    if (!(std::abs(p.t[i]) <= kMaxFilterRadius))
      throw InputError(where(i) + ": t is beyond " + format_number(kMaxFilterRadius) + " frames" + in);
    if (p.v[i] < 0.0 || std::signbit(p.v[i]))
      throw InputError(where(i) + ": the weight is negative" + in +
                       " (a shutter's opening is at least 0; importance sampling draws times from it)");
    if (i > 0 && !(p.t[i] > p.t[i - 1]))
      throw InputError(where(i) + ": t must increase from point to point (the one before is at t = " +
                       format_number(p.t[i - 1]) + ")" + in);
  }
  // The sums Curve makes, in its order: each piece's mass and slope, their
  // running area, and the heights divided by it must all be finite (an
  // infinite area once divided every height to zero, a silent comb of nothing).
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < p.t.size(); ++i) {
    const double mass = 0.5 * (p.v[i] + p.v[i + 1]) * (p.t[i + 1] - p.t[i]);
    const double slope = (p.v[i + 1] - p.v[i]) / (p.t[i + 1] - p.t[i]);
    if (!std::isfinite(mass) || !std::isfinite(area + mass))
      throw InputError(where(i + 1) + ": the area under the shutter curve overflows double range (at most about 1.8e308)" +
                       in);
    if (!std::isfinite(slope))
      throw InputError(where(i + 1) + ": the slope from the point before overflows double range (the weights are too far "
                       "apart for the step in t)" + in);
    area += mass;
  }
  if (!(area > 0.0)) throw InputError("every weight of the shutter curve is zero" + in);
  for (std::size_t i = 0; i < p.t.size(); ++i)
    if (!std::isfinite(p.v[i] / area) ||
        (i + 1 < p.t.size() && !std::isfinite((p.v[i + 1] - p.v[i]) / (p.t[i + 1] - p.t[i]) / area)))
      throw InputError(where(i) + ": the weight divided by the curve's area (" + format_number(area) +
                       ") overflows double range" + in);
  if (!(p.t.back() - p.t.front() >= kMinScale))
    throw InputError("the shutter curve spans less than " + format_number(kMinScale) + " frames" + in);
}

// "t0/v0;t1/v1;..." as the points= key holds it.
Points parse_points(const std::string& text, std::string_view spec) {
  Points p;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t semi = std::min(text.find(';', pos), text.size());
    std::string item = text.substr(pos, semi - pos);
    pos = semi + 1;
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.pop_back();
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    if (item.empty() && pos > text.size() && !p.t.empty()) break;  // a trailing ';'
    const std::size_t slash = item.find('/');
    if (slash == std::string::npos || item.find('/', slash + 1) != std::string::npos)
      throw InputError("'" + echo(item) + "' is not a point t/weight in filter '" + echo(std::string(spec)) +
                       "' (want points=t0/v0;t1/v1;...)");
    p.t.push_back(parse_number(item, item.substr(0, slash), spec, true));
    p.v.push_back(parse_number(item, item.substr(slash + 1), spec, true));
  }
  check_points(p, spec, [&](std::size_t i) {
    return "point " + std::to_string(i + 1) + " '" + format_number(p.t[i]) + "/" + format_number(p.v[i]) + "'";
  });
  return p;
}

// A CSV of two columns t,weight: blank lines and lines starting with '#'
// skipped, a first line that is not two numbers taken as a header. Read in
// chunks within kMaxCurveFileBytes and kMaxCurvePoints, so that a
// file without end (/dev/zero, a FIFO fed forever) or far larger than any
// curve is refused as soon as it passes either bound, not read into memory.
Points read_points(const std::string& path, std::string_view spec) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError("shutter curve file '" + echo(path, 200) + "': is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const std::string why = std::strerror(errno);
    throw InputError("shutter curve file '" + echo(path, 200) + "': cannot open (" + why + ")");
  }
  std::vector<char> chunk(1 << 16);
  std::size_t at = 0, have = 0, bytes = 0;
  // The next line without its '\n' into `line`; false at the end of the file.
  auto next_line = [&](std::string& line) {
    line.clear();
    for (;;) {
      if (at == have) {
        in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        have = static_cast<std::size_t>(in.gcount());
        at = 0;
        if (in.bad()) throw InputError("shutter curve file '" + echo(path, 200) + "': read error");
        if (have == 0) return !line.empty();  // a last line without '\n'
        if ((bytes += have) > kMaxCurveFileBytes)
          throw InputError("shutter curve file '" + echo(path, 200) + "': longer than " +
                           std::to_string(kMaxCurveFileBytes) + " bytes, the bound of a curve file (at most " +
                           std::to_string(kMaxCurvePoints) + " points)");
      }
      const char* from = chunk.data() + at;
      const char* nl = static_cast<const char*>(std::memchr(from, '\n', have - at));
      const std::size_t len = nl ? static_cast<std::size_t>(nl - from) : have - at;
      line.append(from, len);
      at += len + (nl ? 1 : 0);
      if (nl) return true;
    }
  };
  Points p;
  std::vector<std::size_t> line_of;
  std::string line;
  std::size_t number = 0;
  bool first = true;
  while (next_line(line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    const std::string where = path + ":" + std::to_string(number);
    const std::size_t comma = line.find(',');
    bool ok = comma != std::string::npos && line.find(',', comma + 1) == std::string::npos;
    double t = 0.0, v = 0.0;
    if (ok) {
      auto field = [&](std::size_t from, std::size_t to) {
        std::string f = line.substr(from, to - from);
        const std::size_t s = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
        return s == std::string::npos ? std::string() : f.substr(s, e - s + 1);
      };
      const std::string ft = field(0, comma), fv = field(comma + 1, line.size());
      try {
        t = parse_number(where, ft, spec, true);
        v = parse_number(where, fv, spec, true);
      } catch (const InputError&) {
        ok = false;
      }
    }
    if (!ok) {
      if (first) {  // a header
        first = false;
        continue;
      }
      throw InputError(echo(where, 200) + ": '" + echo(line) + "' is not two numbers t,weight (shutter curve file)");
    }
    first = false;
    if (p.t.size() == kMaxCurvePoints)
      throw InputError("shutter curve file '" + echo(path, 200) + "': more than " + std::to_string(kMaxCurvePoints) +
                       " points (line " + std::to_string(number) + "), the bound of a curve");
    p.t.push_back(t);
    p.v.push_back(v);
    line_of.push_back(number);
  }
  check_points(p, spec, [&](std::size_t i) { return echo(path, 200) + ":" + std::to_string(line_of[i]); });
  return p;
}

std::string points_text(const Points& p) {
  std::string s;
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    if (i > 0) s += ';';
    s += format_number(p.t[i]);
    s += '/';
    s += format_number(p.v[i]);
  }
  return s;
}

std::shared_ptr<const Filter> create_curve(const FilterParams& params) {
  const bool has_points = params.has("points"), has_file = params.has("file");
  if (has_points && has_file)
    throw InputError("filter '" + echo(params.spec()) + "' gives both points= and file= (give one)");
  if (has_file) {
    const std::string path = params.text("file");
    if (path.empty()) throw InputError("empty file= in filter '" + echo(params.spec()) + "'");
    Points p = read_points(path, params.spec());
    return std::make_shared<Curve>("curve", "curve:file=" + path, std::move(p.t), std::move(p.v));
  }
  Points p = parse_points(params.text("points"), params.spec());
  std::string spec = "curve:points=" + points_text(p);
  return std::make_shared<Curve>("curve", std::move(spec), std::move(p.t), std::move(p.v));
}

// RenderMan's shutteropening: over the interval of width W centred on 0,
// the opening rises linearly from 0 to 1 over the fraction [0, A], is fully
// open over [A, B] and falls to 0 over [B, 1].
std::shared_ptr<const Filter> create_trapezoid(const FilterParams& params) {
  const double a = params.get("open"), b = params.get("close"), w = params.get("width");
  if (a > 1.0 || b > 1.0 || a > b)
    throw InputError("filter '" + echo(params.spec()) + "' needs 0 <= open <= close <= 1 (got open=" +
                     format_number(a) + ", close=" + format_number(b) + ")");
  if (auto comb = params.comb_if_degenerate("width", w)) return comb;
  params.require_radius("width", 0.5 * w, "width/2");
  Points p;
  auto add = [&](double t, double v) {
    if (!p.t.empty() && t <= p.t.back()) {
      p.v.back() = std::max(p.v.back(), v);  // open = 0 or close = 1: the end is a full opening
      return;
    }
    p.t.push_back(t);
    p.v.push_back(v);
  };
  const double lo = -0.5 * w;
  add(lo, a > 0.0 ? 0.0 : 1.0);
  add(lo + a * w, 1.0);
  add(lo + b * w, 1.0);
  add(0.5 * w, b < 1.0 ? 0.0 : 1.0);
  std::string spec = "trapezoid:open=" + format_number(a) + ",close=" + format_number(b) + ",width=" + format_number(w);
  check_points(p, spec, [](std::size_t i) { return "point " + std::to_string(i + 1); });
  return std::make_shared<Curve>("trapezoid", std::move(spec), std::move(p.t), std::move(p.v));
}

}  // namespace

FilterKind curve_kind() {
  return {"curve", {}, {}, &create_curve, {{"points", "-0.5/1;0.5/1"}, {"file", ""}}};
}
FilterKind trapezoid_kind() {
  return {"trapezoid", {}, {{"open", 0.0}, {"close", 1.0}, {"width", 1.0}}, &create_trapezoid};
}

}  // namespace accumcl::filter_detail
