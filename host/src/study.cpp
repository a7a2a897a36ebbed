#include "accumcl/study.hpp"

#include "accumcl/error.hpp"
#include "accumcl/output_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

namespace accumcl::study {

namespace fs = std::filesystem;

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

// --- lists ------------------------------------------------------------------

std::vector<std::string> split_list(std::string_view list, const std::string& option) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string item(list.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                                : comma - start));
    if (item.empty())
      throw InputError(option + ": empty item in '" + std::string(list) + "'");
    out.push_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<std::string> split_filter_list(std::string_view list) {
  std::vector<std::string> out;
  for (const std::string& item : split_list(list, "--filters")) {
    const bool continues = item.find(':') == std::string::npos && item.find('=') != std::string::npos;
    if (!continues) {
      out.push_back(item);
      continue;
    }
    if (out.empty())
      throw InputError("--filters: '" + item + "' continues a filter's parameters, but no filter comes before it");
    out.back() += (out.back().find(':') == std::string::npos ? ":" : ",") + item;
  }
  return out;
}

std::vector<std::shared_ptr<const Filter>> default_filters() {
  std::vector<std::shared_ptr<const Filter>> f;
  for (const char* s : {"box:width=0.5", "box", "triangle", "gaussian", "mitchell", "catmull-rom"})
    f.push_back(parse_filter(s));
  return f;
}

std::vector<Hardware> default_hardware() {
  return {parse_hardware("accum"), parse_hardware("tbuffer:2"), parse_hardware("tbuffer:4"),
          parse_hardware("tbuffer:8")};
}

std::vector<Setting> enumerate_settings(const Plan& plan, std::vector<std::string>* skipped) {
  std::vector<Setting> out;
  const std::vector<Hardware> hardware = plan.hardware.empty() ? default_hardware() : plan.hardware;
  for (const auto& filter : plan.filters)
    for (const Hardware& hw : hardware) {
      const bool tbuffer = hw.kind == Hardware::Kind::TBuffer;
      if (tbuffer && filter->negative_area() > 0) {
        if (skipped)
          skipped->push_back(filter->spec() + " on " + to_string(hw) +
                             ": the T-buffer averages equal positive weights and cannot subtract "
                             "the filter's negative lobes");
        continue;
      }
      for (Weighting w : plan.weightings)
        for (PointSet p : plan.points)
          for (std::int64_t n : plan.samples) {
            if (tbuffer && (w != Weighting::Importance || n != hw.buffers)) continue;
            for (AccumFormat a : plan.accum) {
              // The T-buffer's buffers are colour buffers: no accumulation format.
              if (tbuffer && a != plan.accum.front()) continue;
              Setting s;
              s.filter = filter;
              s.weighting = w;
              s.points = p;
              s.samples = n;
              s.hardware = hw;
              s.accum = a;
              out.push_back(s);
            }
          }
    }
  return out;
}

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

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 14695981039346656037ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string fnv1a_hex(std::string_view text) { return hex16(fnv1a(text)); }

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

namespace {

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

}  // namespace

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

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

}  // namespace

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

// --- references -------------------------------------------------------------

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return s.str();
}

// The files a filter reads: curve:file=F names its file in its spec.
std::vector<std::string> files_of(const Filter& f) {
  const std::string prefix = f.name() + ":file=", spec = f.spec();
  if (spec.rfind(prefix, 0) == 0 && spec.size() > prefix.size()) return {spec.substr(prefix.size())};
  return {};
}

// The checksum kept beside a cached image: its shape and its pixels' bytes
// (the floats the EXR holds, which read back bit for bit).
std::string image_stamp(const Image& img) {
  const std::string shape =
      std::to_string(img.width) + "x" + std::to_string(img.height) + "x" + std::to_string(img.channels);
  const std::uint64_t h = fnv1a(
      std::string_view(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(float)),
      fnv1a(shape));
  return "image " + shape + " fnv1a64=" + hex16(h) + "\n";
}

// Whether exact mode's refusal belongs to the scene and the options (and so
// holds for every later study of them): only its event budget, which a
// sample's crossings exceed wherever it runs. A refusal of the environment
// (a device without fp64, ACCUMCL_MAX_ALLOC_BYTES, the memory there is now)
// may not hold next time, and is not remembered.
bool refusal_belongs_to_scene(const std::string& why) {
  return why.find("crosses a sample too often") != std::string::npos;
}

struct Reference {
  Image image;
  std::string method;  // "exact" or "sobol:N=...,fp64"
  std::string key;
};

// DIR/reference: KEY.exr, the image; KEY.txt, the key's text and then the
// image's stamp; KEY.refused, exact mode's refusal of a scene (the reason).
// KEY is the hash of the text, which holds everything the image depends on,
// files by their contents (docs/study.md, "The reference").
class ReferenceCache {
 public:
  ReferenceCache(const Device& device, const Plan& plan, const Scene& scene, const std::string& scene_text,
                 std::string dir, const Callbacks& cb)
      : device_(device), plan_(plan), scene_(scene), dir_(std::move(dir)), cb_(cb) {
    std::ostringstream k;
    k.precision(17);
    k << "spatial=" << spatial()->spec() << "\nspatial_samples=" << plan_.spatial_samples
      << "\nshutter_offset=" << plan_.shutter_offset << "\n"
      << file_lines("spatial", *spatial());
    const fs::path base = fs::path(plan.scene_path).parent_path();
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      if (const Sprite* s = scene.objects[i].as<Sprite>()) {
        const fs::path p = fs::path(s->path).is_relative() ? base / s->path : fs::path(s->path);
        k << file_line("objects[" + std::to_string(i) + "].path", p.string());
      }
    k << "scene=\n" << scene_text;
    common_ = k.str();
  }

  // The reference of frame k under `filter`: exact where the scene allows it,
  // else the fp64 Sobol' render at `fallback_samples` passes.
  Reference get(const std::shared_ptr<const Filter>& filter, std::int64_t frame,
                std::int64_t fallback_samples) {
    const std::string exact_text = key_text(*filter, frame, "exact");
    const std::string exact_key = fnv1a_hex(exact_text);
    const std::string label = "reference for " + filter->spec() + ", frame " + std::to_string(frame);
    if (auto img = load(exact_key, exact_text, label)) return {std::move(*img), "exact", exact_key};
    const fs::path refused = fs::path(dir_) / (exact_key + ".refused");
    if (!fs::exists(refused)) {
      try {
        Image img = render(filter, frame, nullptr);
        store(exact_key, exact_text, img);
        info(label + ": exact (computed)");
        return {std::move(img), "exact", exact_key};
      } catch (const InputError& e) {
        const bool remembered = refusal_belongs_to_scene(e.what());
        if (remembered) write_text_atomically(refused.string(), std::string(e.what()) + "\n");
        info(label + ": exact integration refused (" + e.what() + "): using Sobol' fp64" +
             (remembered ? "" : " this time"));
      }
    }
    const std::string method = "sobol:N=" + std::to_string(fallback_samples) + ",fp64";
    const std::string text = key_text(*filter, frame, method);
    const std::string key = fnv1a_hex(text);
    if (auto img = load(key, text, label)) return {std::move(*img), method, key};
    Image img = render(filter, frame, &fallback_samples);
    store(key, text, img);
    info(label + ": " + method + " (computed)");
    return {std::move(img), method, key};
  }

 private:
  std::string key_text(const Filter& filter, std::int64_t frame, const std::string& method) {
    return "accumcl study reference 2\nmethod=" + method + "\nframe=" + std::to_string(frame) +
           "\nfilter=" + filter.spec() + "\n" + file_lines("filter", filter) + common_;
  }

  // "file ROLE PATH fnv1a64=HASH" for each file the filter reads.
  std::string file_lines(const std::string& role, const Filter& f) {
    std::string lines;
    for (const std::string& path : files_of(f)) lines += file_line(role, path);
    return lines;
  }
  std::string file_line(const std::string& role, const std::string& path) {
    auto [it, fresh] = file_hashes_.emplace(path, std::string());
    if (fresh) it->second = fnv1a_hex(read_text(path));
    return "file " + role + " " + path + " fnv1a64=" + it->second + "\n";
  }

  std::shared_ptr<const Filter> spatial() const {
    return plan_.spatial ? plan_.spatial : parse_filter(kDefaultSpatialFilter);
  }

  // The cached image of `key` when it is there whole: its KEY.txt holds the
  // key's text and the stamp of the image read back. Anything else (no
  // file, a truncated or replaced image, another text) is computed again.
  std::optional<Image> load(const std::string& key, const std::string& text, const std::string& label) {
    const fs::path p = fs::path(dir_) / (key + ".exr"), t = fs::path(dir_) / (key + ".txt");
    if (!fs::exists(p)) return std::nullopt;
    try {
      Image img = read_image(p.string());
      if (fs::exists(t) && read_text(t.string()) == text + "\n" + image_stamp(img)) return img;
    } catch (const InputError&) {
      // unreadable (truncated): computed again below
    }
    info(label + ": the cached " + p.filename().string() + " does not match its checksum: computing it again");
    return std::nullopt;
  }

  // The image first, then the text with its stamp: a KEY.txt is never newer
  // than its image.
  void store(const std::string& key, const std::string& text, const Image& img) {
    write_image((fs::path(dir_) / (key + ".exr")).string(), img);
    write_text_atomically((fs::path(dir_) / (key + ".txt")).string(), text + "\n" + image_stamp(img));
  }

  Image render(const std::shared_ptr<const Filter>& filter, std::int64_t frame,
               const std::int64_t* sobol_samples) {
    RenderOptions o;
    o.filter = filter;
    o.spatial = spatial();
    o.spatial_samples = plan_.spatial_samples;
    o.schedule.shutter_offset = plan_.shutter_offset;
    if (sobol_samples) {
      o.schedule.samples = *sobol_samples;
      o.schedule.points = PointSet::Sobol;
      o.schedule.weighting = Weighting::Weighted;
      o.accum.accum = AccumFormat::Fp64;
      o.fused = true;
    } else {
      o.integrate = Integrate::Exact;
    }
    Renderer r(device_, scene_, o);
    return r.render(frame);
  }

  void info(const std::string& s) const {
    if (cb_.info) cb_.info(s);
  }

  const Device& device_;
  const Plan& plan_;
  const Scene& scene_;
  std::string dir_;
  const Callbacks& cb_;
  std::string common_;  // the key's text after the filter's lines
  std::map<std::string, std::string> file_hashes_;  // path -> its contents' hash
};

// DIR/study.lock: one study at a time in a directory. The lock is flock()'s
// on the file, which the kernel drops when its holder ends however it ends,
// so a lock left by a study that died (its pid no longer running) is simply
// taken; the file holds the holder's pid for the message. The file itself
// stays (removing it would let two studies lock two different files).
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir) {
    const std::string path = (fs::path(dir) / "study.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError("--out " + dir + ": cannot open " + path + " (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int why = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      ::close(fd_);
      if (why == EWOULDBLOCK) {
        std::string pid = n > 0 ? std::string(buf, std::size_t(n)) : "?";
        pid = pid.substr(0, pid.find('\n'));
        throw InputError("--out " + dir + ": another study (pid " + pid + ") is writing there (" + path +
                         "): wait for it, or give another --out");
      }
      throw InputError("--out " + dir + ": cannot lock " + path + " (" + std::strerror(why) + ")");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
      const int why = errno;
      ::close(fd_);
      throw IoError("cannot write " + path + " (" + std::strerror(why) + ")");
    }
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

// The first fence of the scene whose slats are vertical at every time (angle
// 0, no turning): its period, for the contrast columns; 0 when there is none.
double fence_period(const Scene& scene) {
  for (const SceneObject& o : scene.objects)
    if (const Fence* f = o.as<Fence>())
      if (o.angle == 0 && o.motion.angular_velocity == 0 && o.motion.angular_acceleration == 0)
        return f->period;
  return 0;
}

std::string describe(const Setting& s) {
  return s.filter->spec() + " " + to_string(s.weighting) + " " + to_string(s.points) +
         " N=" + std::to_string(s.samples) + " on " + to_string(s.hardware) + " (" +
         to_string(s.accum) + ")";
}

}  // namespace

// --- the runner -------------------------------------------------------------

Outcome run_study(const Device& device, const Plan& plan, const std::string& dir,
                  const Callbacks& cb) {
  Outcome outcome;
  const std::vector<Setting> settings = enumerate_settings(plan, &outcome.skipped);
  outcome.settings = std::int64_t(settings.size());
  if (settings.empty())
    throw InputError("the sweep has no rows to run: T-buffer rows need --weightings importance, a "
                     "--samples value equal to the T-buffer's size (2, 4 or 8) and a filter "
                     "without negative lobes");
  if (plan.frames.size() <= 0) throw InputError("--frames: no frames to study");
  if (plan.repeats < 1 || plan.seeds < 1) throw InputError("--repeats and --seeds must be at least 1");

  // The ranks (study.hpp's Ranks): one process runs every step itself.
  const Ranks& ranks = cb.ranks;
  const bool spread = ranks.size > 1;
  const bool root = ranks.rank == 0;
  if (spread && (!ranks.step || !ranks.gather || ranks.rank < 0 || ranks.rank >= ranks.size))
    throw std::invalid_argument("run_study: Ranks of size " + std::to_string(ranks.size) +
                                " without its collectives or with rank " + std::to_string(ranks.rank));
  auto step = [&](const std::function<void()>& f) {
    if (spread) ranks.step(f);
    else f();
  };

  // The scene the key holds is the scene rendered: one read of the file.
  const std::string scene_text = read_text(plan.scene_path);
  std::string scene_dir = fs::path(plan.scene_path).parent_path().string();
  const Scene scene = parse_scene(scene_text, scene_dir.empty() ? "." : scene_dir, plan.scene_path);

  // Rank 0 makes the folders and takes DIR's lock (held while the outcome
  // lives); the others wait for it (the step's agreement).
  std::shared_ptr<DirectoryLock> lock;
  step([&] {
    if (!root) return;
    make_writable_directory(dir, "--out " + dir);
    lock = std::make_shared<DirectoryLock>(dir);
    const fs::path ref_dir = fs::path(dir) / "reference";
    std::error_code ec;
    if (fs::exists(ref_dir, ec) && !fs::is_directory(ref_dir, ec))
      throw InputError("--out " + dir + ": " + ref_dir.string() +
                       " is not a directory (the study keeps its references there): move it away");
    make_writable_directory(ref_dir.string(), "--out " + dir);
  });
  outcome.lock = lock;

  ReferenceCache refs(device, plan, scene, scene_text, (fs::path(dir) / "reference").string(), cb);
  const std::int64_t max_n = *std::max_element(plan.samples.begin(), plan.samples.end());
  const std::int64_t fallback_n = std::min<std::int64_t>(16 * max_n, kMaxSamples);
  const double period = fence_period(scene);
  const std::string path = plan.fused ? "fused" : "multipass";

  // The references, per filter and frame, and the still fence's phasor per
  // frame (the comb, exact where it can be). Spread over ranks, reference i
  // is computed (or found) by rank i mod R first; after the agreement every
  // rank reads them all from DIR/reference/.
  struct Wanted {
    std::shared_ptr<const Filter> filter;
    std::int64_t frame, fallback;
  };
  std::vector<Wanted> wanted;
  {
    std::set<std::pair<std::string, std::int64_t>> seen;
    for (const auto& f : plan.filters)
      for (std::int64_t k = plan.frames.first; k <= plan.frames.last; ++k)
        if (seen.insert({f->spec(), k}).second) wanted.push_back({f, k, fallback_n});
  }
  const std::size_t plan_references = wanted.size();
  if (period > 0)
    for (std::int64_t k = plan.frames.first; k <= plan.frames.last; ++k)
      wanted.push_back({parse_filter("comb"), k, 1});
  if (spread)
    step([&] {
      for (std::size_t i = std::size_t(ranks.rank); i < wanted.size(); i += std::size_t(ranks.size))
        refs.get(wanted[i].filter, wanted[i].frame, wanted[i].fallback);
    });
  std::map<std::pair<std::string, std::int64_t>, Reference> reference;
  std::map<std::int64_t, Phasor> still;
  step([&] {
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const Wanted& w = wanted[i];
      Reference r = refs.get(w.filter, w.frame, w.fallback);
      if (i < plan_references) reference[{w.filter->spec(), w.frame}] = std::move(r);
      else still[w.frame] = fence_fundamental(r.image, period);
    }
  });

  // What results.csv already holds (resume), keeping only whole lines. Every
  // rank reads it before rank 0 rewrites it (the agreement in between).
  const fs::path results = fs::path(dir) / "results.csv";
  std::map<std::string, std::pair<Row, std::string>> existing;  // run key -> row, its line
  step([&] {
    if (!fs::exists(results)) return;
    std::ifstream in(results);
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
      if (first) {
        first = false;
        if (line != csv_header())
          throw InputError(results.string() +
                           " has other columns than this version writes: move it away to start afresh");
        continue;
      }
      if (auto r = parse_csv_line(line)) existing[run_key(*r)] = {*r, line};
    }
  });

  auto seeds_of = [&](const Setting& s) {
    std::vector<std::optional<std::uint64_t>> seeds;
    if (s.random())
      for (int i = 0; i < plan.seeds; ++i) seeds.emplace_back(static_cast<std::uint64_t>(i));
    else
      seeds.emplace_back(std::nullopt);
    return seeds;
  };
  // Each setting's runs (frame-major, then seed), with the rows found in
  // results.csv; a setting is redone unless every run of it is there.
  std::vector<std::vector<Row>> planned;
  std::vector<bool> present;
  std::set<std::string> redo;  // run keys of rows to drop from results.csv
  for (const Setting& s : settings) {
    std::vector<Row> rows;
    bool all = true;
    for (std::int64_t k = plan.frames.first; k <= plan.frames.last; ++k) {
      const Reference& ref = reference.at({s.filter->spec(), k});
      for (const auto& seed : seeds_of(s)) {
        Row r;
        r.scene = plan.scene_name;
        r.frame = k;
        r.filter = s.filter->spec();
        r.weighting = to_string(s.weighting);
        r.points = to_string(s.points);
        r.samples = s.samples;
        r.hardware = to_string(s.hardware);
        r.accum = to_string(s.accum);
        r.seed = seed;
        r.reference = ref.method;
        r.path = path;
        r.spatial_samples = plan.spatial_samples;
        r.reference_key = ref.key;
        const auto it = existing.find(run_key(r));
        if (it == existing.end()) all = false;
        else r = it->second.first;
        rows.push_back(r);
      }
    }
    if (!all)
      for (const Row& r : rows) redo.insert(run_key(r));
    planned.push_back(std::move(rows));
    present.push_back(all);
  }
  int out = -1;  // results.csv, appended (rank 0)
  step([&] {
    if (!root) return;
    // Rewritten without truncated lines and without the rows of settings to redo.
    std::string text = csv_header() + "\n";
    for (const auto& [key, row_line] : existing)
      if (!redo.count(key)) text += row_line.second + "\n";
    write_text_atomically(results.string(), text);
    out = ::open(results.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (out < 0) throw IoError("cannot append to " + results.string() + ": " + std::strerror(errno));
  });
  struct Closer {
    int& fd;
    ~Closer() {
      if (fd >= 0) ::close(fd);
    }
  } closer{out};

  const double frames = double(plan.frames.size());
  auto work_of = [&](const Setting& s) {
    return double(s.samples) * frames * double(seeds_of(s).size()) * plan.repeats;
  };
  double total_work = 0, done_work = 0;
  for (const Setting& s : settings) total_work += work_of(s);

  // The settings to run, in sweep order; the rows found are reused as they are.
  std::vector<std::size_t> todo;
  for (std::size_t si = 0; si < settings.size(); ++si) {
    if (!present[si]) {
      todo.push_back(si);
      continue;
    }
    outcome.reused += std::int64_t(planned[si].size());
    done_work += work_of(settings[si]);
  }
  if (cb.progress) cb.progress(done_work, total_work);

  // Runs setting si into planned[si]; false (and a line in skipped) when the
  // schedule or the hardware refuses it (a weighted signed filter whose N
  // weights sum to zero): such a setting has no rows.
  std::set<std::string> warmed;  // kernels already built and run once
  auto run_setting = [&](std::size_t si, std::string* refused) {
    const Setting& s = settings[si];
    const auto seeds = seeds_of(s);
    std::vector<Row>& rows = planned[si];
    const double work_before = done_work;
    try {
      // One renderer per seed, each rendering every frame.
      std::vector<std::unique_ptr<Renderer>> renderers;
      for (const auto& seed : seeds) {
        RenderOptions o;
        o.filter = s.filter;
        o.schedule.samples = s.samples;
        o.schedule.weighting = s.weighting;
        o.schedule.points = s.points;
        o.schedule.seed = seed.value_or(0);
        o.schedule.shutter_offset = plan.shutter_offset;
        o.spatial = plan.spatial;
        o.spatial_samples = plan.spatial_samples;
        o.accum.accum = s.accum;
        o.hardware = s.hardware;
        o.fused = plan.fused;
        renderers.push_back(std::make_unique<Renderer>(device, scene, o));
      }
      const std::string kernel = to_string(s.hardware) + "/" + to_string(s.accum) + "/" + path;
      if (warmed.insert(kernel).second) renderers.front()->render(plan.frames.first);

      std::size_t row = 0;
      for (std::int64_t k = plan.frames.first; k <= plan.frames.last; ++k) {
        const Reference& ref = reference.at({s.filter->spec(), k});
        std::vector<Image> images;
        const std::size_t first_row = row;
        for (auto& renderer : renderers) {
          std::vector<double> seconds;
          Image img;
          for (int rep = 0; rep < plan.repeats; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            Image i = renderer->render(k);
            seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (rep == 0) img = std::move(i);
          }
          Row& r = rows[row++];
          r.error = compare(img, ref.image);
          r.seconds_median = median(seconds);
          r.seconds_min = *std::min_element(seconds.begin(), seconds.end());
          r.seconds_max = *std::max_element(seconds.begin(), seconds.end());
          if (period > 0) {
            r.contrast = fundamental_contrast(fence_fundamental(img, period), still[k]);
            r.contrast_reference = fundamental_contrast(fence_fundamental(ref.image, period), still[k]);
          } else {
            r.contrast = r.contrast_reference = std::numeric_limits<double>::quiet_NaN();
          }
          images.push_back(std::move(img));
          done_work += double(s.samples) * plan.repeats;
          if (cb.progress) cb.progress(done_work, total_work);
        }
        const BiasSpread bs = bias_spread(images, ref.image);
        for (std::size_t i = first_row; i < row; ++i) {
          rows[i].bias = bs.bias;
          rows[i].spread = bs.spread;
        }
      }
    } catch (const InputError& e) {
      *refused = describe(s) + ": " + e.what();
      done_work = work_before;
      return false;
    }
    done_work = work_before;
    return true;
  };

  // Appends setting si's rows to results.csv (rank 0).
  std::vector<bool> computed(settings.size(), false);
  auto append = [&](std::size_t si) {
    std::string text;
    for (const Row& r : planned[si]) text += csv_line(r) + "\n";
    // One write per setting, retried where the kernel takes part of it.
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(out, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw IoError("cannot append to " + results.string() + ": " +
                      (n < 0 ? std::strerror(errno) : "nothing written"));
      done += std::size_t(n);
    }
    outcome.computed += std::int64_t(planned[si].size());
    computed[si] = true;
  };

  if (!spread) {
    for (std::size_t si : todo) {
      std::string refused;
      if (run_setting(si, &refused)) append(si);
      else outcome.skipped.push_back(refused);
      done_work += work_of(settings[si]);
      if (cb.progress) cb.progress(done_work, total_work);
    }
  } else {
    // Rounds of up to 4 R settings in sweep order, shared out by their work
    // (the largest first, each to the rank with the least so far), so that
    // settings of different N keep every rank busy. Each rank sends rank 0
    // a record per setting it ran: "R si n" and its n rows, every double to
    // 17 digits so that rank 0 holds the values the rank measured, or
    // "S si why" for a setting without rows. Rank 0 appends the round's rows
    // in sweep order.
    const std::size_t R = std::size_t(ranks.size), per_round = 4 * R;
    for (std::size_t begin = 0; begin < todo.size(); begin += per_round) {
      const std::size_t end = std::min(todo.size(), begin + per_round);
      std::vector<std::size_t> order;
      for (std::size_t j = begin; j < end; ++j) order.push_back(todo[j]);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return work_of(settings[x]) > work_of(settings[y]);
      });
      std::vector<double> load(R, 0.0);
      std::vector<std::size_t> mine_settings;
      for (std::size_t si : order) {
        const std::size_t least = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
        load[least] += work_of(settings[si]);
        if (least == std::size_t(ranks.rank)) mine_settings.push_back(si);
      }
      std::string mine;
      step([&] {
        for (std::size_t si : mine_settings) {
          std::string refused;
          if (run_setting(si, &refused)) {
            mine += "R " + std::to_string(si) + " " + std::to_string(planned[si].size()) + "\n";
            for (const Row& r : planned[si]) mine += csv_line_digits(r, 17, 17) + "\n";
          } else {
            for (char& c : refused)
              if (c == '\n') c = ' ';
            mine += "S " + std::to_string(si) + " " + refused + "\n";
          }
        }
      });
      const std::vector<std::string> all = ranks.gather(mine);
      step([&] {
        if (!root) return;
        std::map<std::size_t, std::string> refused;  // setting -> why it has no rows
        std::set<std::size_t> arrived;
        for (std::size_t q = 0; q < all.size(); ++q) {
          std::istringstream in(all[q]);
          auto bad = [&] {
            return std::logic_error("run_study: rank " + std::to_string(q) + " sent a bad record");
          };
          for (std::string head; std::getline(in, head);) {
            std::istringstream h(head);
            char kind = 0;
            std::size_t si = 0;
            if (!(h >> kind >> si) || si >= settings.size() || !arrived.insert(si).second) throw bad();
            if (kind == 'S') {
              std::string why;
              std::getline(h >> std::ws, why);
              refused[si] = why;
              continue;
            }
            std::size_t n = 0;
            if (kind != 'R' || !(h >> n) || n != planned[si].size()) throw bad();
            for (std::size_t i = 0; i < n; ++i) {
              std::string line;
              std::optional<Row> r;
              if (!std::getline(in, line) || !(r = parse_csv_line(line))) throw bad();
              planned[si][i] = std::move(*r);
            }
          }
        }
        for (std::size_t j = begin; j < end; ++j) {
          const std::size_t si = todo[j];
          if (!arrived.count(si)) throw std::logic_error("run_study: no rank ran setting " + std::to_string(si));
          if (refused.count(si)) outcome.skipped.push_back(refused[si]);
          else append(si);
          done_work += work_of(settings[si]);
        }
        if (cb.progress) cb.progress(done_work, total_work);
      });
    }
  }

  // Every run of the plan in sweep order (rank 0's outcome under MPI).
  if (root)
    for (std::size_t si = 0; si < settings.size(); ++si)
      if (present[si] || computed[si])
        for (Row& r : planned[si]) outcome.rows.push_back(std::move(r));

  step([&] {
    if (!root) return;
    write_summary((fs::path(dir) / "summary.csv").string(), summarize(outcome.rows));
    std::string skipped;
    for (const std::string& s : outcome.skipped) skipped += s + "\n";
    write_text_atomically((fs::path(dir) / "skipped.txt").string(), skipped);
  });
  return outcome;
}

}  // namespace accumcl::study
