#include "schedule_options.hpp"

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "command.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace accumcl::cli {

std::int64_t parse_integer_option(const std::string& option, const std::string& value,
                                  std::int64_t lo, std::int64_t hi) {
  if (lo >= 0) return static_cast<std::int64_t>(parse_count(option, value, static_cast<std::uint64_t>(lo),
                                                            static_cast<std::uint64_t>(hi)));
  // A signed range (schedule --frame): a '-' before the digits, else a count.
  const bool minus = !value.empty() && value[0] == '-';
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  try {
    const std::uint64_t most = minus ? static_cast<std::uint64_t>(-(lo + 1)) + 1 : static_cast<std::uint64_t>(hi);
    const std::uint64_t v = parse_count(option, minus ? value.substr(1) : value, 0, most);
    const std::int64_t x = minus ? -static_cast<std::int64_t>(v - 1) - 1 : static_cast<std::int64_t>(v);
    if (x >= lo && x <= hi) return x;
  } catch (const InputError&) {
  }
  throw InputError(option + ": expected a whole number from " + range + " (decimal digits, '-' before a negative one), got '" +
                   echo(value) + "'");
}

double parse_finite_option(const std::string& option, const std::string& value) {
  char* end = nullptr;
  const double x = value.empty() ? std::nan("") : std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(x))
    throw InputError(option + ": '" + echo(value) + "' is not a finite number");
  return x;
}

double parse_shutter_offset(const std::string& value) {
  const double x = parse_finite_option("--shutter-offset", value);
  if (!(std::abs(x) <= kMaxShutterOffset))
    throw InputError("--shutter-offset: '" + echo(value) + "' is beyond the bound of +-" +
                     std::to_string(static_cast<long long>(kMaxShutterOffset)) + " frames");
  return x;
}

namespace {

std::uint64_t parse_seed(const std::string& value) {
  // Decimal or 0x-hexadecimal, 0 .. 2^64 - 1.
  const bool ok = !value.empty() && value[0] != '-' && value[0] != '+' && value[0] != ' ';
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = ok ? std::strtoull(value.c_str(), &end, 0) : 0;
  if (!ok || errno || *end != '\0')
    throw InputError("--seed: '" + echo(value) + "' is not a whole number from 0 to 2^64-1");
  return v;
}

}  // namespace

ScheduleArgs::ScheduleArgs(CLI::App& app, Defaults defaults) {
  app_ = &app;
  filter_ = defaults.filter;
  if (defaults.samples > 0) samples_ = std::to_string(defaults.samples);
  auto* filter = app.add_option("--filter", filter_, "Temporal filter NAME[:key=value,...] (see accumcl filters)")
                     ->type_name("SPEC");
  if (defaults.filter.empty()) filter->required();
  else filter->capture_default_str();
  samples_auto_ = defaults.samples_auto;
  auto* samples =
      app.add_option("--samples", samples_,
                     defaults.samples_auto
                         ? "Passes per frame, N >= 1; or auto[:TOL] (TOL default 1/512): passes per tile until "
                           "the estimated error is below TOL, a speed mode, not a hardware emulation"
                         : "Passes per frame, N >= 1")
          ->type_name(defaults.samples_auto ? "N|auto[:TOL]" : "N");
  if (defaults.samples <= 0) samples->required();
  else samples->capture_default_str();
  samples_option_ = samples;
  app.add_option("--weighting", weighting_, "weighted (t on the points, w ~ h(t)) or importance (t ~ |h|, w = sign/N)")
      ->type_name("W")
      ->capture_default_str();
  app.add_option("--points", points_, "grid, jitter, random or sobol")->type_name("P")->capture_default_str();
  app.add_option("--seed", seed_, "Seed of the random numbers (0 .. 2^64-1)")->type_name("S")->capture_default_str();
  app.add_option("--normalize", normalize_, "sum (weights sum to 1) or exact (unbiased Monte Carlo weights)")
      ->type_name("sum|exact")
      ->capture_default_str();
  app.add_option("--scramble", scramble_, "Sobol' scrambling: owen or shift")->type_name("owen|shift")->capture_default_str();
  app.add_flag("--joint", joint_, "Draw (t, x, y) together: each pass gets its own spatial offset");
  app.add_option("--spatial", spatial_, "Spatial filter, radius in pixels")->type_name("SPEC")->capture_default_str();
  app.add_option("--spatial-samples", spatial_samples_, "Spatial samples per pixel in the rasterizer")
      ->type_name("S")
      ->capture_default_str();
  app.add_option("--shutter-offset", shutter_offset_, "Frames added to every sample time")->type_name("FRAMES")->capture_default_str();
  if (defaults.schedule_file)
    app.add_option("--schedule", table_path_,
                   "CSV of passes (index,t,weight,dx,dy[,lu,lv], as accumcl schedule prints) drawn in every "
                   "frame instead of a generated schedule (docs/render.md)")
        ->type_name("FILE");
}

ScheduleSetup ScheduleArgs::resolve() const {
  ScheduleSetup s;
  std::string note;
  const bool table = app_->get_option_no_throw("--schedule") && app_->count("--schedule") > 0;
  // A table gives the passes: the options that say how to draw them are refused.
  if (table)
    for (const char* drawn : {"--filter", "--samples", "--weighting", "--points", "--seed", "--normalize",
                              "--scramble", "--shutter-offset"})
      if (app_->count(drawn) > 0)
        throw InputError(std::string(drawn) + ": --schedule " + table_path_ +
                         " gives the passes; leave out the options that draw them");
  s.filter = with_option("--filter", [&] { return parse_filter(filter_, &note); });
  if (!note.empty()) s.notes.push_back(note);
  // The pass count, set once: --samples auto's kind sets its own (the most
  // passes a tile takes); the comb draws one pass whatever N is, and a
  // default N the user never typed is not worth the schedule's "--samples N
  // ignored" note.
  if (samples_auto_ && is_auto_samples(samples_))
    s.auto_samples = parse_auto_samples(samples_);
  else
    s.options.samples = s.filter->is_comb() && samples_option_->count() == 0
                            ? 1
                            : parse_integer_option("--samples", samples_, 1, kMaxSamples);
  s.options.weighting = with_option("--weighting", [&] { return parse_weighting(weighting_); });
  s.options.points = with_option("--points", [&] { return parse_points(points_); });
  s.options.seed = parse_seed(seed_);
  s.options.normalize = with_option("--normalize", [&] { return parse_normalize(normalize_); });
  s.options.scramble = with_option("--scramble", [&] { return parse_scramble(scramble_); });
  s.options.joint = joint_;
  note.clear();
  s.options.spatial = with_option("--spatial", [&] { return parse_filter(spatial_, &note); });
  if (!note.empty() && joint_) s.notes.push_back(note);
  s.spatial_samples = static_cast<int>(parse_integer_option("--spatial-samples", spatial_samples_, 1, 1 << 16));
  if (joint_ && s.spatial_samples != 1)
    throw InputError("--spatial-samples: --joint gives each pass its own spatial offset and point-samples; "
                     "leave --spatial-samples at 1");
  s.options.shutter_offset = parse_shutter_offset(shutter_offset_);
  if (table) {
    if (table_path_.empty()) throw InputError("--schedule: expected the name of a CSV file, got ''");
    s.options.table = std::make_shared<const std::vector<Pass>>(load_schedule_csv(table_path_));
    s.options.samples = static_cast<std::int64_t>(s.options.table->size());
    s.auto_samples.reset();
  }
  return s;
}

}  // namespace accumcl::cli
