// Planning: rates, edge modes, and the taps and weights of each output frame
// (resample_plan.hpp). Pure maths on frame numbers.
#include "accumcl/resample_plan.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>

namespace accumcl {

namespace {

bool parse_double(std::string_view text, double& out) {
  const std::string s(text);
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

// num/den for a decimal without exponent ("23.976" -> 23976/1000), so that
// frame times stay exact ratios of integers where the user typed such.
bool decimal_ratio(std::string_view text, double& num, double& den) {
  double v = 0;
  if (!parse_double(text, v)) return false;
  num = v;
  den = 1;
  // Only a plain decimal ([sign]digits.digits): an exponent, a hexadecimal
  // number ("0x1.1" is 1.0625, not 11/10) or spaces keep strtod's value.
  const auto dot = text.find('.');
  if (dot == std::string_view::npos || text.find_first_not_of("+-0123456789.") != std::string_view::npos)
    return true;
  const std::size_t decimals = text.size() - dot - 1;
  if (decimals > 9) return true;
  den = std::pow(10.0, static_cast<double>(decimals));
  num = std::round(v * den);
  return true;
}

// Rounding guard for times that should be exact ratios of integers.
constexpr double kTimeEps = 1e-9;

// The centre of output k in input-frame units: (k + offset) * in / out.
double centre_in_input_frames(const ResampleParams& p, std::int64_t k) {
  // (k + off) * (a/b) / (c/d) = (k + off) * a * d / (b * c)
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  return (static_cast<double>(k) + p.shutter_offset) * a * d / (b * c);
}

}  // namespace

Rate parse_rate(std::string_view text) {
  Rate r;
  const auto slash = text.find('/');
  bool ok;
  if (slash == std::string_view::npos) {
    ok = decimal_ratio(text, r.num, r.den);
  } else {
    ok = parse_double(text.substr(0, slash), r.num) && parse_double(text.substr(slash + 1), r.den);
  }
  if (!ok || !(r.num > 0) || !(r.den > 0) || !std::isfinite(r.value()))
    throw InputError("bad frame rate '" + echo(std::string(text)) +
                     "': expected a number > 0 (240, 23.976 or 24000/1001)");
  return r;
}

std::string to_string(const Rate& r) {
  char buf[64];
  if (r.den == 1) std::snprintf(buf, sizeof buf, "%.10g", r.num);
  else if (std::round(r.num) == r.num && std::round(r.den) == r.den &&
           std::fmod(r.den, 10.0) != 0.0)
    std::snprintf(buf, sizeof buf, "%.10g/%.10g", r.num, r.den);
  else std::snprintf(buf, sizeof buf, "%.10g", r.value());
  return buf;
}

EdgeMode parse_edge_mode(std::string_view s) {
  if (s == "renormalize") return EdgeMode::Renormalize;
  if (s == "clamp") return EdgeMode::Clamp;
  if (s == "strict") return EdgeMode::Strict;
  throw InputError("unknown edge mode '" + std::string(s) + "' (use renormalize, clamp or strict)");
}

std::string to_string(EdgeMode e) {
  switch (e) {
    case EdgeMode::Renormalize: return "renormalize";
    case EdgeMode::Clamp: return "clamp";
    case EdgeMode::Strict: return "strict";
  }
  return "?";
}

bool InputSequence::exists(std::int64_t f) const {
  return range.contains(f) && !std::binary_search(missing.begin(), missing.end(), f);
}

double filter_time(const ResampleParams& p, std::int64_t input, std::int64_t output) {
  // t = j*(out/in) - (k + off) = (j*b*c - (k + off)*a*d) / (a*d), in = a/b, out = c/d:
  // an exact integer numerator for integer rates.
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  const double num = static_cast<double>(input) * b * c - (static_cast<double>(output) + p.shutter_offset) * a * d;
  return num / (a * d);
}

std::vector<std::int64_t> support_frames(const Filter& filter, const ResampleParams& p,
                                         std::int64_t output) {
  if (!(std::abs(p.shutter_offset) <= kMaxShutterOffset))
    throw InputError("--shutter-offset must be a finite number of frames, at most " +
                     std::to_string(static_cast<long long>(kMaxShutterOffset)) + " either way");
  const double x = centre_in_input_frames(p, output);
  // Input frame numbers are at most kMaxFrameNumber: a centre beyond would
  // also overflow the int64 casts below.
  if (!(std::abs(x) <= static_cast<double>(kMaxFrameNumber)))
    throw InputError("output frame " + std::to_string(output) + " is centred on input frame " +
                     std::to_string(x) + ", beyond the frame numbers a sequence can hold (" +
                     max_frame_number_text() + ")");
  std::vector<std::int64_t> frames;
  if (filter.is_comb()) {
    frames.push_back(static_cast<std::int64_t>(std::floor(x + 0.5 + kTimeEps)));
    return frames;
  }
  const double R = filter.radius();
  const double half = R * p.in_rate.value() / p.out_rate.value();  // radius in input frames
  if (!(half < 1e7))
    throw InputError("the filter's support spans " + std::to_string(2 * half) +
                     " input frames; use a narrower filter or a lower --in-rate");
  const auto lo = static_cast<std::int64_t>(std::floor(x - half)) - 1;
  const auto hi = static_cast<std::int64_t>(std::ceil(x + half)) + 1;
  for (std::int64_t j = lo; j <= hi; ++j) {
    const double t = filter_time(p, j, output);
    if (std::abs(t) > R) continue;
    if (filter.evaluate(t) != 0.0) frames.push_back(j);
  }
  return frames;
}

bool support_complete(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                      std::int64_t output) {
  for (std::int64_t j : support_frames(filter, p, output))
    if (!seq.range.contains(j)) return false;
  return true;
}

std::string input_frame_text(const std::string& pattern, std::int64_t frame) {
  std::string s = "input frame " + std::to_string(frame);
  if (!pattern.empty()) {
    try {
      s += " (" + frame_path(pattern, frame) + ")";
    } catch (const InputError&) {
    }
  }
  return s;
}

namespace {

// The present frame nearest to j (ties to the earlier), or nullopt.
std::optional<std::int64_t> nearest_present(const InputSequence& seq, std::int64_t j) {
  for (std::int64_t d = 0; d <= seq.range.size(); ++d) {
    if (seq.exists(j - d)) return j - d;
    if (seq.exists(j + d)) return j + d;
  }
  return std::nullopt;
}

// "input frame 17 (f.0017.exr) is missing (needed by output frame 1; ...)".
InputError missing_frame(const InputSequence& seq, std::int64_t j, const std::string& who) {
  return InputError(input_frame_text(seq.pattern, j) + " is missing (needed by " + who +
                    "; --allow-missing skips missing frames)");
}

// The comb's one tap: input j (the nearest to the centre), or the frame that
// stands in for it at the ends or where it is missing.
std::vector<Tap> comb_taps(const ResampleParams& p, const InputSequence& seq, std::int64_t j,
                           const std::string& who) {
  if (!seq.range.contains(j)) {
    if (p.edges == EdgeMode::Strict)
      throw InputError(who + " needs " + input_frame_text(seq.pattern, j) + ", outside the sequence's frames " +
                       to_string(seq.range) + " (--edges strict)");
    j = std::clamp(j, seq.range.first, seq.range.last);
  }
  if (!seq.exists(j)) {
    if (!p.allow_missing) throw missing_frame(seq, j, who);
    const auto n = nearest_present(seq, j);
    if (!n) throw InputError(who + ": no input frame exists");
    j = *n;
  }
  return {{j, 1.0}};
}

// Every other filter: h(t_j) at the support frames `cand` of output k, the
// edge mode and missing frames applied, normalised.
std::vector<Tap> weighted_taps(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                               std::int64_t output, const std::vector<std::int64_t>& cand,
                               const std::string& who) {
  if (cand.empty())
    throw InputError(who + ": no input frame lies within the filter's support (" + filter.spec() +
                     "); use a wider filter, a higher --in-rate or --filter comb");
  double full_sum = 0;
  std::map<std::int64_t, double> kept;  // frame -> summed h
  for (std::int64_t j : cand) {
    const double h = filter.evaluate(filter_time(p, j, output));
    full_sum += h;
    std::int64_t use = j;
    if (!seq.range.contains(j)) {
      if (p.edges == EdgeMode::Strict)
        throw InputError(who + ": its filter support reaches " + input_frame_text(seq.pattern, j) +
                         ", outside the sequence's frames " + to_string(seq.range) +
                         " (--edges strict)");
      if (p.edges == EdgeMode::Renormalize) continue;
      use = std::clamp(j, seq.range.first, seq.range.last);
    }
    if (!seq.exists(use)) {
      if (!p.allow_missing) throw missing_frame(seq, use, who);
      continue;
    }
    kept[use] += h;
  }
  double kept_sum = 0;
  for (const auto& [j, h] : kept) kept_sum += h;
  if (!(full_sum > 0))
    throw InputError(who + ": the filter's weights at the input frame times sum to " +
                     std::to_string(full_sum) + "; use another filter or rate");
  if (kept.empty() || !(kept_sum > 0))
    throw InputError(who + ": none of the input frames in its support can be used");
  // Sum: the kept weights sum to 1. Exact: interior weights are h * out/in;
  // where frames were dropped, the kept ones are scaled to the same total.
  const double target = p.normalize == Normalize::Exact
                            ? full_sum * p.out_rate.value() / p.in_rate.value()
                            : 1.0;
  std::vector<Tap> taps;
  for (const auto& [j, h] : kept) taps.push_back({j, h * target / kept_sum});
  return taps;
}

}  // namespace

OutputPlan plan_output(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                       std::int64_t output) {
  OutputPlan plan;
  plan.frame = output;
  const std::string who = "output frame " + std::to_string(output);
  const std::vector<std::int64_t> cand = support_frames(filter, p, output);
  plan.taps = filter.is_comb() ? comb_taps(p, seq, cand.front(), who)
                               : weighted_taps(filter, p, seq, output, cand, who);
  return plan;
}

FrameRange default_output_frames(const Filter& filter, const ResampleParams& p,
                                 const InputSequence& seq, std::int64_t* dropped) {
  // centre_k = (k + off)/out in [first/in, last/in]  <=>  k in [first*out/in - off, last*out/in - off]
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  const double lo = static_cast<double>(seq.range.first) * b * c / (a * d) - p.shutter_offset;
  const double hi = static_cast<double>(seq.range.last) * b * c / (a * d) - p.shutter_offset;
  // A far higher output rate puts them beyond any frame number (and past
  // the int64 casts below).
  constexpr double kMax = static_cast<double>(kMaxFrameNumber);
  if (!(std::abs(lo) <= kMax && std::abs(hi) <= kMax))
    throw InputError("the input frames " + to_string(seq.range) + " at " + to_string(p.in_rate) +
                     " fps span output frames beyond " + max_frame_number_text() + " at " + to_string(p.out_rate) +
                     " fps; give --out-frames or other rates");
  FrameRange r{static_cast<std::int64_t>(std::ceil(lo - kTimeEps * std::max(1.0, std::abs(lo)))),
               static_cast<std::int64_t>(std::floor(hi + kTimeEps * std::max(1.0, std::abs(hi))))};
  const std::int64_t before = r.size();
  if (p.edges == EdgeMode::Strict) {
    while (r.first <= r.last && !support_complete(filter, p, seq, r.first)) ++r.first;
    while (r.last >= r.first && !support_complete(filter, p, seq, r.last)) --r.last;
  }
  if (dropped) *dropped = before - r.size();
  return r;
}

std::vector<OutputPlan> plan_outputs(const Filter& filter, const ResampleParams& p,
                                     const InputSequence& seq, const FrameRange& outputs) {
  std::vector<OutputPlan> plans;
  plans.reserve(static_cast<std::size_t>(outputs.size()));
  for (std::int64_t k = outputs.first; k <= outputs.last; ++k)
    plans.push_back(plan_output(filter, p, seq, k));
  return plans;
}

}  // namespace accumcl
