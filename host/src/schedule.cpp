// Sample schedules as docs/schedules.md defines them; the formulas
// are repeated in docs/schedules.md.
#include "accumcl/schedule.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/random.hpp"
#include "accumcl/sobol.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

namespace accumcl {
namespace {

// A pass's point has up to five dimensions d: t (0), then x, y (1, 2) with
// --joint, then the lens's two (1, 2 without --joint, 3, 4 with it). Sobol'
// points use Sobol' dimension d; the others take these counters of the
// random stream (key (seed, frame, pass, dimension)) and grid radical bases.
constexpr unsigned kMaxDims = 5;
constexpr std::uint32_t kDimXi[kMaxDims] = {0, 1, 2, 5, 6};  // xi of dimension d (jitter, random)
constexpr std::uint32_t kDimPerm[kMaxDims] = {0, 3, 4, 7, 8};  // jitter: the shuffle of dimension d >= 1
constexpr unsigned kGridBase[kMaxDims] = {0, 2, 3, 5, 7};     // grid: the radical base of dimension d >= 1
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

// The points u_i in [0, 1)^dims of one frame; dims is 1 to kMaxDims.
class PointGenerator {
 public:
  PointGenerator(const ScheduleOptions& o, std::int64_t frame, unsigned dims)
      : o_(o), frame_(frame), n_(static_cast<std::uint32_t>(o.samples)) {
    for (unsigned d = 1; d < dims; ++d) {
      if (o.points == PointSet::Grid) perm_[d] = radical_inverse_ranks(n_, kGridBase[d]);
      if (o.points == PointSet::Jitter) perm_[d] = shuffled(n_, o.seed, frame, kDimPerm[d]);
    }
    if (o.points == PointSet::Sobol)
      for (unsigned d = 0; d < dims; ++d) key_[d] = frame_key(o.seed, frame, d);
  }

  double operator()(std::uint32_t i, unsigned d) const {
    const double n = n_;
    switch (o_.points) {
      case PointSet::Grid: {
        const std::uint32_t cell = d == 0 ? i : perm_[d][i];
        return (cell + 0.5) / n;
      }
      case PointSet::Jitter: {
        const double xi = uniform01(o_.seed, frame_, i, kDimXi[d]);
        const std::uint32_t cell = d == 0 ? i : perm_[d][i];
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
  std::vector<std::uint32_t> perm_[kMaxDims];  // grid and jitter: the cell of pass i in dimension d >= 1
  std::uint64_t key_[kMaxDims] = {};
};

// -1 where h < 0, else +1 (h = 0 happens only on a set of zero probability).
double sign_of(double h) { return h < 0 ? -1.0 : 1.0; }

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

// A table's schedule (--schedule FILE), with a note where its lens columns
// and the scene disagree.
Schedule table_schedule(const std::vector<Pass>& table, bool lens) {
  Schedule s{table, {}};
  const bool any_lens =
      std::any_of(table.begin(), table.end(), [](const Pass& p) { return p.lu != 0 || p.lv != 0; });
  if (lens && !any_lens)
    s.notes.push_back("the schedule file's passes all look through the centre of the lens (lu = lv = 0): "
                      "no depth of field");
  if (!lens && any_lens)
    s.notes.push_back("the schedule file's lu, lv are unused: the scene has no lens "
                      "(a 3D scene whose camera has an aperture)");
  return s;
}

// --- the CSV of a schedule ---------------------------------------------------

enum Column { kIndex, kT, kWeight, kDx, kDy, kLu, kLv, kColumns };
constexpr const char* kColumnNames[kColumns] = {"index", "t", "weight", "dx", "dy", "lu", "lv"};
constexpr std::size_t kMaxCsvLine = 4096;  // characters a row, far above 7 numbers of 17 digits

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trimmed(line.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                              : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// A number as `accumcl schedule` writes it (or any decimal float, an
// optional '+' before it), parsed without the locale.
enum class Number { Ok, NotANumber, OutOfRange };
Number parse_number(std::string_view f, double& x) {
  if (f.size() > 1 && f[0] == '+' && f[1] != '-') f.remove_prefix(1);
  const char* end = f.data() + f.size();
  const auto r = std::from_chars(f.data(), end, x);
  if (f.empty() || r.ptr != end) return Number::NotANumber;
  if (r.ec == std::errc::result_out_of_range) return Number::OutOfRange;
  return r.ec == std::errc() ? Number::Ok : Number::NotANumber;
}

std::string format_number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

std::string schedule_csv(const Schedule& schedule, bool lens) {
  std::string out = lens ? "index,t,weight,dx,dy,lu,lv\n" : "index,t,weight,dx,dy\n";
  out.reserve(out.size() + schedule.passes.size() * (lens ? 136 : 96));
  char line[256];
  for (std::size_t i = 0; i < schedule.passes.size(); ++i) {
    const Pass& p = schedule.passes[i];
    const int len = lens ? std::snprintf(line, sizeof line, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, p.t,
                                         p.weight, p.dx, p.dy, p.lu, p.lv)
                         : std::snprintf(line, sizeof line, "%zu,%.17g,%.17g,%.17g,%.17g\n", i, p.t, p.weight,
                                         p.dx, p.dy);
    out.append(line, static_cast<std::size_t>(len));
  }
  return out;
}

std::vector<Pass> load_schedule_csv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a schedule CSV");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
  auto at = [&](std::int64_t row) { return path + ": row " + std::to_string(row); };
  auto at_column = [&](std::int64_t row, int c) { return at(row) + ", column " + kColumnNames[c]; };

  // Reads one line (without its '\n' and a '\r' before it); false at the end.
  std::int64_t row = 0;
  char buf[kMaxCsvLine + 2];
  std::string_view line;
  auto next_line = [&]() -> bool {
    in.getline(buf, sizeof buf);
    if (in.fail() && !in.bad() && in.gcount() > 0 && !in.eof())
      throw InputError(at(row + 1) + ": longer than " + std::to_string(kMaxCsvLine) + " characters");
    if (in.fail()) return false;
    ++row;
    const auto got = static_cast<std::size_t>(in.gcount());
    line = std::string_view(buf, in.eof() ? got : got - 1);  // gcount counts the '\n' it took
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  };

  const std::string expected = "index,t,weight,dx,dy[,lu,lv]";
  if (!next_line()) throw InputError(path + ": empty: expected the header " + expected);
  std::string_view header = line;
  if (header.substr(0, 3) == "\xEF\xBB\xBF") header.remove_prefix(3);  // a UTF-8 byte order mark
  int slot[kColumns];  // the field of each column, -1 where absent
  std::fill(std::begin(slot), std::end(slot), -1);
  const std::vector<std::string_view> names = split_fields(header);  // views of the header's line
  const std::size_t columns = names.size();
  for (std::size_t f = 0; f < columns; ++f) {
    const auto* it = std::find(std::begin(kColumnNames), std::end(kColumnNames), names[f]);
    if (it == std::end(kColumnNames))
      throw InputError(at(1) + ", column " + std::to_string(f + 1) + ": unknown column \"" +
                       echo(std::string(names[f])) + "\" (the header is " + expected + ")");
    const auto c = static_cast<int>(it - std::begin(kColumnNames));
    if (slot[c] >= 0) throw InputError(at(1) + ": column " + kColumnNames[c] + " appears twice");
    slot[c] = static_cast<int>(f);
  }
  for (int c = 0; c < kColumns; ++c)
    if (slot[c] < 0 && (c < kLu || slot[kLu] >= 0 || slot[kLv] >= 0))
      throw InputError(at(1) + ": missing column " + kColumnNames[c] + " (the header is " + expected + ")");

  std::vector<Pass> passes;
  std::int64_t blank = 0;  // the first of a run of empty rows; allowed only at the end
  while (next_line()) {
    if (trimmed(line).empty()) {
      if (!blank) blank = row;
      continue;
    }
    if (blank) throw InputError(at(blank) + ": empty row");
    if (static_cast<std::int64_t>(passes.size()) == kMaxSamples)
      throw InputError(at(row) + ": more than " + std::to_string(kMaxSamples) + " passes");
    const std::vector<std::string_view> fields = split_fields(line);
    if (fields.size() != columns)
      throw InputError(at(row) + ": " + std::to_string(fields.size()) + " field" + (fields.size() == 1 ? "" : "s") +
                       ", the header has " + std::to_string(columns));
    double v[kColumns] = {};
    for (int c = 0; c < kColumns; ++c) {
      if (slot[c] < 0) continue;
      const std::string_view f = fields[static_cast<std::size_t>(slot[c])];
      const Number got = parse_number(f, v[c]);
      if (got == Number::NotANumber)
        throw InputError(at_column(row, c) + ": expected a number, got \"" + echo(std::string(f)) + "\"");
      if (got == Number::OutOfRange)
        throw InputError(at_column(row, c) + ": \"" + echo(std::string(f)) + "\" is out of the range of a double");
      if (!std::isfinite(v[c]))
        throw InputError(at_column(row, c) + ": \"" + echo(std::string(f)) + "\" is not a finite number");
    }
    const auto index = static_cast<double>(passes.size());
    if (v[kIndex] != index)
      throw InputError(at_column(row, kIndex) + ": expected " + format_number(index) + " (passes numbered 0, 1, ... in order), got " +
                       echo(std::string(fields[static_cast<std::size_t>(slot[kIndex])])));
    if (!(std::fabs(v[kT]) <= kMaxShutterOffset))
      throw InputError(at_column(row, kT) + ": " + format_number(v[kT]) + " frames is beyond the bound of +-" +
                       format_number(kMaxShutterOffset));
    for (int c : {kDx, kDy})
      if (!(std::fabs(v[c]) <= kMaxFilterRadius))
        throw InputError(at_column(row, c) + ": " + format_number(v[c]) + " pixels is beyond the bound of +-" +
                         format_number(kMaxFilterRadius));
    // On the unit disk, with room for a table printed to fewer digits.
    const double r2 = v[kLu] * v[kLu] + v[kLv] * v[kLv];
    if (!(r2 <= 1 + 1e-9))
      throw InputError(at(row) + ", columns lu, lv: (" + format_number(v[kLu]) + ", " + format_number(v[kLv]) +
                       ") lies outside the unit disk (lu^2 + lv^2 = " + format_number(r2) +
                       "); the camera's aperture sets the lens's size");
    passes.push_back({v[kT], v[kWeight], v[kDx], v[kDy], v[kLu], v[kLv]});
  }
  if (in.bad()) throw InputError(path + ": read failed (" + std::strerror(errno) + ")");
  if (passes.empty()) throw InputError(path + ": no passes (a header and no rows)");
  return passes;
}

Schedule make_schedule(const Filter& filter, const ScheduleOptions& o, std::int64_t frame) {
  if (o.table) return table_schedule(*o.table, o.lens);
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
  // The comb is one instant: without a lens, one pass; with one, N passes at
  // that instant, each through its own point of the lens.
  const bool comb = filter.is_comb();
  if (comb && !o.lens) {
    s.passes.push_back({o.shutter_offset, 1.0, 0.0, 0.0});
    if (o.samples != 1)
      s.notes.push_back("comb filter: one pass at t = 0 with weight 1, --samples " +
                        std::to_string(o.samples) + " ignored");
    return s;
  }

  double lo = 0, span = 0;
  if (!comb) {
    const double R = filter.radius();
    if (!(R > 0) || !std::isfinite(R))
      throw InputError("filter " + filter.spec() + " has no finite support");
    // Weighted times spread evenly over the support: [-R, R] for the even
    // filters (lo + span = -R + 2R, as exact as before), [t0, tn] for a curve.
    lo = filter.support_begin();
    span = filter.support_end() - lo;
  }
  const auto n = static_cast<std::uint32_t>(o.samples);
  const unsigned lens_dim = o.joint ? 3 : 1;  // the lens's first dimension
  const unsigned dims = lens_dim + (o.lens ? 2 : 0);
  const bool spatial_delta = o.joint && o.spatial->is_comb();
  // Monte Carlo factor of each spatial axis: x ~ |h_s| / A_s, weight h_s / (|h_s| / A_s).
  const double spatial_abs = (o.joint && !spatial_delta) ? o.spatial->abs_integral() : 1.0;

  const PointGenerator u(o, frame, dims);
  s.passes.resize(n);
  CompensatedSum sum;
  for (std::uint32_t i = 0; i < n; ++i) {
    Pass& p = s.passes[i];
    double raw;  // the weight before normalisation (the "sum" numerator)
    if (comb) {
      p.t = 0;
      raw = 1;
    } else if (o.weighting == Weighting::Weighted) {
      p.t = lo + span * u(i, 0);
      raw = filter.evaluate(p.t);
    } else {
      p.t = filter.inverse_abs_cdf(u(i, 0));
      raw = sign_of(filter.evaluate(p.t));
    }
    if (o.joint && !spatial_delta) {
      p.dx = o.spatial->inverse_abs_cdf(u(i, 1));
      p.dy = o.spatial->inverse_abs_cdf(u(i, 2));
      raw *= sign_of(o.spatial->evaluate(p.dx)) * sign_of(o.spatial->evaluate(p.dy));
    }
    // The lens is uniform on the disk (the aperture's box): weight 1 for
    // weighted and importance weighting alike.
    if (o.lens) {
      const std::array<double, 2> l = concentric_disk(u(i, lens_dim), u(i, lens_dim + 1));
      p.lu = l[0];
      p.lv = l[1];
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
    const double time_scale =
        comb ? 1.0 : (o.weighting == Weighting::Weighted ? span : filter.abs_integral());
    const double scale = time_scale * spatial_abs * spatial_abs / static_cast<double>(n);
    for (Pass& p : s.passes) p.weight *= scale;
  }
  if (o.shutter_offset != 0)
    for (Pass& p : s.passes) p.t += o.shutter_offset;
  return s;
}

std::array<double, 2> concentric_disk(double u, double v) {
  const double a = 2 * u - 1, b = 2 * v - 1;
  if (a == 0 && b == 0) return {0.0, 0.0};
  constexpr double quarter_pi = std::numbers::pi / 4;
  double r, phi;
  if (std::fabs(a) > std::fabs(b)) {
    r = a;
    phi = quarter_pi * (b / a);
  } else {
    r = b;
    phi = 2 * quarter_pi - quarter_pi * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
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
