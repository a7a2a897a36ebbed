// accumcl schedule: the passes (t, weight, dx, dy[, lu, lv]) of one frame, as CSV.
#include "command.hpp"
#include "schedule_options.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/schedule.hpp"

#include <cstdio>
#include <limits>
#include <memory>

namespace accumcl::cli {
namespace {

Subcommand setup(CLI::App& root) {
  CLI::App* app = root.add_subcommand("schedule", "Print the sample schedule of one frame as CSV");
  auto args = std::make_shared<ScheduleArgs>(*app, ScheduleArgs::Defaults{});
  auto frame = std::make_shared<std::string>("0");
  app->add_option("--frame", *frame, "Output frame whose schedule is printed (random draws depend on it)")
      ->type_name("K")
      ->capture_default_str();
  auto lens = std::make_shared<bool>(false);
  app->add_flag("--lens", *lens,
                "Draw a lens offset (lu, lv) on the unit disk for each pass, as a 3D scene whose camera "
                "has an aperture gets, and print the lu,lv columns");
  return {app, [args, frame, lens] {
            ScheduleSetup s = args->resolve();
            s.options.lens = *lens;
            const std::int64_t k = parse_integer_option("--frame", *frame, -kMaxFrameNumber,
                                                        kMaxFrameNumber);
            const Schedule schedule = make_schedule(*s.filter, s.options, k);
            for (const std::string& n : s.notes) note(n);
            for (const std::string& n : schedule.notes) note(n);
            const std::string out = schedule_csv(schedule, *lens);
            if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size() || std::fflush(stdout) != 0)
              throw IoError("schedule: could not write to standard output");
            return 0;
          }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(30, setup);
}  // namespace accumcl::cli
