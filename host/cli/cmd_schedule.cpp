// accumcl schedule: the passes (t, weight, dx, dy) of one frame, as CSV.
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
  return {app, [args, frame] {
            const ScheduleSetup s = args->resolve();
            const std::int64_t k = parse_integer_option("--frame", *frame, -kMaxFrameNumber,
                                                        kMaxFrameNumber);
            const Schedule schedule = make_schedule(*s.filter, s.options, k);
            for (const std::string& n : s.notes) note(n);
            for (const std::string& n : schedule.notes) note(n);
            std::string out = "index,t,weight,dx,dy\n";
            out.reserve(out.size() + schedule.passes.size() * 96);
            char line[160];
            for (std::size_t i = 0; i < schedule.passes.size(); ++i) {
              const Pass& p = schedule.passes[i];
              const int len = std::snprintf(line, sizeof line, "%zu,%.17g,%.17g,%.17g,%.17g\n", i, p.t,
                                            p.weight, p.dx, p.dy);
              out.append(line, static_cast<std::size_t>(len));
            }
            if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size() || std::fflush(stdout) != 0)
              throw IoError("schedule: could not write to standard output");
            return 0;
          }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(30, setup);
}  // namespace accumcl::cli
