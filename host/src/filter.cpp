// The filter registry and the spec parser. Each filter class lives in
// host/src/filters/ with its own create(params) and one FilterKind entry
// (name, aliases, keys with defaults, factory); this file lists the entries
// and turns "NAME[:key=value,...]" into one of them. See docs/filters.md.
#include "filters/common.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace accumcl {
namespace filter_detail {

// Each kind's entry, defined beside its class. A new kind: its class with a
// create(), one *_kind() function beside it, and a line here and in the list.
FilterKind comb_kind();
FilterKind box_kind();
FilterKind triangle_kind();
FilterKind gaussian_kind();
FilterKind bspline_kind();
FilterKind catmull_rom_kind();
FilterKind mitchell_kind();
FilterKind lanczos_kind();
FilterKind curve_kind();
FilterKind trapezoid_kind();

}  // namespace filter_detail

const std::vector<FilterKind>& filter_kinds() {
  using namespace filter_detail;
  static const std::vector<FilterKind> kinds{comb_kind(),     box_kind(),         triangle_kind(),
                                             gaussian_kind(), bspline_kind(),     catmull_rom_kind(),
                                             mitchell_kind(), lanczos_kind(),     curve_kind(),
                                             trapezoid_kind()};
  return kinds;
}

const std::vector<std::string>& filter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const FilterKind& k : filter_kinds()) n.push_back(k.name);
    for (const FilterKind& k : filter_kinds()) n.insert(n.end(), k.aliases.begin(), k.aliases.end());
    return n;
  }();
  return names;
}

// ---------------------------------------------------------------------------
// The parameters a factory reads

void FilterParams::set(const std::string& key, double value, const std::string& token) {
  values_[key] = value;
  tokens_[key] = token;
}

double FilterParams::get(std::string_view key) const {
  for (const auto& [k, fallback] : kind_->keys)
    if (k == key) return get(key, fallback);
  throw std::logic_error("filter kind '" + kind_->name + "' has no key '" + std::string(key) + "'");
}

std::string FilterParams::text(std::string_view key) const {
  const auto it = texts_.find(key);
  if (it != texts_.end()) return it->second;
  for (const auto& [k, fallback] : kind_->text_keys)
    if (k == key) return fallback;
  throw std::logic_error("filter kind '" + kind_->name + "' has no text key '" + std::string(key) + "'");
}

double FilterParams::get(std::string_view key, double fallback) const {
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

std::string FilterParams::token(std::string_view key, double value) const {
  const auto it = tokens_.find(key);
  return it != tokens_.end() ? it->second : std::string(key) + "=" + filter_detail::format_number(value);
}

std::shared_ptr<const Filter> FilterParams::comb_if_degenerate(std::string_view key, double value) const {
  using filter_detail::format_number;
  using filter_detail::kMinScale;
  if (value >= kMinScale) return nullptr;
  if (note_) {
    const std::string why =
        token(key, value) + (value == 0.0 ? " is zero" : " is below " + format_number(kMinScale) + " frames");
    *note_ = "filter '" + spec_ + "' is degenerate (" + why + "): using the comb, one sample at t = 0";
  }
  return filter_detail::make_comb();
}

void FilterParams::require_at_most(std::string_view key, double value, double limit) const {
  if (value > limit)
    throw InputError("'" + echo(token(key, value)) + "' is too large in filter '" + echo(spec_) + "' (at most " +
                     filter_detail::format_number(limit) + ")");
}

void FilterParams::require_radius(std::string_view key, double radius, std::string_view how) const {
  if (radius <= kMaxFilterRadius) return;  // also refuses NaN and inf (3 sigma of 1e308)
  const std::string what = how.empty() ? "the radius" : "the radius (" + std::string(how) + ")";
  throw InputError("'" + echo(token(key, get(key))) + "' is too large in filter '" + echo(spec_) + "': " + what +
                   " must be at most " + filter_detail::format_number(kMaxFilterRadius) +
                   " (frames, or pixels for a spatial filter)");
}

// ---------------------------------------------------------------------------
// Parsing

namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string join_keys(const FilterKind& k) {
  std::string out;
  for (const auto& key : k.keys) out += (out.empty() ? "" : ", ") + key.first;
  for (const auto& key : k.text_keys) out += (out.empty() ? "" : ", ") + key.first;
  return out.empty() ? "no parameters" : out;
}

// The kind called `name` (lower case) or that has it as an alias; null if none.
const FilterKind* find_kind(const std::string& name) {
  for (const FilterKind& k : filter_kinds())
    if (k.name == name || std::find(k.aliases.begin(), k.aliases.end(), name) != k.aliases.end()) return &k;
  return nullptr;
}

}  // namespace

double filter_detail::parse_number(const std::string& token, std::string_view value, std::string_view spec,
                                   bool allow_negative) {
  std::string_view v = value;
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  double x = 0.0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  const bool whole = r.ec == std::errc() && r.ptr == v.data() + v.size() && !v.empty();
  const std::string where = " in filter '" + echo(std::string(spec)) + "'";
  if (!whole) {
    // from_chars reports out-of-range values (1e999) as an error too.
    if (r.ec == std::errc::result_out_of_range)
      throw InputError("'" + echo(token) + "' is out of range" + where + " (want a finite non-negative number)");
    throw InputError("'" + echo(token) + "' is not a number" + where);
  }
  if (std::isnan(x)) throw InputError("'" + echo(token) + "' is not a number" + where);
  if (std::isinf(x)) throw InputError("'" + echo(token) + "' is infinite" + where + " (want a finite non-negative number)");
  if (!allow_negative && (x < 0.0 || std::signbit(x)))
    throw InputError("'" + echo(token) + "' is negative" + where + " (want a non-negative number)");
  return x;
}

std::shared_ptr<const Filter> parse_filter(std::string_view spec, std::string* note) {
  if (note) note->clear();
  const std::string text = trim(spec);
  if (text.empty()) throw InputError("empty filter spec (want NAME[:key=value,...])");
  const std::size_t colon = text.find(':');
  const std::string raw_name = trim(std::string_view(text).substr(0, colon));
  const FilterKind* kind = find_kind(lower(raw_name));
  if (!kind) {
    std::string known;
    for (const std::string& n : filter_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown filter '" + echo(raw_name) + "' (known: " + known + ")");
  }

  FilterParams params(*kind, text, note);
  if (colon != std::string::npos) {
    const std::string_view rest = std::string_view(text).substr(colon + 1);
    std::size_t pos = 0;
    while (pos <= rest.size()) {
      const std::size_t comma = std::min(rest.find(',', pos), rest.size());
      const std::string item = trim(rest.substr(pos, comma - pos));
      pos = comma + 1;
      if (item.empty()) throw InputError("empty parameter in filter '" + text + "' (want NAME:key=value,...)");
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos)
        throw InputError("'" + echo(item) + "' is not key=value in filter '" + echo(text) + "'");
      const std::string key = lower(trim(std::string_view(item).substr(0, eq)));
      const std::string value = trim(std::string_view(item).substr(eq + 1));
      const auto is_key = [&](const auto& k) { return key == k.first; };
      const bool text_key = std::find_if(kind->text_keys.begin(), kind->text_keys.end(), is_key) != kind->text_keys.end();
      if (!text_key && std::find_if(kind->keys.begin(), kind->keys.end(), is_key) == kind->keys.end())
        throw InputError("unknown parameter '" + trim(std::string_view(item).substr(0, eq)) + "' in filter '" +
                         text + "' (" + kind->name + " takes " + join_keys(*kind) + ")");
      if (params.has(key)) throw InputError("parameter '" + key + "' given twice in filter '" + text + "'");
      if (text_key) params.set_text(key, value);
      else params.set(key, filter_detail::parse_number(item, value, text), item);
    }
  }
  return kind->create(params);
}

}  // namespace accumcl
