// results.csv and summary.csv: the columns, a row's line with its check,
// reading a line back, and the summary over seeds and frames.
#include "accumcl/study.hpp"

#include "study_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "accumcl/output_file.hpp"

namespace accumcl::study {

using namespace internal;

// --- CSV --------------------------------------------------------------------

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> c{
      "scene",          "frame",       "filter",      "weighting",   "points",
      "samples",        "hardware",    "accum",       "seed",        "rmse",
      "psnr",           "max_abs",     "seconds_median", "seconds_min", "seconds_max",
      "reference",      "bias",        "spread",      "contrast",    "contrast_reference",
      "path",           "spatial_samples", "reference_key", "check"};
  return c;
}

namespace {

std::string quoted(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

std::string join(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + quoted(fields[i]);
  return line;
}

// Splits one CSV line (RFC 4180 quoting); nullopt for an unterminated quote.
std::optional<std::vector<std::string>> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool in_quotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (in_quotes) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (ch == '"') {
        in_quotes = false;
      } else {
        out.back() += ch;
      }
    } else if (ch == '"') {
      in_quotes = true;
    } else if (ch == ',') {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  if (in_quotes) return std::nullopt;
  return out;
}

std::string number(double v, int digits = 9) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool read_number(const std::string& s, double& v, bool empty_is_nan = false) {
  if (s.empty()) {
    v = std::numeric_limits<double>::quiet_NaN();
    return empty_is_nan;
  }
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return *end == '\0';
}

bool read_integer(const std::string& s, std::int64_t& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return *end == '\0';
}

}  // namespace

std::string csv_header() { return join(csv_columns()); }

namespace internal {

// A row as a CSV line, its metrics to `digits` significant digits and its
// seconds to `seconds_digits`; 17 and 17 carry every double exactly (the rows
// that ranks send to rank 0).
std::string csv_line_digits(const Row& r, int digits, int seconds_digits) {
  const std::string body = join({r.scene, std::to_string(r.frame), r.filter, r.weighting, r.points,
               std::to_string(r.samples), r.hardware, r.accum,
               r.seed ? std::to_string(*r.seed) : std::string(), number(r.error.rmse, digits),
               number(r.error.psnr, std::min(digits, seconds_digits)), number(r.error.max_abs, digits),
               number(r.seconds_median, seconds_digits), number(r.seconds_min, seconds_digits),
               number(r.seconds_max, seconds_digits), r.reference, number(r.bias, digits),
               number(r.spread, digits), number(r.contrast, digits),
               number(r.contrast_reference, digits), r.path, std::to_string(r.spatial_samples),
               r.reference_key});
  // The check: the hash of everything before it, so that a line cut short
  // anywhere (inside the check too: 16 digits, no fewer) or altered is told
  // from a whole one.
  return body + "," + fnv1a_hex(body);
}

}  // namespace internal

std::string csv_line(const Row& r) { return csv_line_digits(r, 9, 6); }

std::optional<Row> parse_csv_line(const std::string& line) {
  const std::size_t last = line.rfind(',');
  if (last == std::string::npos || line.compare(last + 1, std::string::npos,
                                                fnv1a_hex(std::string_view(line).substr(0, last))) != 0)
    return std::nullopt;
  const auto f = split_csv(line);
  if (!f || f->size() != csv_columns().size()) return std::nullopt;
  const std::vector<std::string>& v = *f;
  Row r;
  std::int64_t n = 0;
  bool ok = true;
  r.scene = v[0];
  ok = ok && read_integer(v[1], r.frame);
  r.filter = v[2];
  r.weighting = v[3];
  r.points = v[4];
  ok = ok && read_integer(v[5], r.samples);
  r.hardware = v[6];
  r.accum = v[7];
  if (!v[8].empty()) {
    ok = ok && read_integer(v[8], n);
    r.seed = static_cast<std::uint64_t>(n);
  }
  ok = ok && read_number(v[9], r.error.rmse) && read_number(v[10], r.error.psnr) &&
       read_number(v[11], r.error.max_abs) && read_number(v[12], r.seconds_median) &&
       read_number(v[13], r.seconds_min) && read_number(v[14], r.seconds_max);
  r.reference = v[15];
  ok = ok && read_number(v[16], r.bias) && read_number(v[17], r.spread) &&
       read_number(v[18], r.contrast, true) && read_number(v[19], r.contrast_reference, true);
  r.path = v[20];
  ok = ok && read_integer(v[21], n);
  r.spatial_samples = static_cast<int>(n);
  r.reference_key = v[22];
  if (!ok || r.reference_key.empty()) return std::nullopt;
  return r;
}

std::string run_key(const Row& r) {
  return join({r.scene, std::to_string(r.frame), r.filter, r.weighting, r.points,
               std::to_string(r.samples), r.hardware, r.accum,
               r.seed ? std::to_string(*r.seed) : std::string(), r.path,
               std::to_string(r.spatial_samples), r.reference_key});
}

// --- summary ----------------------------------------------------------------

namespace internal {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

}  // namespace internal

std::vector<SummaryRow> summarize(const std::vector<Row>& rows) {
  std::vector<SummaryRow> out;
  std::map<std::string, std::size_t> index;
  struct Acc {
    std::vector<double> seconds;
    std::set<std::int64_t> frames;
    std::set<std::uint64_t> seeds;
    double rmse = 0, bias2 = 0, spread2 = 0, contrast = 0;
    int count = 0, contrast_count = 0;
  };
  std::vector<Acc> acc;
  for (const Row& r : rows) {
    const std::string key =
        join({r.scene, r.filter, r.weighting, r.points, std::to_string(r.samples), r.hardware, r.accum});
    auto [it, fresh] = index.emplace(key, out.size());
    if (fresh) {
      SummaryRow s;
      s.scene = r.scene;
      s.filter = r.filter;
      s.weighting = r.weighting;
      s.points = r.points;
      s.samples = r.samples;
      s.hardware = r.hardware;
      s.accum = r.accum;
      s.reference = r.reference;
      s.rmse_min = r.error.rmse;
      s.rmse_max = r.error.rmse;
      out.push_back(s);
      acc.emplace_back();
    }
    SummaryRow& s = out[it->second];
    Acc& a = acc[it->second];
    a.seconds.push_back(r.seconds_median);
    a.frames.insert(r.frame);
    if (r.seed) a.seeds.insert(*r.seed);
    a.rmse += r.error.rmse;
    a.bias2 += r.bias * r.bias;
    a.spread2 += r.spread * r.spread;
    ++a.count;
    if (!std::isnan(r.contrast) && !std::isnan(r.contrast_reference)) {
      a.contrast += r.contrast - r.contrast_reference;
      ++a.contrast_count;
    }
    s.rmse_min = std::min(s.rmse_min, r.error.rmse);
    s.rmse_max = std::max(s.rmse_max, r.error.rmse);
    s.max_abs = std::max(s.max_abs, r.error.max_abs);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    SummaryRow& s = out[i];
    Acc& a = acc[i];
    s.frames = static_cast<int>(a.frames.size());
    s.seeds = static_cast<int>(a.seeds.size());
    s.rmse_mean = a.rmse / a.count;
    s.psnr = psnr_from_rmse(s.rmse_mean);
    s.bias = std::sqrt(a.bias2 / a.count);
    s.spread = std::sqrt(a.spread2 / a.count);
    s.seconds = median(a.seconds);
    s.contrast_error = a.contrast_count ? a.contrast / a.contrast_count
                                        : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

void write_summary(const std::string& path, const std::vector<SummaryRow>& rows) {
  std::string text = join({"scene", "filter", "weighting", "points", "samples", "hardware", "accum",
                           "seeds", "frames", "rmse_mean", "rmse_min", "rmse_max", "psnr",
                           "max_abs", "bias", "spread", "seconds", "contrast_error", "reference"}) +
                     "\n";
  for (const SummaryRow& s : rows)
    text += join({s.scene, s.filter, s.weighting, s.points, std::to_string(s.samples), s.hardware,
                  s.accum, std::to_string(s.seeds), std::to_string(s.frames), number(s.rmse_mean),
                  number(s.rmse_min), number(s.rmse_max), number(s.psnr, 6), number(s.max_abs),
                  number(s.bias), number(s.spread), number(s.seconds, 6), number(s.contrast_error),
                  s.reference}) +
            "\n";
  write_text_atomically(path, text);
}

}  // namespace accumcl::study
