// The schedule options shared by every command that renders or prints a
// schedule (`schedule`, `render`, ...): --filter, --samples, --weighting,
// --points, --seed, --normalize, --scramble, --joint, --spatial,
// --spatial-samples, --shutter-offset; and, where Defaults::schedule_file
// asks for it, --schedule FILE (a table of passes, load_schedule_csv).
//
// Usage, in a subcommand's setup:
//   auto args = std::make_shared<ScheduleArgs>(*app, ScheduleArgs::Defaults{"gaussian", 16});
//   return {app, [args] { const ScheduleSetup s = args->resolve(); ... }};
// The object must stay where it is until the command has run (CLI11 writes
// into it while parsing), hence the shared_ptr.
#pragma once

#include "accumcl/adaptive.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/schedule.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace accumcl::cli {

// What the options resolve to.
struct ScheduleSetup {
  std::shared_ptr<const Filter> filter;  // the temporal filter (--filter)
  ScheduleOptions options;               // options.spatial is the --spatial filter, always set
  int spatial_samples = 1;               // --spatial-samples: the rasterizer's samples per pixel
  std::vector<std::string> notes;        // e.g. "filter ... is degenerate: using the comb"
  // --samples auto[:TOL] (where Defaults::samples_auto allows it); its
  // max_samples is the default; options.samples is left to its kind (the
  // Renderer sets the most passes a tile takes).
  std::optional<AutoSamples> auto_samples;
};

class ScheduleArgs {
 public:
  struct Defaults {
    std::string filter;        // empty: --filter is required
    std::int64_t samples = 0;  // 0: --samples is required
    bool samples_auto = false;  // --samples also takes auto[:TOL] (render)
    bool schedule_file = false;  // --schedule FILE replays a table of passes (render)
  };

  // Adds the options to `app`.
  ScheduleArgs(CLI::App& app, Defaults defaults);
  ScheduleArgs(const ScheduleArgs&) = delete;
  ScheduleArgs& operator=(const ScheduleArgs&) = delete;

  // Parses and checks the values given; throws InputError naming the option
  // ("--samples: ...", "--filter: ..."). Call after the command line is parsed.
  ScheduleSetup resolve() const;

 private:
  std::string filter_, samples_, weighting_ = "weighted", points_ = "grid", seed_ = "0",
      normalize_ = "sum", scramble_ = "owen", spatial_ = kDefaultSpatialFilter, spatial_samples_ = "1",
      shutter_offset_ = "0";
  std::string table_path_;  // --schedule FILE
  bool joint_ = false;
  bool samples_auto_ = false;
  const CLI::Option* samples_option_ = nullptr;
  const CLI::App* app_ = nullptr;
};

// Helpers for commands' own numeric options, with the same messages: an
// integer in [lo, hi] (lo >= 0: a count, as parse_count() reads it; lo < 0:
// a count with an optional '-' before it), a finite double.
std::int64_t parse_integer_option(const std::string& option, const std::string& value,
                                  std::int64_t lo, std::int64_t hi);
double parse_finite_option(const std::string& option, const std::string& value);
// --shutter-offset: a finite number of frames, at most kMaxShutterOffset either way.
double parse_shutter_offset(const std::string& value);

}  // namespace accumcl::cli
